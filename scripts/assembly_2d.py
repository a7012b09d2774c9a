"""2D assemblies under a hammer impact (thesis 3.4 and 4.3; Paper D, Figs 3.6, 4.8-4.10).

Cases (yade_ext.scenarios.assembly2d.DEFAULTS): case='hex' (992 Al particles, R = 50 µm, container 32 radii
wide), case='random' (100 particles, random sequential addition from seed), case='nonhomog'
(992 particles of various sizes, Al and steel); friction=True (mu = 0.1), adhesion=True
(w = 0.5 J/m^2); hammer at 5 m/s with its mass from compactionEnergy [J/g].

    bin/yade -j2 -x scripts/assembly_2d.py [case='random'] [friction=True] [adhesion=True] ...
    bin/yade-batch scripts/tables/assembly_paper_d.table scripts/assembly_2d.py

Writes out/assembly_2d/<description>/: summary.json, series.npz, positions_P0-P3.png (Figs 4.8,
4.9a), deformation_bars.png (Fig 4.9), wall_forces.png, compact_deformation.png, energies.png,
paraview/*.vtk (YADE's VTKExporter), for lattice cases rows_spacetime.png and cycle_deformation.png;
updates out/assembly_2d/comparison.{csv,png} and friction_adhesion.png (Fig 4.10).
"""
# smoke: widthRadii=8.0 nRows=6 vtkInterval=2e-6

from yade_ext import compare, output, params, plots, plots2d
from yade_ext.scenarios import assembly2d

p = params.read_params(assembly2d.DEFAULTS)
with output.RunDirectory("assembly_2d", p.description) as run:
    handles, series, energies, summary = assembly2d.run(p, vtk_dir=run.path / "paraview")
    summary["vtk_files"] = run.final_paths(summary["vtk_files"])
    title = (f"assembly_2d {p.description}: {p.case}, {summary['n_particles']} particles, {p.compactionEnergy} J/g, "
             f"{p.impactVelocity} m/s, μ {'0.1' if p.friction else 'off'}, w {'0.5' if p.adhesion else 'off'}")
    run.save_results(summary, series, energies, float32=("x", "y", "vel_x", "vel_y", "net_force_x", "net_force_y", "deformation"))
    half = handles["hammer_half_thickness"]
    plots2d.positions_and_velocity(run.path / "positions_P0-P3.png", series, summary, half, title)
    plots2d.deformation_bars(run.path / "deformation_bars.png", series, title)
    plots2d.wall_forces(run.path / "wall_forces.png", series, title)
    plots2d.compact_vs_displacement(run.path / "compact_deformation.png", series, title)
    plots.energies(run.path / "energies.png", energies, title)
    if "row_force" in series:
        plots2d.row_spacetime(run.path / "rows_spacetime.png", series, summary, title)
        plots2d.cycle_profiles(run.path / "cycle_deformation.png", summary, title)

compare.update("assembly_2d", [("final_compact_deformation_m", "final compact deformation [µm]", 1e6),
                               ("final_hammer_velocity_m_s", "final hammer velocity v_y [m/s]", 1.0),
                               ("max_wall_force_bottom_N", "max bottom wall force [N]", 1.0),
                               ("max_wall_force_left_N", "max left wall force [N]", 1.0),
                               ("stage_S1_compact_deformation_m", "compact deformation at P2 (S1) [µm]", 1e6),
                               ("t_P3_s", "end of loading P3 [µs]", 1e6)],
               extra_plot=("friction_adhesion.png", plots2d.friction_adhesion))
print(f"assembly_2d: results in {run.final}")
print(f"assembly_2d: {summary['n_particles']} particles, {summary['steps']} steps in {summary['wall_clock_s']:.1f} s "
      f"({summary['steps_per_second']:.0f} steps/s, {summary['threads']} thread(s)); final compact deformation "
      f"{summary['final_compact_deformation_m'] * 1e6:.2f} µm, energy balance {summary['energy_balance_rel_error']:.2e}")
