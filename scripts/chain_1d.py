"""1D chain of spheres under a hammer impact (thesis 3.2 and 4.1; Papers A and B).

Paper A (defaults): 100 aluminium particles of diameter 100 µm, one loading mass (hammer +
compaction tool, flat steel face, elastic) hitting particle 1 at 10 m/s, its mass set from the
compaction energy per gram of powder, a rigid dead end after particle 100. Paper B variants are
parameters (see yade_ext.scenarios.chain.DEFAULTS): steel='51-100', steelFraction=0.3, sizes='75e-6@51-100',
voids='25e-6@56,57', adhesion=True, and any combination (Fig 3.2 a-f).

    bin/yade -x scripts/chain_1d.py [nParticles=50] [adhesion=True] [compactionEnergy=3.5] ...
    bin/yade-batch scripts/tables/chain_paper_b.table scripts/chain_1d.py

Writes out/chain_1d/<description>/: summary.json (shock speeds, dt, energy balance, final particle
deformations...), series.npz (time series per particle and of the loading element, energies),
fig41_curves.png, spacetime.png, energies.png; and updates out/chain_1d/comparison.{csv,png}.
"""
# smoke: nParticles=10 maxTime=20e-6
from yade_ext import compare, output, params, plots
from yade_ext.scenarios import chain

p = params.read_params(chain.DEFAULTS)
handles, series, energies, summary = chain.run(p)

title = f"chain_1d {p.description}: {summary['n_particles']} particles, {p.compactionEnergy} J/g, {p.impactVelocity} m/s"
with output.RunDirectory("chain_1d", p.description) as run:
    run.save_results(summary, series, energies)
    plots.chain_curves(run.path / "fig41_curves.png", series, title)
    first_cycle = summary["shock_events_s"]["t_first_cycle"]
    plots.chain_spacetime(run.path / "spacetime.png", series, title, t_max=3 * first_cycle if first_cycle else None)
    plots.energies(run.path / "energies.png", energies, title)

compare.update("chain_1d", [("shock_speed_first_pass_m_s", "shock speed, first pass [m/s]", 1.0),
                            ("shock_speed_first_cycle_m_s", "shock speed, first cycle [m/s]", 1.0),
                            ("final_loading_element_velocity_m_s", "final loading element velocity [m/s]", 1.0),
                            ("energy_balance_rel_error", "energy balance error [-]", 1.0)],
               extra_plot=("deformation_profiles.png", plots.deformation_profiles))
print(f"chain_1d: results in {run.final}")
print(f"chain_1d: shock speed first pass {summary['shock_speed_first_pass_m_s']} m/s, "
      f"first cycle {summary['shock_speed_first_cycle_m_s']} m/s; {summary['steps']} steps in {summary['wall_clock_s']:.1f} s")
