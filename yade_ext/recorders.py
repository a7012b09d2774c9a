"""Recorders: time series of particles and loading elements (C++ ParticleRecorder) and of energies."""
import numpy as np

FIELDS = ("x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz", "deformation")


class ParticleSeries:
    """Wraps a C++ ``ParticleRecorder`` engine sampling ``ids`` every ``interval`` seconds.

    Put ``engine`` in the engine list before NewtonIntegrator (``standard_engines(extra=[...])``);
    ``arrays()`` returns numpy arrays of shape (n_samples, len(ids)) per field of FIELDS, plus 't'."""

    def __init__(self, ids, interval, label="particleRecorder", every_step=False):
        from yade.wrapper import ParticleRecorder
        self.ids = list(ids)
        if every_step:
            self.engine = ParticleRecorder(ids=self.ids, iterPeriod=1, initRun=True, label=label)
            return
        if not interval > 0:
            raise ValueError(f"sampleInterval={interval} s must be > 0")
        self.engine = ParticleRecorder(ids=self.ids, virtPeriod=interval, initRun=True, label=label)

    @classmethod
    def attach(cls, engine, ids):
        """Wrap an existing ``ParticleRecorder`` (e.g. of a scene loaded by ``O.load``: its samples
        are saved with the scene)."""
        series = cls.__new__(cls)
        series.ids, series.engine = list(ids), engine
        if list(engine.ids) != series.ids:
            raise ValueError(f"ids={series.ids[:5]}...: the recorder {engine.label!r} records {list(engine.ids)[:5]}...")
        return series

    def arrays(self):
        n = self.engine.nSamples()
        raw = np.frombuffer(self.engine.rawBytes(), dtype=np.float64).reshape(n, len(self.ids), len(FIELDS))
        out = {f: raw[:, :, k].copy() for k, f in enumerate(FIELDS)}
        out["t"] = np.frombuffer(self.engine.timesBytes(), dtype=np.float64).copy()
        return out


class EnergySeries:
    """Energies sampled from Python (call ``sample()`` between runs of steps)."""

    def __init__(self):
        self.rows = []

    def sample(self):
        from yade import O
        from . import energy
        e = energy.energies()
        e["t"] = O.time
        self.rows.append(e)
        return e

    def arrays(self):
        keys = self.rows[0].keys() if self.rows else []
        return {k: np.array([r[k] for r in self.rows]) for k in keys}
