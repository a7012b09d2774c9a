"""Other DEM codes run as peers of our model (issue 21): their inputs, outputs and stored curves.

- :mod:`yade_ext.peers.lammps_mdr`  LAMMPS GRANULAR with the ``mdr`` normal model (Zunker and Kamrin):
  the packings our LAMMPS inputs read, parsers of LAMMPS's log, ``fix print`` and dump files, and the
  extraction of the stored force-displacement curves (``reference_data/lammps_mdr/``). Pure Python +
  numpy: it neither imports YADE nor needs LAMMPS installed.
- :mod:`yade_ext.peers.yade_mdr`  the same two scenes in YADE with our law (scripts/mdr_compare.py),
  their numbers under LAMMPS's names and the figures side by side; YADE is imported inside its
  functions.
"""
