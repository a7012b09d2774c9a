"""The stored LAMMPS mdr peer curves (reference_data/lammps_mdr/, issue 21 check 2) and the code that
reads and makes them (yade_ext.peers.lammps_mdr). Needs neither LAMMPS nor a YADE scene: it checks
that the stored data are the runs of the inputs in benchmarks/lammps_mdr/ and that they obey the
physics and the motion those inputs prescribe, each with its tolerance stated."""
import hashlib
import math
import re
from pathlib import Path

import numpy as np
import pytest

from yade_ext.peers import lammps_mdr as lm

ROOT = Path(__file__).resolve().parent.parent
BENCH = ROOT / "benchmarks" / "lammps_mdr"
REF = ROOT / "reference_data" / "lammps_mdr"
CASES = {"triaxial12": ("in.triaxial12", "spheres12.data", lm.TRIAXIAL12),
         "tableting200": ("in.tableting200", "spheres200.data", lm.TABLETING200)}


def sha256(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def ref():
    return {case: lm.load_reference(REF / case) for case in CASES}


# ------------------------------------------------------------------ provenance and inputs

@pytest.mark.parametrize("case", CASES)
def test_provenance_matches_inputs(ref, case):
    inp, data, _ = CASES[case]
    prov = ref[case]["provenance"]
    assert prov["case"] == case
    assert prov["input"] == f"benchmarks/lammps_mdr/{inp}"
    assert prov["input_sha256"] == sha256(BENCH / inp), "input changed since the reference was made: re-run tools/make_lammps_reference.sh"
    assert prov["data_sha256"] == sha256(BENCH / data)
    assert "22 Jul 2025 - Update 4" in prov["lammps_version"]
    for key in ("command", "date", "wall_time_s", "cpu_model"):
        assert prov[key]
    assert prov["wall_time_s"] > 0


def _input_variables(path):
    """name -> value of the input's ``variable NAME equal NUMBER`` lines (plain numbers only)."""
    out = {}
    for line in Path(path).read_text().splitlines():
        m = re.match(r"variable\s+(\S+)\s+equal\s+([-+0-9.eE]+)\s*(#.*)?$", line.strip())
        if m:
            out[m.group(1)] = float(m.group(2))
    return out


def test_inputs_set_the_parameters_the_module_states():
    """The numbers in yade_ext.peers.lammps_mdr (which the documentation and a YADE scene use) are the ones
    the inputs give LAMMPS."""
    v = _input_variables(BENCH / "in.triaxial12")
    p = lm.TRIAXIAL12
    for name, key in [("E", "E"), ("nu", "nu"), ("Y", "Y"), ("gamma", "gamma"), ("psib", "psi_b"),
                      ("etan0", "eta_n0"), ("dtype", "damping_type"), ("Rref", "R_ref"), ("xgt", "x_gamma_t"),
                      ("mus", "mu_s"), ("half", "box_half_width"), ("rate", "wall_rate"), ("dispmax", "disp_max")]:
        assert v[name] == pytest.approx(p[key], rel=1e-12), name
    text = (BENCH / "in.triaxial12").read_text()
    assert re.search(r"^timestep\s+1e-6", text, re.M)
    v = _input_variables(BENCH / "in.tableting200")
    p = lm.TABLETING200
    for name, key in [("E", "E"), ("nu", "nu"), ("Y", "Y"), ("gamma", "gamma"), ("gammaw", "gamma_wall"),
                      ("psib", "psi_b"), ("etan0", "eta_n0"), ("dtype", "damping_type"), ("xgt", "x_gamma_t"),
                      ("mus", "mu_s"), ("musw", "mu_s_wall"), ("muroll", "mu_roll"), ("gammaroll", "gamma_roll"),
                      ("dieR", "die_radius"), ("dieH", "die_height"), ("vup", "vel_upper")]:
        assert v[name] == pytest.approx(p[key], rel=1e-12), name
    text = (BENCH / "in.tableting200").read_text()
    assert re.search(r"^timestep\s+4e-6", text, re.M)
    assert "variable stroke   equal 0.7*${dieH}" in text
    assert lm.kt(lm.TABLETING200) == pytest.approx(785.714285714286)
    assert lm.k_roll(lm.TABLETING200) == pytest.approx(2227.5)
    assert lm.bulk_modulus(lm.TRIAXIAL12) == pytest.approx(1e9 / 1.2)


# ------------------------------------------------------------------ the packings

def test_packings_are_what_the_generator_makes(tmp_path):
    lm.make_data(tmp_path)
    for name in ("spheres12.data", "spheres200.data"):
        assert (tmp_path / name).read_bytes() == (BENCH / name).read_bytes(), name


def _overlaps(d, x):
    _, dist, ov = lm._pair_overlaps(x, d / 2)
    return ov


def test_triaxial_packing():
    p = lm.read_data(BENCH / "spheres12.data")
    d, x = p["diameter"], p["x"]
    assert sorted(d) == sorted(lm.TRIAXIAL12["diameters"])
    assert np.all(p["density"] == 1000.0)
    assert _overlaps(d, x).max() < 0, "no initial overlap"
    assert (np.abs(x) + d[:, None] / 2).max() < lm.TRIAXIAL12["box_half_width"], "inside the walls"
    assert d[0] == 0.8 and d[-1] == 1.2
    assert _overlaps(d, x)[0, -1] > -1e-3, "ids 1 and 12 touch (gap < 1 mm)"


def test_tableting_packing():
    p = lm.read_data(BENCH / "spheres200.data")
    d, x = p["diameter"], p["x"]
    q = lm.TABLETING200
    assert len(d) == 200 and np.all(p["density"] == 1560.0)
    assert d.min() >= q["d_min"] and d.max() <= q["d_max"]
    assert _overlaps(d, x).max() < 0
    assert (np.hypot(x[:, 0], x[:, 1]) + d / 2).max() < q["die_radius"]
    assert (x[:, 2] - d / 2).min() > 0 and (x[:, 2] + d / 2).max() < q["die_height"]


def test_data_file_round_trip(tmp_path):
    d = np.array([1.0, 2.0])
    x = np.array([[0.0, 0.1, 0.2], [3.0, 4.0, 5.0]])
    lm.write_data(tmp_path / "a.data", d, 7.0, x, ((-1, 1), (-2, 2), (-3, 3)))
    p = lm.read_data(tmp_path / "a.data")
    assert np.array_equal(p["id"], [1, 2]) and np.array_equal(p["diameter"], d)
    assert np.array_equal(p["x"], x) and np.array_equal(p["box"], [[-1, 1], [-2, 2], [-3, 3]])


# ------------------------------------------------------------------ parsers (synthetic LAMMPS output)

LOG = """LAMMPS (22 Jul 2025 - Update 4)
units si
Per MPI rank memory allocation (min/avg/max) = 72.3 | 72.3 | 72.3 Mbytes
   Step          Time          KinEng
         0   0              0
       100   0.0004         1.5e-09
WARNING: something (src/x.cpp:1)
       200   0.0008         6.3e-09
Loop time of 0.5 on 1 procs for 200 steps with 200 atoms
run 100
Per MPI rank memory allocation (min/avg/max) = 72.3 | 72.3 | 72.3 Mbytes
   Step          Time          KinEng
       200   0.0008         6.3e-09
       300   0.0012         1e-08
"""

DUMP = """ITEM: TIMESTEP
0
ITEM: NUMBER OF ATOMS
2
ITEM: BOX BOUNDS ff ff ff
-1 1
-1 1
-1 1
ITEM: ATOMS id radius x
2 0.5 0.25
1 0.4 -0.25
ITEM: TIMESTEP
10
ITEM: NUMBER OF ATOMS
2
ITEM: BOX BOUNDS ff ff ff
-1 1
-1 1
-1 1
ITEM: ATOMS id radius x
1 0.41 -0.2
2 0.51 0.2
"""


def test_parse_log(tmp_path):
    (tmp_path / "log.lammps").write_text(LOG)
    blocks = lm.parse_log(tmp_path / "log.lammps")
    assert len(blocks) == 2, "a run cut short keeps its rows"
    assert list(blocks[0]) == ["Step", "Time", "KinEng"]
    assert np.array_equal(blocks[0]["Step"], [0, 100, 200]), "the warning line is skipped"
    assert np.array_equal(blocks[1]["KinEng"], [6.3e-09, 1e-08])


def test_parse_print_and_dump(tmp_path):
    (tmp_path / "p").write_text("# step F\n0 0\n10 2.5\n")
    s = lm.parse_print(tmp_path / "p")
    assert np.array_equal(s["step"], [0, 10]) and np.array_equal(s["F"], [0, 2.5])
    (tmp_path / "d").write_text(DUMP)
    frames = lm.parse_dump(tmp_path / "d")
    assert [f[0] for f in frames] == [0, 10]
    assert np.array_equal(frames[0][1]["id"], [1, 2]), "rows sorted by id"
    assert np.array_equal(frames[0][1]["radius"], [0.4, 0.5])
    lm.write_csv(tmp_path / "c.csv", s)
    assert {k: list(v) for k, v in lm.read_csv(tmp_path / "c.csv").items()} == {"step": [0, 10], "F": [0, 2.5]}


# ------------------------------------------------------------------ triaxial12: physics and motion

def test_triaxial_motion_and_density(ref):
    s = ref["triaxial12"]["force_displacement"]
    p = lm.TRIAXIAL12
    # each wall is displaced by rate * step (prescribed): to 1e-12 m
    assert np.allclose(s["disp"], p["wall_rate"] * s["step"], rtol=0, atol=1e-12)
    assert s["step"][-1] == p["steps"]
    assert s["box_width"][-1] == pytest.approx(2 * (p["box_half_width"] - p["disp_max"]), abs=1e-12)
    # relative density = solid volume of the data file / box volume, to 1e-9 relative
    d = lm.read_data(BENCH / "spheres12.data")["diameter"]
    v_solid = (math.pi / 6 * d ** 3).sum()
    assert np.allclose(s["V_solid"], v_solid, rtol=1e-9)
    assert s["rel_density"][-1] == pytest.approx(v_solid / 2.002 ** 3, rel=1e-9)
    assert s["rel_density"][-1] == pytest.approx(0.782, abs=1e-3)
    assert np.all(s["atoms"] == 12), "no particle lost through a wall"


def test_triaxial_wall_forces(ref):
    s = ref["triaxial12"]["force_displacement"]
    F = np.column_stack([s[k] for k in ("F_xlo", "F_xhi", "F_ylo", "F_yhi", "F_zlo", "F_zhi")])
    assert F.min() >= 0, "every wall only pushes (no adhesion at the walls)"
    assert np.all(F[-1] > 0), "all six walls loaded at the end"
    mean = F.mean(1)
    # the mean wall force grows during the loading: never more than 2 % of the final force below its
    # running maximum, and its mean over successive 0.025 m of wall travel rises
    drop = (np.maximum.accumulate(mean) - mean).max() / mean[-1]
    assert drop < 0.02, drop
    bins = np.arange(0.075, 0.5, 0.025)
    means = [mean[(s["disp"] >= a) & (s["disp"] < b)].mean() for a, b in zip(bins[:-1], bins[1:])]
    assert np.all(np.diff(means) > 0)


def test_triaxial_mdr_state(ref):
    s = ref["triaxial12"]["force_displacement"]
    assert np.all(s["RRo_ave"] >= 1.0) and s["RRo_max"].max() < 1.5, "apparent radius grows, capped at 1.5 Ro"
    assert np.all(np.diff(s["RRo_max"]) >= -1e-12), "the apparent radius never shrinks"
    assert s["psi_min"][-1] < lm.TRIAXIAL12["psi_b"] and s["n_bulk"][-1] > 0, "bulk response reached"
    assert s["n_bulk"][0] == 0
    part = ref["triaxial12"]["particles"]
    assert np.all(part["R_over_Ro"] >= 1.0) and np.all(part["psi"] <= 1.0 + 1e-12)
    assert len(np.unique(part["step"])) == 101


# ------------------------------------------------------------------ tableting200: physics and motion

def test_tableting_motion(ref):
    s = ref["tableting200"]["force_displacement"]
    p = lm.TABLETING200
    dt = p["dt"]
    comp = s["phase"] == 1
    n0 = p["settling_steps"]
    t = (s["step"][comp] - n0) * dt
    T = p["compression_steps"] * dt
    # upper punch: -stroke sin(pi t / T), to the CSV's 9 digits (1e-11 m)
    assert np.allclose(s["disp_upper"][comp], -p["stroke"] * np.sin(math.pi * t / T), rtol=0, atol=1e-11)
    ej = s["phase"] == 2
    te = (s["step"][ej] - n0 - p["compression_steps"]) * dt
    Te = p["ejection_steps"] * dt
    assert np.allclose(s["disp_lower"][ej], p["die_height"] * np.sin(math.pi / 2 * te / Te), rtol=0, atol=1e-11)
    assert np.allclose(s["disp_upper"][ej], 0.9 * s["disp_lower"][ej], rtol=0, atol=1e-11)
    assert np.all(np.diff(s["step"]) > 0), "one row per step"
    fl = s["phase"] == 3
    assert np.allclose(s["z_lower"][fl], p["die_height"]) and np.allclose(s["z_upper"][fl], 1.9 * p["die_height"])
    assert s["step"][-1] == n0 + p["compression_steps"] + p["ejection_steps"] + p["free_float_steps"]
    assert np.all(s["atoms"] == 200)


def test_tableting_density(ref):
    s = ref["tableting200"]["force_displacement"]
    p = lm.TABLETING200
    d = lm.read_data(BENCH / "spheres200.data")["diameter"]
    v_solid = (math.pi / 6 * d ** 3).sum()
    assert np.allclose(s["V_solid"], v_solid, rtol=1e-9)
    comp = s["phase"] == 1
    h = s["z_upper"][comp] - s["z_lower"][comp]
    # the compact is pressed to the stroke's end, 3 mm, to 1e-11 m (the CSV's 9 digits); its relative
    # density there is the solid volume over the die volume between the punches, to 1e-8
    assert h.min() == pytest.approx(p["die_height"] - p["stroke"], abs=1e-11)
    rho_max = v_solid / (math.pi * p["die_radius"] ** 2 * h.min())
    assert s["rel_density"][comp].max() == pytest.approx(rho_max, rel=1e-8)
    assert rho_max == pytest.approx(0.974, abs=1e-3)


def test_tableting_punch_forces(ref):
    s = ref["tableting200"]["force_displacement"]
    comp = s["phase"] == 1
    F = s["F_upper"][comp]
    h = s["z_upper"][comp] - s["z_lower"][comp]
    peak = F.max()
    for k in ("F_upper", "F_lower", "F_die_cap", "F_die_radial"):
        assert s[k].min() >= -1e-6 * peak, k      # compressive (a tensile damping blip of 8e-6 N allowed)
    assert np.all(s["F_upper"][s["phase"] != 1] == 0), "upper punch touches only while pressing"
    k = int(np.argmax(F))
    assert k == int(np.argmin(h)), "force peaks at the deepest punch position"
    # loading: the punch force never falls more than 0.5 % of its peak below its running maximum, and its mean
    # over successive 0.05 bands of relative density rises
    load = slice(0, k + 1)
    assert (np.maximum.accumulate(F[load]) - F[load]).max() < 0.005 * peak
    rho = s["rel_density"][comp][load]
    bands = np.arange(0.40, 0.975, 0.05)
    means = [F[load][(rho >= a) & (rho < b)].mean() for a, b in zip(bands[:-1], bands[1:])]
    assert np.all(np.diff(means) > 0)
    # quasi-static balance at the peak: the upper punch's load goes to the lower punch, the die's lower cap
    # (it lies in the lower punch's plane) and the die wall's friction, within 1 % (the rest: inertia and
    # particles touching the die's side and cap at once, whose per-atom contact record keeps one contact)
    j = np.flatnonzero(comp)[k]
    bottom = s["F_lower"][j] + s["F_die_cap"][j] + s["F_die_axial"][j]
    assert bottom == pytest.approx(s["F_upper"][j], rel=0.01)
    assert s["F_lower"][j] == pytest.approx(s["F_die_cap"][j], rel=1e-6), "two coincident bottom walls"
    # die friction is Coulomb with the walls' mu_s = 0.1 (5 % allowed: tangential damping, per-atom record)
    rad = s["F_die_radial"]
    on = rad > 1e-3
    assert np.all(np.abs(s["F_die_axial"][on]) <= 1.05 * lm.TABLETING200["mu_s_wall"] * rad[on])


def test_tableting_ejection_is_die_friction(ref):
    """While the lower punch pushes the compact up the die, its force is the die wall's friction plus the
    compact's weight: the mean over the ejection's middle half within 2 % of the mean axial die force plus
    the weight."""
    s = ref["tableting200"]["force_displacement"]
    p = lm.TABLETING200
    ej = np.flatnonzero(s["phase"] == 2)
    mid = ej[len(ej) // 4: 3 * len(ej) // 4]
    weight = p["density"] * s["V_solid"][0] * p["gravity"]
    assert s["F_lower"][mid].mean() == pytest.approx(-s["F_die_axial"][mid].mean() + weight, rel=0.02)
    assert s["F_die_radial"][mid].mean() > 0, "the compact keeps a radial stress in the die"


def test_tableting_summary_matches_series(ref):
    prov = ref["tableting200"]["provenance"]["summary"]
    s = ref["tableting200"]["force_displacement"]
    # the summary is made from every 10th step, the CSV keeps every 20th: peaks within 0.5 %
    assert prov["peak_upper_punch_force_N"] == pytest.approx(s["F_upper"].max(), rel=5e-3)
    assert prov["peak_upper_punch_force_N"] >= s["F_upper"].max()
    assert prov["rel_density_at_peak"] == pytest.approx(0.974, abs=1e-3)
    assert prov["n_bulk_at_peak"] > 100
    part = ref["tableting200"]["particles"]
    assert list(np.unique(part["step"]).astype(int)) == ref["tableting200"]["provenance"]["dump_steps_stored_in_particles_csv"]
    assert np.all(part["R_over_Ro"] >= 1.0) and part["R_over_Ro"].max() < 1.5
