"""Impact against press at equal final density (issue 23; yade_ext.scenarios.die3d.equal_density):
does the model reproduce Jonsén et al. (2007) -- high-velocity compacts need a lower ejection force
and reach a better density at equal energy than quasi-static ones?

    bin/yade -n -j1 -x scripts/impact_vs_press.py nParticles=300 dieRadius=5.0 compactionEnergy=5.0 strokes=3
    bin/yade-batch -j1 scripts/tables/impact_vs_press.table scripts/impact_vs_press.py

Runs the impact compact (the die_3d parameters, mode='impact', unloaded and ejected), then press
compacts of the same cached fill (mode='quasistatic', at punchSpeed) until one has the impact's
final density within densityTolerance (at most maxPressRuns press runs). Writes, only when every
run completed, out/impact_vs_press/<description>/: comparison.json (the table, the target
iteration, the equal-energy densities), summary.json (that and both runs' summaries) and
impact_vs_press.png (the press's P-D curve with the impact's points; ejection force, springback,
uniformity as bars).
"""
import sys

# smoke: nParticles=30 dieRadius=3.0 compactionEnergy=0.3 restTime=1e-6 punchSpeed=5.0 densityTolerance=0.01 fillCache=False quiet=True vtkSnapshots=False

from yade_ext import output, params
from yade_ext.plots import plt, save
from yade_ext.scenarios.die3d import equal_density as ed


def figure(path, out, title):
    """Left: the press's loading P-D curve and the impact's dynamic path, the impact's peak and
    final points. Right: impact / press ratios of the ejection force, springback and uniformity."""
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.8))
    c, s = out["press_curve"], out["impact_series"]
    ax.plot(c["density"], c["pressure_Pa"] * 1e-6, lw=1.0, label="press loading (recorder)")
    stroke = [ph.startswith("stroke") for ph in s["phase"]]
    ax.plot(s["density"][stroke], s["pressure_Pa"][stroke] * 1e-6, ".", ms=2, alpha=0.5, label="impact strokes (state samples)")
    t = out["table"]
    ax.plot([t["max_relative_density"]["impact"]], [t["max_upper_punch_pressure_MPa"]["impact"]], "r^", label="impact: peak")
    for who, mark in (("impact", "rs"), ("press", "ko")):
        ax.plot([t["final_relative_density"][who]], [0.0], mark, label=f"{who}: final (unloaded)")
    ax.set_xlabel("relative density")
    ax.set_ylabel("upper punch pressure [MPa]")
    ax.legend(fontsize=8)
    names = ["ejection_force_N", "ejection_sliding_force_N", "springback", "axial_density_std_over_mean",
             "radial_density_std_over_mean", "specific_energy_J_per_g"]
    labels = ["ejection\npeak", "ejection\nsliding", "spring-\nback", "axial\nstd/mean", "radial\nstd/mean", "energy\n[J/g]"]
    ratios = [t[n]["ratio"] if t[n]["ratio"] is not None else 0.0 for n in names]
    bx.bar(range(len(names)), ratios, color=["C3" if r > 1 else "C2" for r in ratios])
    bx.axhline(1.0, color="k", lw=0.8)
    bx.set_xticks(range(len(names)), labels, fontsize=8)
    bx.set_ylabel("impact / press")
    fig.suptitle(title, fontsize=9)
    save(fig, path)


def print_table(out):
    print(f"{'quantity':32s} {'impact':>12s} {'press':>12s} {'impact/press':>12s}")
    for name, row in out["table"].items():
        f = lambda v: "-" if v is None else f"{v:.4g}"  # noqa: E731
        print(f"{name:32s} {f(row['impact']):>12s} {f(row['press']):>12s} {f(row['ratio']):>12s}")
    e = out["equal_energy"]
    f = lambda v: "-" if v is None else f"{v:.4f}"  # noqa: E731
    print(f"at {e['specific_energy_J_per_g']:.3g} J/g: impact density {e['impact_max_density']:.4f} peak, "
          f"{e['impact_final_density']:.4f} unloaded; press {f(e['press_density_at_energy'])} loaded, "
          f"{f(e['press_final_density_at_energy'])} unloaded")
    print(f"press work to the impact's peak density {f(e['press_work_to_impact_max_density_J_per_g'])} J/g, "
          f"to its final density {f(e['press_work_at_impact_final_density_J_per_g'])} J/g")


p = params.read_params(ed.DEFAULTS)
run_p = ed.impact_parameters(type(p)(**{k: v for k, v in vars(p).items() if k not in ed.OWN_PARAMETERS}))  # ValueError naming mode
out = ed.compare(run_p, tolerance=p.densityTolerance, max_press_runs=p.maxPressRuns)
comparison = {k: out[k] for k in ("table", "target", "equal_energy")}
with output.RunDirectory("impact_vs_press", p.description) as run:
    run.write_json("comparison.json", comparison)
    run.write_json("summary.json", dict(comparison, impact=out["impact"], press=out["press"],
                                        densityTolerance=p.densityTolerance, maxPressRuns=p.maxPressRuns))
    figure(run.path / "impact_vs_press.png", out,
           f"impact_vs_press {p.description[:80]}\n{out['impact']['n_particles']} particles, {p.strokes} x {p.compactionEnergy} "
           f"J/g at {p.impactVelocity} m/s vs press at {p.punchSpeed} m/s to {out['target']['target']:.4f}")
print_table(out)
print(f"impact_vs_press: press target {out['target']['target']:.4f} after {len(out['target']['history'])} press run(s) "
      f"{out['target']['history']}; results in {run.final}")
sys.exit(0)
