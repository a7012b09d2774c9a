"""Load - unload - reload demonstration of the elasto-plastic adhesive contact law.

Two aluminium spheres (thesis ch. 4: diameter 100 µm, sigma_y 146 MPa, E 70 GPa, nu 0.30) are
driven through a prescribed overlap history: elastic (Hertz, 2.4) loading, yield at h_y, plastic
loading (2.5), elastic unloading (2.8-2.11) to separation, reloading past h0, unloading again.
Once without adhesion, once with w = 0.5 J/m^2.

    bin/yade -x scripts/law_demo.py [radius=50e-6] [hMaxOverHy=8] [hReloadOverHy=12] [steps=400]

Writes out/law_demo/<description>/: force_overlap.png, force_overlap.csv, summary.json.
"""
# smoke: steps=60
from yade_ext import loading_path, materials, output, params, plots
from yade_ext._contact_law import effectiveModulus, makePairConstants

p = params.read_params(dict(radius=50e-6, hMaxOverHy=8.0, hReloadOverHy=12.0, steps=400))

# Pair constants for the annotation (h_y marks the end of the Hertz branch).
al = materials.ALUMINIUM
E_star = effectiveModulus(al["young"], al["poisson"], al["young"], al["poisson"])
k = makePairConstants(R0=p.radius / 2, Estar=E_star, Gstar=1.0, sigmaY=al["yieldStress"], c2=materials.THESIS_C2, w=0.0, mu=0.0)
path = loading_path.load_unload_reload_path(p.hMaxOverHy * k.yieldOverlap, p.hReloadOverHy * k.yieldOverlap, n=p.steps)

curves = []
for adhesion in (False, True):
    rec = loading_path.drive_pair(path, "sphere", materials.aluminium(adhesion=adhesion, friction=False),
                                  materials.aluminium(adhesion=adhesion, friction=False), p.radius, p.radius)
    curves.append(("aluminium, w = 0.5 J/m²" if adhesion else "aluminium, no adhesion", rec))

with output.RunDirectory("law_demo", p.description) as run:
    plots.force_overlap(run.path / "force_overlap.png", curves, hy=k.yieldOverlap,
                        title=f"Al-Al, R = {p.radius * 1e6:.0f} µm: load, unload, reload past $h_0$, separate")
    no_adh, adh = curves[0][1], curves[1][1]
    run.save_csv("force_overlap.csv", ["h_m", "Fn_no_adhesion_N", "Fn_adhesion_N", "branch_no_adhesion", "branch_adhesion"],
                 [no_adh["h"], no_adh["Fn"], adh["Fn"], no_adh["branch"], adh["branch"]])
    run.write_json("summary.json", dict(
        radius_m=p.radius, yield_overlap_m=k.yieldOverlap, max_force_N=float(no_adh["Fn"].max()),
        residual_overlap_m=float(no_adh["hres"].max()), min_force_with_adhesion_N=float(adh["Fn"].min()),
        plastic_dissipation_J=float(no_adh["plastic"].max())))
print(f"law_demo: figure and data in {run.final}")
