"""Regression of the 3D die compaction against reference_data/die_3d.

Fast subset (default run): ``qs_small`` (60 particles in a die of radius 3 R, pressed at 5 m/s to
relative density 0.62, then unloading: P(D), springback, unloading stiffness); with
``--full-regression`` ``impact_small`` (the same fill, one 0.5 J/g hammer stroke at 10 m/s to rest,
unloading at 5 m/s). References: ``bash tools/make_reference.sh die_3d qs_small impact_small --bands 5``.

Each small reference keeps the packing it started from (``fill.npz``, seeded into the fill cache
before the run): the 60-particle gravity collapse is chaotic, and another machine settled another
packing from the same code (0.4729 against the stored 0.4434; glibc's libm chooses FMA/AVX variants
of sin, cos, exp and pow by CPU at run time, and YADE's rotation update and our law call them).
From the stored packing the run is still chaotic (free rotations of a random packing), so the
reference carries ``bands.json``: for every compared quantity BAND_SAFETY = 3 x the largest deviation
measured over 5 runs from starting positions perturbed by 1e-12 R (yade_ext.regression). What does
not depend on the trajectory (particle count, fill density, time step) is compared at 1e-9 on any
machine; the energy balance must stay below 1e-4.

The eight rows of scripts/tables/die_3d.table (about 3000 particles each, from half an hour to
hours on this machine) are stored from finished runs of the rows (``bin/yade-batch`` or
``bin/yade-sweep``, one thread per row) by ``bash tools/make_reference.sh die_3d --from-out ROW``
and re-run and compared by ``bash tools/test.sh --table-regression -k table_row``, each from the
fill it started from (``fill.npz`` beside its summary). They were stored before the springback was
read from the recorder's zero crossing (issue 20): their stored springback is the first 1 µs sample
with zero force, which overshoots by at most one sample of punch travel, so the new value must lie
within that sample below it; and the ejection (qs_cylinder) started at once, where it now rises to
its speed over ``ejectRampTime``, which adds steps after every stored quantity is read, so that
row's step count is not compared. A row without a stored reference is reported as skipped with the
command that stores it."""
import pytest

from yade_ext import regression
from yade_ext.scenarios import die3d

NAME = "die_3d"
FAST = ("qs_small",)
FULL = ("impact_small",)  # 15 s: with --full-regression (the default run checks the impact's energy balance)
TABLE = tuple(sorted(set(regression.reference_runs(NAME)) - set(FAST + FULL)))


@pytest.mark.parametrize("desc", FAST)
def test_fast_subset(desc):
    regression.run_and_compare(NAME, desc)


@pytest.mark.full_regression
@pytest.mark.parametrize("desc", FULL)
def test_full_set(desc):
    regression.run_and_compare(NAME, desc)


@pytest.mark.table_regression
@pytest.mark.parametrize("desc", TABLE)
def test_table_row(desc):
    import json
    d = regression.REFERENCE_DIR / NAME / desc
    if not (d / "summary.json").exists():
        pytest.skip(f"no stored reference for {desc}: run the row, then bash tools/make_reference.sh {NAME} --from-out {desc}")
    stored = json.loads((d / "summary.json").read_text())
    old_springback = "unloading_stiffness_N_per_m" not in stored  # stored with the sample-based springback
    skip = ("springback",) if old_springback else ()
    if old_springback and regression.reference_runs(NAME)[desc].eject:
        skip += ("steps",)  # stored with the ejection started at once: the 10 µs ramp adds steps after the results
    summary, series = regression.run_and_compare(NAME, desc, skip=skip, quiet=True, vtkSnapshots=False)
    if old_springback and stored["springback"] is not None:
        p = regression.reference_runs(NAME)[desc]
        interval = die3d.state_interval(p)
        H_min = min(series["z_upper"] - series["z_lower"])
        one_sample = p.punchSpeed * interval / H_min
        assert stored["springback"] - one_sample * (1 + 1e-6) <= summary["springback"] <= stored["springback"] * (1 + 1e-6)


