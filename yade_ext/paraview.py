"""ParaView files of a run (legacy VTK through YADE's ``yade.export.VTKExporter``): one writer that
numbers its files, lists what it wrote, and continues the numbering of a checkpointed run.

Used by the 2D assemblies (particles every ``vtkInterval``) and the 3D die (particles and die
facets at the end of each phase)."""


class ParaViewWriter:
    """Files ``<directory>/<basename>-spheres-NNNNNNNN.vtk`` and ``-facets-NNNNNNNN.vtk``;
    :attr:`files` lists them in the order written. ``state`` (from :meth:`state`) continues a
    checkpointed run's numbering. Extra per-body data for the ``what`` expressions of
    :meth:`spheres` can be attached to :attr:`exporter` (they are evaluated with ``self`` the
    exporter, e.g. ``"self.deformation[b.id]"``)."""

    def __init__(self, directory, basename, state=None):
        from yade.export import VTKExporter
        directory.mkdir(parents=True, exist_ok=True)
        self.directory = directory
        self.exporter = VTKExporter(str(directory / basename))
        self.files = []
        if state is not None:
            self.exporter.spheresSnapCount, self.exporter.facetsSnapCount = state["counts"]
            self.files = [str(directory / name) for name in state["files"]]

    def state(self):
        """The numbering and the files so far (picklable; file names relative to the directory)."""
        import os
        return dict(counts=(self.exporter.spheresSnapCount, self.exporter.facetsSnapCount),
                    files=[os.path.basename(f) for f in self.files])

    def spheres(self, ids, what, comment):
        """One file of the spheres ``ids`` with the fields ``what`` ({name: expression}); its path."""
        self.exporter.exportSpheres(ids=list(ids), what=what, comment=comment)
        return self._written("spheres", self.exporter.spheresSnapCount)

    def facets(self, ids, comment):
        """One file of the facets ``ids``; its path."""
        self.exporter.exportFacets(ids=list(ids), comment=comment)
        return self._written("facets", self.exporter.facetsSnapCount)

    def _written(self, kind, count):
        path = self.exporter.baseName + f"-{kind}-{count - 1:08d}.vtk"
        self.files.append(path)
        return path
