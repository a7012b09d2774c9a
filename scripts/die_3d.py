"""3D die compaction (issue 11): quasi-static pressing or hammer impacts in a cylindrical, gear or
STL die (yade_ext.scenarios.die3d.DEFAULTS).

    bin/yade -x scripts/die_3d.py [mode='impact'] [die='gear'] [nParticles=500] [strokes=3] [doubleActing=True] ...
    bin/yade-batch scripts/tables/die_3d.table scripts/die_3d.py

Writes out/die_3d/<description>/: summary.json, series.npz, pressure_density.png, punch_forces.png,
density_energy.png, density_profiles.png, stress_spacetime.png, energies.png, paraview/*.vtk;
updates out/die_3d/comparison.{csv,png} and density_energy_rows.png. The settled fill is cached in
out/die_3d/.fill_cache/ (reused by every run with the same fill parameters). A long run writes a
checkpoint every checkpointInterval s (30 min) in out/die_3d/.checkpoints/: started again with the
same parameters after a crash or a reboot, it continues from there (resume=False starts anew);
`kill -USR1 <pid>` writes one at the next state sample (before a planned shutdown).

A run in which a phase did not finish (maxTime or strokeMaxTime reached first) still writes its
results, with the quantities of that phase null and a ``*_reason`` beside them in summary.json, and
exits with status 3 (yade-batch counts the job as failed).
"""
import sys

# smoke: nParticles=30 dieRadius=3.0 targetDensity=0.55 punchSpeed=5.0 fillCache=False quiet=True

from yade_ext import compare, output, params, plots, plots3d
from yade_ext.scenarios import die3d

p = params.read_params(die3d.DEFAULTS)
checkpoint = die3d.checkpoint(p)  # every checkpointInterval s; a re-run of the same row resumes from it
if checkpoint is not None:
    checkpoint.write_on_signal()  # and at once on `kill -USR1 <pid>`
with output.RunDirectory("die_3d", p.description) as run:
    handles, series, energies, summary = die3d.run(p, vtk_dir=run.path / "paraview", checkpoint=checkpoint)
    summary["vtk_files"] = run.final_paths(summary["vtk_files"])
    title = (f"die_3d {p.description}: {p.mode}, {summary['die']}, {summary['n_particles']} particles, "
             f"fill {summary['fill_relative_density']:.3f} -> {summary['final_relative_density']:.3f}")
    run.save_results(summary, series, energies, float32=("slice_density", "slice_stress"))
    plots3d.pressure_density(run.path / "pressure_density.png", series, summary, title)
    plots3d.punch_forces(run.path / "punch_forces.png", series, title)
    plots3d.density_energy(run.path / "density_energy.png", [(p.description, summary)])
    plots3d.density_profiles(run.path / "density_profiles.png", summary, title)
    plots3d.stress_spacetime(run.path / "stress_spacetime.png", series, title)
    plots.energies(run.path / "energies.png", energies, title)

compare.update("die_3d", [("final_relative_density", "final relative density", 1.0),
                          ("max_upper_punch_pressure_Pa", "max upper punch pressure [MPa]", 1e-6),
                          ("springback", "springback [%]", 100.0),
                          ("axial_density_std_over_mean", "axial density std/mean", 1.0),
                          ("ejection_force_N", "ejection force [N]", 1.0),
                          ("wall_clock_s", "wall clock [s]", 1.0)],
               extra_plot=("density_energy_rows.png", plots3d.density_energy))
if checkpoint is not None:
    checkpoint.discard()  # the results are written
print(f"die_3d: results in {run.final}")
fill_time = "cached" if summary["fill_cached"] else f"{summary['fill_wall_clock_s']:.0f} s"
print(f"die_3d: {summary['n_particles']} particles, fill {summary['fill_relative_density']:.4f} ({fill_time}), "
      f"final {summary['final_relative_density']:.4f}; {summary['steps']} steps in {summary['wall_clock_s']:.1f} s "
      f"({summary['steps_per_second']:.0f} steps/s, {summary['us_per_particle_step']:.2f} µs/particle-step, "
      f"{summary['threads']} thread(s)); energy balance {summary['energy_balance_rel_error']:.2e}")
if not summary["completed"]:
    print(f"die_3d: NOT COMPLETE: {'; '.join(ph['reason'] for ph in summary['phases'] if not ph['finished'])}", flush=True)
    sys.exit(3)
