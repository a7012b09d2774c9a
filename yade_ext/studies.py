"""Shared pieces of parameter studies that run a scenario many times (seeds, configurations) and
compare the runs: the friction-model study of the 2D assemblies (Fig 4.10, scripts/friction_study_2d.py)."""
import numpy as np

#: Fig 4.10's configurations, with both friction models (materials.FRICTION_MODELS).
FRICTION_CONFIGS = {
    "none": dict(friction=False, adhesion=False),
    "adhesion": dict(friction=False, adhesion=True),
    "friction_sliding": dict(friction=True, adhesion=False, frictionModel="sliding"),
    "friction_spring": dict(friction=True, adhesion=False, frictionModel="spring"),
    "friction_adhesion_sliding": dict(friction=True, adhesion=True, frictionModel="sliding"),
    "friction_adhesion_spring": dict(friction=True, adhesion=True, frictionModel="spring"),
}
#: Each configuration compared with the run of the same seed without the effect it adds.
FRICTION_BASELINES = {"adhesion": "none", "friction_sliding": "none", "friction_spring": "none",
                      "friction_adhesion_sliding": "adhesion", "friction_adhesion_spring": "adhesion"}
RATIO_KEYS = ("compact_P2_m", "compact_P3_m", "compact_end_m", "t_P3_s", "hammer_travel_m")


def parse_seeds(text):
    """'1,2,3' (or an int) -> [1, 2, 3]; each an integer >= 0."""
    items = [text] if isinstance(text, int) else [s for s in str(text).replace(" ", "").split(",") if s]
    try:
        seeds = [int(s) for s in items]
    except ValueError:
        raise ValueError(f"seeds={text!r} must be a comma-separated list of integers") from None
    if not seeds or any(s < 0 for s in seeds):
        raise ValueError(f"seeds={text!r} must list at least one integer >= 0")
    return seeds


def friction_row(name, seed, summary):
    """One line of the study: compact deformation at P2, P3 and the end of the run, times, and the
    energy split as fractions of the hammer's initial energy (kinetic left = what is neither stored
    nor dissipated at the end: the rebounding hammer and the particles)."""
    e0 = summary["energy_initial_J"]
    e = summary["energies_final_J"]
    pts = summary["points"]
    return dict(config=name, seed=seed,
                compact_P2_m=pts["P2"]["compact_deformation_m"], compact_P3_m=pts["P3"]["compact_deformation_m"],
                compact_end_m=summary["final_compact_deformation_m"], t_P2_s=pts["P2"]["t_s"], t_P3_s=pts["P3"]["t_s"],
                hammer_travel_m=pts["P3"]["hammer_displacement_m"],
                plastic_fraction=e["plasticDissipation"] / e0, friction_fraction=e["frictionDissipation"] / e0,
                adhesion_fraction=e["adhesionWork"] / e0, stored_fraction=e["elasticStored"] / e0,
                kinetic_fraction=e["kinetic"] / e0, energy_balance_rel_error=summary["energy_balance_rel_error"])


def friction_summary(rows):
    """Per configuration with a baseline: ratio of each RATIO_KEYS quantity to the baseline's on
    the same seed (mean, min, max over seeds), and the mean energy split of every configuration."""
    by = {(r["config"], r["seed"]): r for r in rows}
    seeds = sorted({r["seed"] for r in rows})
    out = {}
    for cfg in FRICTION_CONFIGS:
        runs = [by[(cfg, s)] for s in seeds if (cfg, s) in by]
        if not runs:
            continue
        d = {k: float(np.mean([r[k] for r in runs])) for k in
             ("plastic_fraction", "friction_fraction", "adhesion_fraction", "stored_fraction", "kinetic_fraction")}
        base = FRICTION_BASELINES.get(cfg)
        if base is not None:
            for k in RATIO_KEYS:
                ratios = [by[(cfg, s)][k] / by[(base, s)][k] for s in seeds if (cfg, s) in by and (base, s) in by]
                d[f"{k}_ratio"] = dict(mean=float(np.mean(ratios)), min=float(np.min(ratios)), max=float(np.max(ratios)),
                                       baseline=base)
        out[cfg] = d
    return out
