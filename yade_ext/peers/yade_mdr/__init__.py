"""The two LAMMPS mdr example scenes in YADE with our law (issue 21, check 2): the YADE side of
:mod:`yade_ext.peers.lammps_mdr`.

- :mod:`yade_ext.peers.yade_mdr.scenes`    the scenes: same packings, rigid walls, motions, materials (choices in its doc)
- :mod:`yade_ext.peers.yade_mdr.run`       parameters (``DEFAULTS``), time step, motion and sampling into LAMMPS's columns
- :mod:`yade_ext.peers.yade_mdr.summary`   the key numbers under the names of LAMMPS's summaries, side by side
- :mod:`yade_ext.peers.yade_mdr.figures`   our curves over LAMMPS's
- :mod:`yade_ext.peers.yade_mdr.formulas`  single-contact loading curves of both laws (pure numpy): where the differences
  come from

Run: ``bin/yade -n -j1 -x scripts/mdr_compare.py case=tableting200 highDensity=bulk`` (or the table
``scripts/tables/mdr_compare.table``); results in ``out/mdr_compare/<description>/``.
Everything but :mod:`yade_ext.peers.yade_mdr.formulas` and :mod:`yade_ext.peers.yade_mdr.summary` needs YADE (imported inside the functions).
"""
