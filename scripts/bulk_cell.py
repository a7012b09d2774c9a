"""A periodic cell of a sphere lattice pressed to high density, with and without the bulk response
(issue 21's volume check; docs/model/high-density.rst).

Equal frictionless aluminium spheres on a simple cubic or FCC lattice fill a periodic cell that
shrinks at a constant rate (all axes, or only z in a closed die) to ``targetDensity``. With
``highDensity='bulk'`` the particles keep their volume (apparent radius) and are compressed
elastically once their free surface is used up; with ``'none'`` the pairwise law counts the volume of
every overlap twice. See yade_ext.scenarios.bulk_cell.DEFAULTS for the parameters.

    bin/yade -x scripts/bulk_cell.py [lattice='sc'] [loading='die'] [highDensity='none'] ...
    bin/yade-batch scripts/tables/bulk_cell.table scripts/bulk_cell.py

Writes out/bulk_cell/<description>/: summary.json (densities, stresses, apparent volume, strains,
the sampled curves), samples.csv, curves.png; and out/bulk_cell/comparison.{csv,png}, bulk_cell_curves.png.
"""
# smoke: steps=400 samples=4 targetDensity=0.75
from yade_ext import compare, output, params, plots
from yade_ext.scenarios import bulk_cell

p = params.read_params(bulk_cell.DEFAULTS)
rows, summary = bulk_cell.run(p)
with output.RunDirectory("bulk_cell", p.description) as run:
    run.write_json("summary.json", summary)
    run.write_rows("samples.csv", rows)
    plots.bulk_cell_curves(run.path / "curves.png", [(p.description, summary)])
compare.update("bulk_cell", [("final_mean_stress_Pa", "mean stress at the end [Pa]", 1.0),
                             ("final_axial_stress_Pa", "axial stress at the end [Pa]", 1.0),
                             ("counted_twice", "volume counted twice by the overlaps [-]", 1.0)],
               extra_plot=("bulk_cell_curves.png", plots.bulk_cell_curves))
print(f"bulk_cell: results in {run.final}")
print(f"bulk_cell: D {summary['initial_density']:.4f} -> {summary['final_density']:.4f}, mean stress "
      f"{summary['final_mean_stress_Pa'] / 1e6:.1f} MPa, axial {summary['final_axial_stress_Pa'] / 1e6:.1f} MPa, "
      f"overlaps count {summary['counted_twice']:.3f} of the solid twice")
