"""Regression references: what is stored for a run, and how a new run is compared with it.

A reference is small and stable: selected scalars of summary.json and a downsampled copy of the
main time series (``N_TIMES`` times x every ``PARTICLE_STRIDE``-th particle). They live in
``reference_data/<scenario>/<description>/`` and are written only by ``tools/make_reference.sh``."""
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
    out = {desc: types.SimpleNamespace(description=desc, **dict(cfg["module"].DEFAULTS, **ov)) for desc, ov in cfg["extra"].items()}
    for table in cfg["tables"]:
        out.update(params.table_rows(ROOT / "scripts" / "tables" / table, cfg["module"].DEFAULTS))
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


def compare_run(name, desc, summary, series, rtol=None):
    """Compare a new run with its reference; raises AssertionError naming the first differing item.
    Scalars within rtol; downsampled series within rtol of their range; the energy balance error
    only has to stay below 1e-4 (it is a round-off-level number). Default rtol: RTOL with one
    OpenMP thread, THREADS_RTOL with more."""
    from numpy.testing import assert_allclose
    series_rtol = rtol
    if rtol is None:
        from yade import O
        rtol, series_rtol = (RTOL, RTOL) if O.numThreads == 1 else (THREADS_RTOL, THREADS_SERIES_RTOL)
    cfg = scenarios()[name]
    ref_summary, ref_series = load(name, desc)

    def flat(d):
        out = {}
        for k, v in d.items():
            if isinstance(v, dict):
                out.update({f"{k}.{kk}": vv for kk, vv in flat(v).items()})
            else:
                out[k] = v
        return out

    new_summary = flat(summary)
    for k, v in flat(ref_summary).items():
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


def run_and_compare(name, desc, **overrides):
    """Run reference ``desc`` of scenario ``name`` again (with parameter ``overrides`` that do not
    change the physics, e.g. output switches) and compare it with its stored reference."""
    p = reference_runs(name)[desc]
    for k, v in overrides.items():
        if not hasattr(p, k):
            raise ValueError(f"run_and_compare: unknown parameter {k!r} of {name}")
        setattr(p, k, v)
    h, series, energies, summary = scenarios()[name]["module"].run(p)
    compare_run(name, desc, summary, series)
