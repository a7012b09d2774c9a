"""ParaView files of a running 2D assembly (:class:`VTKSnapshots`)."""
import numpy as np

from ... import paraview, recorders


class VTKSnapshots:
    """ParaView files (YADE's yade.export.VTKExporter, legacy VTK) of the particles every ``interval``:
    position, radius, velocity, net force and deformation (from a ParticleRecorder sampled on the
    same steps), plus the hammer's face height in the file comment."""

    def __init__(self, directory, ids, hammer, half_thickness, interval):
        from yade.wrapper import PyRunner
        import __main__
        self.ids, self.hammer, self.half = list(ids), hammer, half_thickness
        self.writer = paraview.ParaViewWriter(directory, "assembly2d")
        self.writer.exporter.deformation = {}
        self.recorder = recorders.ParticleSeries(self.ids, interval, label="vtkRecorder")
        self.times = []
        __main__._assembly2d_vtk = self.snapshot  # PyRunner commands run in __main__
        self.runner = PyRunner(command="_assembly2d_vtk()", virtPeriod=interval, initRun=True, label="vtkRunner")
        self.engines = [self.recorder.engine, self.runner]

    @property
    def files(self):
        return self.writer.files

    def snapshot(self):
        from yade import O
        rec = self.recorder.engine
        n = rec.nSamples()
        raw = np.frombuffer(rec.rawBytes(), dtype=np.float64).reshape(n, len(self.ids), len(recorders.FIELDS))
        self.writer.exporter.deformation = dict(zip(self.ids, raw[-1, :, recorders.FIELDS.index("deformation")].tolist()))
        face = O.bodies[self.hammer].state.pos[1] - self.half
        self.writer.spheres(self.ids, what=dict(velocity="b.state.vel", netForce="O.forces.f(b.id)",
                                                deformation="self.deformation[b.id]"),
                            comment=f"yade_ext assembly_2d t={O.time:.6e} s hammer_face_y={face:.6e} m")
        self.times.append(O.time)
