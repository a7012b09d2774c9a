"""Fig 4.10 with both friction models: the random 2D assembly (Paper D) without friction, with
adhesion, with friction and with both, friction as the thesis writes it ('sliding', eq. 2.12) and as
a Mindlin spring with a Coulomb cap ('spring'), on several seeds.

    bin/yade -n -x scripts/friction_study_2d.py [seeds='1,2,3,4,5,6'] [nParticles=100]

Writes out/friction_study_2d/<description>/: runs.csv (one line per seed and configuration: compact
deformation at P2, P3 and the end, P2/P3 times, energy split), summary.json (per configuration
the ratios to the frictionless / non-adhesive run of the same seed: mean, min, max), and
fig410_models.png (hammer speed u(t) for one seed; ratios over seeds; energy split).
"""
# smoke: seeds='1' nParticles=16
import types

from yade_ext import output, params, plots2d, studies
from yade_ext.scenarios import assembly2d

p = params.read_params(dict(seeds="1,2,3,4,5,6", nParticles=100))
seeds = studies.parse_seeds(p.seeds)
base = dict(assembly2d.DEFAULTS, case="random", nParticles=p.nParticles, vtkInterval=0.0)
with output.RunDirectory("friction_study_2d", p.description) as run:
    rows, curves = [], {}
    for seed in seeds:
        for name, cfg in studies.FRICTION_CONFIGS.items():
            q = types.SimpleNamespace(description=f"{name}_seed{seed}", **dict(base, seed=seed, **cfg))
            _, _, _, summary = assembly2d.run(q)
            rows.append(studies.friction_row(name, seed, summary))
            if seed == seeds[0]:
                curves[name] = summary["curves"]
            print(f"friction_study_2d: seed {seed} {name}: compact deformation at P3 {rows[-1]['compact_P3_m'] * 1e6:.1f} µm, "
                  f"end {rows[-1]['compact_end_m'] * 1e6:.1f} µm", flush=True)
    summary = studies.friction_summary(rows)
    run.write_rows("runs.csv", rows)
    run.write_json("summary.json", dict(seeds=seeds, n_particles=p.nParticles, configurations=studies.FRICTION_CONFIGS, ratios=summary,
                                        runs=rows))
    plots2d.friction_models(run.path / "fig410_models.png", rows, curves, summary, seeds[0])
print(f"friction_study_2d: wrote {run.final}")
