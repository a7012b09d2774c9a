"""LAMMPS GRANULAR ``mdr`` as a peer of our contact law (issue 21, check 2).

Two scenes of LAMMPS's own MDR examples (``examples/granular/in.triaxial.compaction.12`` and
``in.tableting.200``), set up by our inputs in ``benchmarks/lammps_mdr/`` and run by
``tools/make_lammps_reference.sh``. This module holds, in pure Python + numpy (no YADE, no LAMMPS):

- the two packings those inputs read (:func:`triaxial12_packing`, :func:`tableting200_packing`), made
  by us with the example's particle counts, sizes, densities and containers (the example's own data
  files are not copied), written and read as LAMMPS data files (:func:`write_data`, :func:`read_data`);
  a YADE scene reads the same files to start from the same positions;
- parsers of what LAMMPS writes: the thermo blocks of a log (:func:`parse_log`), ``fix print`` files
  (:func:`parse_print`) and ``dump custom`` files (:func:`parse_dump`), each into numpy arrays;
- the extraction of the stored curves (:func:`extract_case`: CSV files plus ``provenance.json`` in
  ``reference_data/lammps_mdr/<case>/``) and a reader of them (:func:`load_reference`).

Modules: :mod:`.parameters` (the scenes' parameters), :mod:`.datafiles` (data files and packings),
:mod:`.parsers` (LAMMPS output and CSV), :mod:`.extraction` (the stored curves); their public names are
re-exported here.

Command line (what tools/make_lammps_reference.sh calls)::

    python3 -m yade_ext.peers.lammps_mdr make-data benchmarks/lammps_mdr
    python3 -m yade_ext.peers.lammps_mdr extract CASE RUN_DIR OUT_DIR --input IN --command CMD --wall-time S [--date D]

Sign convention of the stored forces: the force a wall exerts on the particles along the wall's
inward normal, so compression is positive.
"""

from .parameters import LAMMPS_VERSION, TABLETING200, TRIAXIAL12, bulk_modulus, k_roll, kt, plane_strain_modulus  # noqa: F401
from .datafiles import _pair_overlaps, make_data, read_data, tableting200_packing, triaxial12_packing, write_data  # noqa: F401
from .parsers import load_reference, parse_dump, parse_log, parse_print, read_csv, write_csv  # noqa: F401
from .extraction import PARTICLE_COLUMNS, STORE_STRIDE, extract_case  # noqa: F401
