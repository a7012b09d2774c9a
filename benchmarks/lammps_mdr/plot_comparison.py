"""Figures of YADE (our law, with and without the bulk response) against LAMMPS mdr for
docs/peers/lammps_mdr.md, from the four rows of scripts/tables/mdr_compare.table:

    bin/yade-batch --job-threads=1 -j1 scripts/tables/mdr_compare.table scripts/mdr_compare.py   # or one by one
    /usr/bin/python3 benchmarks/lammps_mdr/plot_comparison.py [OUT_DIR]   # default out/mdr_compare

writes docs/figures/lammps_mdr/yade_triaxial12.png and yade_tableting200.png (with the probe of
scripts/tables/mdr_compare_rotations.table where it has been run).
"""
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
from yade_ext.peers import lammps_mdr as lm  # noqa: E402
from yade_ext.peers.yade_mdr import figures  # noqa: E402

OUT = ROOT / "docs" / "figures" / "lammps_mdr"


def main(argv):
    runs_dir = Path(argv[0]) if argv else ROOT / "out" / "mdr_compare"
    for case in ("triaxial12", "tableting200"):
        runs = [(f"highDensity={hd}", lm.read_csv(runs_dir / f"{case}_{hd}" / "force_displacement.csv"))
                for hd in ("bulk", "none")]
        probe = runs_dir / f"{case}_bulk_norotation" / "force_displacement.csv"   # mdr_compare_rotations.table
        if probe.exists():
            runs.append(("bulk, rotations blocked", lm.read_csv(probe)))
        figures.figure(OUT / f"yade_{case}.png", case, runs,
                       title=f"{case}: YADE with our law (rows of mdr_compare.table"
                             f"{' and mdr_compare_rotations.table' if probe.exists() else ''}) against LAMMPS mdr (black)")
        print(OUT / f"yade_{case}.png")


if __name__ == "__main__":
    main(sys.argv[1:])
