"""Piston-die assembly with relaxation assists (thesis 3.3 and 4.2; Paper C), cases A-E of Fig 3.4.

    bin/yade -x scripts/piston_die.py [case=D] [adhesion=True] [hammerVelocity=3] ...
    bin/yade-batch scripts/tables/piston_die_paper_c.table scripts/piston_die.py

Defaults are the thesis's (yade_ext.scenarios.piston_die: 100 Al particles of diameter 100 µm, hammer 1300 x
particle mass, piston 1/2 and relaxation assists 1/4 of it, hammer at 3 m/s, steel elements with a
curved struck face of radius 18 R). Writes out/piston_die/<description>/: summary.json, series.npz,
history.png (element velocities, SED/SPD with the points P0...), energies.png; and updates
out/piston_die/comparison.{csv,png} and particle_separation.png.
"""
# smoke: nParticles=8 maxTime=30e-6
from yade_ext import compare, output, params, plots
from yade_ext.scenarios import piston_die

p = params.read_params(piston_die.DEFAULTS)
handles, series, energies, summary = piston_die.run(p)

title = f"piston_die {p.description}: case {p.case}{' with adhesion' if p.adhesion else ''}, {p.hammerVelocity} m/s"
with output.RunDirectory("piston_die", p.description) as run:
    run.save_results(summary, series, energies)
    plots.piston_die_history(run.path / "history.png", series, summary, title)
    plots.energies(run.path / "energies.png", energies, title)

compare.update("piston_die", [("SPD_m", "SPD [m]", 1.0), ("room_for_separation_m", "room for separation [m]", 1.0),
                              ("final_hammer_velocity_m_s", "final hammer velocity [m/s]", 1.0),
                              ("first_round_SPD_fraction", "SPD fraction reached in round 1 [-]", 1.0),
                              ("compaction_rounds", "compaction rounds", 1.0),
                              ("separated_particles", "separated particles", 1.0),
                              ("total_particle_separation_m", "total particle separation [m]", 1.0)],
               extra_plot=("particle_separation.png", plots.particle_separation_bars))
print(f"piston_die: results in {run.final}; SED {summary['SED_m']:.3e} m, SPD {summary['SPD_m']:.3e} m, "
      f"room for separation {summary['room_for_separation_m']:.3e} m")