def test_small_references_keep_their_packing_and_measured_bands():
    """qs_small and impact_small carry the packing they started from (its fill density is the
    reference's) and bands for every chaotic quantity they compare, measured over perturbed runs."""
    import json
    import math
    import numpy as np
    from numpy.testing import assert_allclose
    cfg = regression.scenarios()[NAME]
    for desc in FAST + FULL:
        d = regression.REFERENCE_DIR / NAME / desc
        bands = regression.load_bands(NAME, desc)
        assert bands is not None and bands["runs"] >= 2 and bands["perturbation_R"] == die3d.PERTURBATION, desc
        ref = json.loads((d / "summary.json").read_text())
        flat = regression._flat(ref)
        chaotic = [k for k, v in flat.items() if isinstance(v, (int, float)) and not isinstance(v, bool)
                   and k.split(".")[0] not in cfg["deterministic_keys"] and k != "energy_balance_rel_error"]
        assert chaotic and set(chaotic) <= set(bands["summary"]), (desc, set(chaotic) - set(bands["summary"]))
        assert set(bands["series"]) == set(cfg["series_keys"])
        with np.load(d / "fill.npz") as z:
            solid = (4 / 3 * math.pi * z["radii"] ** 3).sum()
            top = float(z["top"])
        area = die3d.die_geometry(regression.reference_runs(NAME)[desc])[1]
        assert_allclose(solid / (area * top), ref["fill_relative_density"], rtol=1e-12)


def test_a_seeded_fill_is_the_fill_the_row_gets(tmp_path, monkeypatch):
    """seed_fill puts the stored packing where die3d.fill finds it for the row's parameters."""
    import numpy as np
    monkeypatch.setenv("YADE_EXT_OUT", str(tmp_path))
    p = regression.reference_runs(NAME)["qs_cylinder"]
    stored = regression.REFERENCE_DIR / NAME / "qs_cylinder" / "fill.npz"
    die3d.seed_fill(p, stored)
    fr = die3d.fill(p)
    with np.load(stored) as z:
        assert fr["cached"] and np.array_equal(fr["centres"], z["centres"]) and fr["top"] == float(z["top"])


def test_stored_fills_are_the_rows_fills():
    """Each stored table row keeps the fill it started from: its fill relative density (solid volume
    over the die's cross-section times the fill height, recomputed here) is the row's, and it is
    accepted for the row's parameters (seed_fill checks the fill parameters it records)."""
    import json
    import math
    import types
    import numpy as np
    from numpy.testing import assert_allclose
    runs = regression.reference_runs(NAME)
    stored = [d for d in TABLE if (regression.REFERENCE_DIR / NAME / d / "fill.npz").exists()]
    assert stored, "no stored fills"
    for desc in stored:
        d = regression.REFERENCE_DIR / NAME / desc
        with np.load(d / "fill.npz") as z:
            solid = (4 / 3 * math.pi * z["radii"] ** 3).sum()
            top = float(z["top"])
        p = runs[desc]
        area = die3d.die_geometry(p)[1]
        ref = json.loads((d / "summary.json").read_text())
        assert_allclose(solid / (area * top), ref["fill_relative_density"], rtol=1e-9, err_msg=desc)
        wrong = types.SimpleNamespace(**dict(vars(p), seed=p.seed + 1))
        with pytest.raises(ValueError, match="other fill parameters"):
            die3d.seed_fill(wrong, d / "fill.npz")


def test_every_reference_is_covered():
    """Every stored reference directory is a reference run, and the table rows are the table's."""
    assert sorted(FAST + FULL + TABLE) == sorted(regression.reference_runs(NAME))
    stored = sorted(d.name for d in (regression.REFERENCE_DIR / NAME).iterdir() if d.is_dir())
    assert set(stored) <= set(FAST + FULL + TABLE), stored
    assert len(TABLE) == 8 and die3d.FULL_TABLE in die3d.REFERENCES["tables"]


def test_bands_are_three_times_the_largest_deviation_never_below_their_floor():
    """regression.measure_bands on synthetic runs: 3 x the largest deviation of each scalar (dict
    entries by dotted name) and series (on the reference's times), a floor where given, and a
    quantity that exists in the reference but not in a perturbed run refused (no band for it)."""
    import numpy as np
    t = np.linspace(0, 1, 11)
    ref = ({"a": 1.0, "d": {"x": 2.0, "y": None}, "n": 5}, {"t": t, "f": t ** 2})
    runs = [({"a": 1.1, "d": {"x": 2.0, "y": None}, "n": 5}, {"t": t, "f": t ** 2 + 0.01}),
            ({"a": 0.8, "d": {"x": 2.5, "y": None}, "n": 5}, {"t": t, "f": t ** 2 - 0.03})]
    b = regression.measure_bands(*ref, runs, ["a", "d", "n"], ["f"], floors={"n": 2.0})
    assert b["summary"]["a"] == pytest.approx(3 * 0.2) and b["summary"]["d.x"] == pytest.approx(1.5)
    assert b["summary"]["n"] == 2.0 and "d.y" not in b["summary"]
    assert b["series"]["f"] == pytest.approx(0.09)
    runs[1][0]["a"] = None
    with pytest.raises(ValueError, match="a is 1.0 in the reference but None in perturbed runs"):
        regression.measure_bands(*ref, runs, ["a", "d", "n"], ["f"])
