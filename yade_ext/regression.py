"""Regression references: what is stored for a run, and how a new run is compared with it.

A reference is small and stable: selected scalars of summary.json and a downsampled copy of the
main time series (``N_TIMES`` times x every ``PARTICLE_STRIDE``-th particle). They live in
``reference_data/<scenario>/<description>/`` and are written only by ``tools/make_reference.sh``.

Chaotic references (the 3D die: free rotations of a random packing) carry two more files. The
packing they started from (``fill.npz``, seeded before the run: a gravity collapse is chaotic, and
another machine's libm moves its last bits), and ``bands.json``: for each compared quantity the
deviation measured over runs whose starting positions were perturbed (``BAND_SAFETY`` x the largest
deviation seen), against which a new run is compared instead of 1e-6. The keys that do not depend
on the trajectory (``deterministic_keys`` of the scenario's REFERENCES: the particle count, the fill
density, the time step) are compared at 1e-9 on any machine."""
import json
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
REFERENCE_DIR = ROOT / "reference_data"
N_TIMES = 200
PARTICLE_STRIDE = 5


def downsample(series, keys):
    t = np.asarray(series["t"])
    idx = np.unique(np.linspace(0, len(t) - 1, N_TIMES).round().astype(int))
    out = {"t": t[idx]}
    for k in keys:
        a = np.asarray(series[k])
        out[k] = a[idx][:, ::PARTICLE_STRIDE] if a.ndim == 2 else a[idx]
    return out


def save(scenario, description, summary, series, summary_keys, series_keys):
    d = REFERENCE_DIR / scenario / description
    d.mkdir(parents=True, exist_ok=True)
    (d / "summary.json").write_text(json.dumps({k: summary[k] for k in summary_keys}, indent=1, sort_keys=True) + "\n")
    np.savez_compressed(d / "series.npz", **downsample(series, series_keys))
    return d


#: A band is this many times the largest deviation measured over the perturbed runs (a few runs
#: see less than the whole spread of a chaotic outcome) ...
BAND_SAFETY = 3.0
#: ... and never tighter than this relative tolerance.
BAND_FLOOR_RTOL = 1e-6
#: Deterministic keys of a chaotic reference: compared at this relative tolerance on any machine.
DETERMINISTIC_RTOL = 1e-9


def load_bands(scenario, description):
    """The measured bands of a chaotic reference ({'summary': {key: abs band}, 'series': {key: abs
    band}, ...}), None if it has none."""
    f = REFERENCE_DIR / scenario / description / "bands.json"
    return json.loads(f.read_text()) if f.is_file() else None


def measure_bands(reference_summary, reference_series, runs, summary_keys, series_keys, floors=None):
    """Bands from perturbed ``runs`` [(summary, series)] around the reference: for each scalar (a
    dict's entries by dotted name) and each downsampled series (interpolated on the reference's
    times), BAND_SAFETY x the largest absolute deviation, with the deviations themselves; never
    below ``floors`` ({key: resolution}: a quantity read at sample times moves by whole samples,
    which a few perturbed runs may not show)."""
    floors = floors or {}
    ref_flat = _flat({k: reference_summary[k] for k in summary_keys})
    out = {"summary": {}, "series": {}, "largest_deviation": {}, "runs": len(runs), "safety": BAND_SAFETY,
           "floors": dict(floors)}
    run_flats = [_flat({k: s[k] for k in summary_keys}) for s, _ in runs]
    for k, v in ref_flat.items():
        if v is None or isinstance(v, (bool, str)):
            continue
        missing = [i for i, f in enumerate(run_flats) if f.get(k) is None]
        if missing:  # a quantity that exists in some runs only has no band (0 for it would be a loose one)
            raise ValueError(f"measure_bands: {k} is {v!r} in the reference but None in perturbed runs {missing}")
        dev = max(abs(float(f[k]) - float(v)) for f in run_flats)
        out["largest_deviation"][k] = dev
        out["summary"][k] = max(BAND_SAFETY * dev, floors.get(k, 0.0))
    ref_t = np.asarray(downsample(reference_series, series_keys)["t"])
    ref = downsample(reference_series, series_keys)
    for k in series_keys:
        devs = [float(np.max(np.abs(_on_times(series, k, ref_t) - ref[k]))) for _, series in runs]
        out["largest_deviation"]["series." + k] = max(devs)
        out["series"][k] = BAND_SAFETY * max(devs)
    return out


