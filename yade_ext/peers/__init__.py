"""Other DEM codes run as peers of our model (issue 21): their inputs, outputs and stored curves.

- :mod:`yade_ext.peers.lammps_mdr`  LAMMPS GRANULAR with the ``mdr`` normal model (Zunker and Kamrin):
  the packings our LAMMPS inputs read, parsers of LAMMPS's log, ``fix print`` and dump files, and the
  extraction of the stored force-displacement curves (``reference_data/lammps_mdr/``).

Pure Python + numpy: nothing here imports YADE or needs LAMMPS installed.
"""
