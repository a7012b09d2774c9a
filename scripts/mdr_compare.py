"""LAMMPS's two mdr examples run in YADE with our law (issue 21, check 2), against the stored LAMMPS curves.

    bin/yade -n -j1 -x scripts/mdr_compare.py case=triaxial12 highDensity=bulk
    bin/yade-batch scripts/tables/mdr_compare.table scripts/mdr_compare.py

The scene (yade_ext.peers.yade_mdr): the packing of benchmarks/lammps_mdr/, rigid walls, the example's
motion, E, nu, Y, friction, w = 2 Delta gamma; our time step (eq. 3.3, ``timestepFactor``). Writes
out/mdr_compare/<description>/: summary.json (our numbers under LAMMPS's names, and both side by side),
force_displacement.csv (LAMMPS's column names), particles.csv (per particle at LAMMPS's dump times),
comparison.png (ours over LAMMPS's curve).
"""
# smoke: case='triaxial12' endTime=2e-3
import json

from yade_ext import output, params
from yade_ext.peers import lammps_mdr as lm
from yade_ext.peers.yade_mdr import figures, run, summary

p = params.read_params(run.DEFAULTS)
h, series, parts, wall = run.run(p, progress=lambda r: print(f"mdr_compare: t = {r['time']:.5f} s"))
ours = (summary.triaxial if p.case == "triaxial12" else summary.tableting)(series, p.psiB)
result = dict(case=p.case, highDensity=p.highDensity, psiB=p.psiB, wPerDeltaGamma=p.wPerDeltaGamma,
              dt_s=h["dt"], dt_eq33_s=h["dt_eq33"], timestepFactor=p.timestepFactor,
              lammps_dt_s=(lm.TRIAXIAL12 if p.case == "triaxial12" else lm.TABLETING200)["dt"],
              smallest_stability_limit_s=h["stability_limit_s"], steps=int(series["step"][-1]),
              end_time_s=h["end_time"], stroke_m=h["stroke"], wall_clock_s=wall,
              full_run=bool(p.endTime == 0 and p.stroke == 0), summary=ours,
              side_by_side=summary.side_by_side(p.case, ours))
with output.RunDirectory("mdr_compare", p.description) as d:
    d.write_json("summary.json", result)
    lm.write_csv(d.path / "force_displacement.csv", series)
    lm.write_csv(d.path / "particles.csv", parts)
    figures.figure(d.path / "comparison.png", p.case, [(f"highDensity={p.highDensity}", series)],
                   title=f"mdr_compare {p.description}: YADE (our law) against LAMMPS mdr")
print(f"mdr_compare: results in {d.final}; {result['steps']} steps of {h['dt']:.3g} s in {wall:.1f} s")
print(json.dumps({k: v for k, v in result["side_by_side"].items() if "ratio" in v}, indent=1)[:3000])