def _on_times(series, key, times):
    """A full-resolution series interpolated on ``times`` (a chaotic run's samples do not fall on
    the reference's: its phases end a few samples earlier or later)."""
    return np.interp(times, np.asarray(series["t"]), np.asarray(series[key]))


def _flat(d):
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update({f"{k}.{kk}": vv for kk, vv in _flat(v).items()})
        else:
            out[k] = v
    return out


def load(scenario, description):
    d = REFERENCE_DIR / scenario / description
    if not (d / "summary.json").is_file():
        raise FileNotFoundError(f"no reference for {scenario}/{description}: run tools/make_reference.sh {scenario}")
    with np.load(d / "series.npz") as z:
        series = {k: z[k] for k in z.files}
    return json.loads((d / "summary.json").read_text()), series


#: Scenario modules of the package; each defines DEFAULTS, run(p) and REFERENCES (see below).
SCENARIO_MODULES = ("chain", "piston_die", "assembly2d", "die3d")


def scenarios():
    """Scenario name -> how its references are made, from each scenario module's ``REFERENCES``:
    dict(name=..., tables=[table files in scripts/tables], extra={description: parameter overrides},
    summary_keys=[...], series_keys=[...]). Modules not (yet) present are skipped."""
    import importlib
    out = {}
    for modname in SCENARIO_MODULES:
        try:
            mod = importlib.import_module(f"yade_ext.scenarios.{modname}")
        except ModuleNotFoundError as e:
            if e.name == f"yade_ext.scenarios.{modname}":
                continue
            raise
        ref = dict(mod.REFERENCES)
        ref["module"] = mod
        out[ref["name"]] = ref
    return out


def reference_runs(name):
    """{description: parameter namespace} of the references of scenario ``name``."""
    import types
    from . import params
    cfg = scenarios()[name]
    # the parameters the references were made with where a default changed since (REFERENCES' made_with:
    # the chain's and the 2D assemblies' contactLoop, 'generic' then, 'auto' now)
    defaults = dict(cfg["module"].DEFAULTS, **cfg.get("made_with", {}))
    out = {desc: types.SimpleNamespace(description=desc, **dict(defaults, **ov)) for desc, ov in cfg["extra"].items()}
    for table in cfg["tables"]:
        out.update(params.table_rows(ROOT / "scripts" / "tables" / table, defaults))
    return out


#: Tolerance against the (1-thread) references for deterministic single-thread runs...
RTOL = 1e-6
#: ... and with several OpenMP threads, where the forces on a body are summed in another order:
#: round-off differences that the 2D random assemblies amplify (with 2 threads on random_small:
#: 9e-6 on the compact deformation, 9e-4 on the final hammer velocity, which is near zero there,
#: 0.0073 of the 5 m/s impact, and runs with 2 threads are not bitwise repeatable; chains and
#: lattices agree to 1e-6).
THREADS_RTOL = 5e-3
#: Series with several threads, relative to their range: an impulsive wall-force sample can move
#: by one step (1.6e-3 of the range observed on random_small).
THREADS_SERIES_RTOL = 1e-2


