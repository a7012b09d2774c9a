"""Command line of yade_ext.peers.lammps_mdr (what tools/make_lammps_reference.sh calls)."""
import argparse
import json

from . import __doc__ as _doc
from .datafiles import make_data
from .extraction import extract_case

def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m yade_ext.peers.lammps_mdr", description=_doc.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("make-data", help="write spheres12.data and spheres200.data (our packings)")
    a.add_argument("directory")
    b = sub.add_parser("extract", help="store a finished run's curves")
    b.add_argument("case", choices=("triaxial12", "tableting200"))
    b.add_argument("run_dir")
    b.add_argument("out_dir")
    b.add_argument("--input", required=True)
    b.add_argument("--command", required=True)
    b.add_argument("--wall-time", type=float, required=True)
    b.add_argument("--date", help="when the run started (ISO 8601; default: now)")
    args = ap.parse_args(argv)
    if args.cmd == "make-data":
        make_data(args.directory)
    else:
        summary = extract_case(args.case, args.run_dir, args.out_dir, args.input, args.command, args.wall_time,
                               date=args.date)
        print(json.dumps(summary, indent=2))


main()

