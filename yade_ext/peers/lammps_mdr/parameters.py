"""The two scenes' parameters (LAMMPS's examples as shipped with stable 22 Jul 2025) and the moduli derived from them."""
from __future__ import annotations



#: Version of LAMMPS the references were made with (the PyPI wheel lammps==2025.7.22.4.0).
LAMMPS_VERSION = "22 Jul 2025 - Update 4"

# ------------------------------------------------------------------------------------------------
# The two scenes: the parameters of LAMMPS's examples as shipped with stable 22 Jul 2025 (the
# versions whose logs are log.4Feb25.*.g++.1). Our inputs set the same numbers; the tests and the
# documentation read them from here.

TRIAXIAL12 = {
    "n": 12,
    # diameters of the example's 12 spheres (m): six 0.8, two 1.0, four 1.2
    "diameters": (0.8,) * 6 + (1.0,) * 2 + (1.2,) * 4,
    "density": 1000.0,          # kg/m3
    "box_half_width": 1.5,      # m: the six walls start at +-1.5
    "wall_rate": 1e-5,          # m per step, each wall inward (10 m/s at dt = 1e-6 s)
    "disp_max": 0.499,          # m, each wall: the box goes from 3 m to 2.002 m
    "dt": 1e-6,
    "steps": 49900,
    "E": 1e9, "nu": 0.3, "Y": 50e6, "gamma": 0.0, "psi_b": 0.5, "eta_n0": 0.2, "damping_type": 1,
    "R_ref": 0.5,               # the radius in k_t = 2/7 E R
    "x_gamma_t": 0.0, "mu_s": 0.5,
}

TABLETING200 = {
    "n": 200,
    "d_min": 0.88e-3, "d_max": 1.32e-3,   # m: uniform diameters, 1.1 mm +-20 %
    "density": 1560.0,
    "die_radius": 4e-3, "die_height": 1e-2,
    "dt": 4e-6,
    "settling_steps": 5000,               # round(0.02 s / dt)
    "stroke": 0.7e-2,                     # 0.7 die heights: upper punch from 10 mm down to 3 mm
    "vel_upper": 0.25,                    # m/s, sets the compression length below
    "compression_steps": 14000,           # 2 round(stroke / vel / dt): down (7000) and back up (7000)
    "ejection_steps": 14000,              # lower punch up by one die height, upper punch 0.9 of it
    "free_float_steps": 5000,
    "E": 5e6, "nu": 0.4, "Y": 1.9e5, "gamma": 2.0, "gamma_wall": 0.0, "psi_b": 0.5, "eta_n0": 0.2,
    "damping_type": 1,
    "R_ref": 0.44e-3 * 1.25,              # 0.55 mm, in k_t and k_roll
    "x_gamma_t": 1.0, "mu_s": 0.7, "mu_s_wall": 0.1,
    "mu_roll": 0.6, "gamma_roll": 0.0,    # k_roll = 2.25 mu_roll^2 E R_ref
    "gravity": 9.81,
}


def kt(params):
    """Tangential stiffness k_t = 2/7 E R_ref of the examples (N/m)."""
    return 2.0 / 7.0 * params["E"] * params["R_ref"]


def k_roll(params):
    """Rolling stiffness k_roll = 2.25 mu_roll^2 E R_ref of in.tableting.200 (N/m)."""
    return 2.25 * params["mu_roll"] ** 2 * params["E"] * params["R_ref"]


def bulk_modulus(params):
    """kappa = E / (3 (1 - 2 nu)): the bulk modulus the mdr model uses for its bulk response."""
    return params["E"] / (3.0 * (1.0 - 2.0 * params["nu"]))


def plane_strain_modulus(params):
    """E / (1 - nu^2): the modulus of one particle against a rigid flat in the mdr model."""
    return params["E"] / (1.0 - params["nu"] ** 2)