def compare_run(name, desc, summary, series, rtol=None, skip=()):
    """Compare a new run with its reference; raises AssertionError naming the first differing item.
    Scalars within rtol; downsampled series within rtol of their range; the energy balance error
    only has to stay below 1e-4 (it is a round-off-level number). Default rtol: RTOL with one
    OpenMP thread, THREADS_RTOL with more. Keys in ``skip`` are left to the caller (a quantity
    whose definition changed since the reference was stored, compared there in its own way)."""
    from numpy.testing import assert_allclose
    series_rtol = rtol
    if rtol is None:
        from yade import O
        rtol, series_rtol = (RTOL, RTOL) if O.numThreads == 1 else (THREADS_RTOL, THREADS_SERIES_RTOL)
    cfg = scenarios()[name]
    ref_summary, ref_series = load(name, desc)
    ref_summary = {k: v for k, v in ref_summary.items() if k not in skip}
    bands = load_bands(name, desc)
    if bands is not None:
        return _compare_with_bands(cfg, desc, summary, series, ref_summary, ref_series, bands)
    new_summary = _flat(summary)
    for k, v in _flat(ref_summary).items():
        summary_v = new_summary.get(k)
        if v is None:
            assert summary_v is None, f"{desc}: {k} is {summary_v}, reference None"
        elif k == "energy_balance_rel_error":
            assert summary_v < 1e-4, f"{desc}: energy balance error {summary_v}"
        else:
            assert summary_v is not None, f"{desc}: {k} missing"
            assert_allclose(summary_v, v, rtol=rtol, atol=1e-12 * np.max(np.abs(v)), err_msg=f"{desc}: {k}")
    new = downsample(series, cfg["series_keys"])
    for k, v in ref_series.items():
        scale = np.max(np.abs(v)) or 1.0
        assert_allclose(new[k], v, rtol=0, atol=series_rtol * scale, err_msg=f"{desc}: series {k}")


def _compare_with_bands(cfg, desc, summary, series, ref_summary, ref_series, bands):
    """A chaotic reference: deterministic keys at DETERMINISTIC_RTOL, the rest within their bands
    (and BAND_FLOOR_RTOL), series interpolated on the reference's times within theirs; a quantity
    None in the reference (a density not reached) must be None or lie outside what was reached."""
    from numpy.testing import assert_allclose
    deterministic = set(cfg.get("deterministic_keys", ()))
    new_summary = _flat(summary)
    for k, v in _flat(ref_summary).items():
        got = new_summary.get(k)
        if v is None or isinstance(v, (bool, str)):
            assert got == v, f"{desc}: {k} is {got!r}, reference {v!r}"
        elif k.split(".")[0] in deterministic:
            assert_allclose(got, v, rtol=DETERMINISTIC_RTOL, err_msg=f"{desc}: {k} (deterministic)")
        else:
            assert got is not None, f"{desc}: {k} missing"
            band = max(bands["summary"].get(k, 0.0), BAND_FLOOR_RTOL * abs(v))
            assert abs(got - v) <= band, (f"{desc}: {k} = {got!r}, reference {v!r}: outside its measured band ±{band:.3g} "
                                          f"({bands['runs']} perturbed runs, largest deviation {bands['largest_deviation'].get(k)})")
    for k, v in ref_series.items():
        if k == "t":
            continue
        band = max(bands["series"].get(k, 0.0), BAND_FLOOR_RTOL * (np.max(np.abs(v)) or 1.0))
        dev = float(np.max(np.abs(_on_times(series, k, ref_series["t"]) - v)))
        assert dev <= band, f"{desc}: series {k} deviates by {dev:.3g}, outside its measured band ±{band:.3g}"


def run_and_compare(name, desc, skip=(), **overrides):
    """Run reference ``desc`` of scenario ``name`` again (with parameter ``overrides`` that do not
    change the physics, e.g. output switches) and compare it with its stored reference (but for the
    keys in ``skip``); returns the new run's (summary, series)."""
    p = reference_runs(name)[desc]
    for k, v in overrides.items():
        if not hasattr(p, k):
            raise ValueError(f"run_and_compare: unknown parameter {k!r} of {name}")
        setattr(p, k, v)
    module = scenarios()[name]["module"]
    if hasattr(module, "seed_reference"):  # e.g. the packing the reference started from
        module.seed_reference(p, REFERENCE_DIR / name / desc)
    h, series, energies, summary = module.run(p)
    compare_run(name, desc, summary, series, skip=skip)
    return summary, series
