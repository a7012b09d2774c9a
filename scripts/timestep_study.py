"""Time-step study: every scenario at several factors f_t of eq. (3.3) (timestepFactor), every
reported quantity against the run at the smallest factor, and the energy balances.

    bin/yade -n -x scripts/timestep_study.py [factors='0.005,0.01,0.02,0.05,0.1,0.2'] [cases='chain_paperA,piston_die_D,hex,random']

Writes out/timestep_study/<description>/: results.json (per case and factor: quantities, energy
balance, steps, wall-clock), deviations.csv, summary.json (the recommended factor: the largest with
every quantity within 0.5 % of the smallest factor's run, or, for a quantity that a 1e-9 change of
the impact velocity already changes by more than 1e-4 (chaotic runs), within twice that change;
every energy balance within 1e-4) and timestep_study.png.
"""
# smoke: factors='0.05,0.1' cases='chain_paperA'
from yade_ext import convergence, output, params, plots

p = params.read_params(dict(factors=",".join(str(f) for f in convergence.FACTORS), cases=",".join(convergence.cases())))
factors = sorted(float(f) for f in str(p.factors).split(",") if f.strip())
names = [c for c in str(p.cases).split(",") if c.strip()]
unknown = sorted(set(names) - set(convergence.cases()))
if unknown or not factors or min(factors) <= 0:
    raise ValueError(f"cases={p.cases!r} / factors={p.factors!r}: known cases {sorted(convergence.cases())}, factors > 0")
with output.RunDirectory("timestep_study", p.description) as run:
    results = {}
    for name in names:
        results[name] = {}
        for f in factors:
            r = convergence.run_case(name, f)
            results[name][f] = r
            state = r.get("refused") or f"energy balance {r['energy_balance_rel_error']:.2e}, {r['steps']} steps, {r['wall_clock_s']:.1f} s"
            print(f"timestep_study: {name} f_t={f}: {state}", flush=True)
    # sensitivity: the smallest factor again with the impact velocity changed by 1e-9
    perturbed = {name: convergence.run_case(name, factors[0], perturb=True) for name in names}
    sens = convergence.sensitivity(results, perturbed)
    allowed = convergence.tolerances(sens)
    for name, d in sens.items():
        print(f"timestep_study: {name}: change by a 1e-9 perturbation: " + ", ".join(f"{q} {v:.1e}" for q, v in d.items()), flush=True)
    dev = convergence.deviations(results)
    best = convergence.recommend(results, allowed=allowed)
    strict = convergence.recommend(results)
    rows = [dict(case=c, factor=f, quantity=q, relative_deviation=v) for c, d in dev.items() for f, qs in d.items() for q, v in qs.items()]
    run.write_rows("deviations.csv", rows)
    run.write_json("results.json", {c: {str(f): r for f, r in d.items()} for c, d in results.items()})
    run.write_json("summary.json", dict(factors=factors, cases=names, recommended_factor=best, strict_recommended_factor=strict,
                                        quantity_rtol=convergence.QUANTITY_RTOL, energy_tol=convergence.ENERGY_TOL,
                                        perturbation=convergence.PERTURBATION, sensitivity=sens, allowed_deviation=allowed))
    plots.timestep_study(run.path / "timestep_study.png", results, dev, best)
print(f"timestep_study: recommended timestepFactor = {best} (every quantity within 0.5 %, or within twice what a 1e-9 change "
      f"of the impact velocity does for chaotic ones; strictly within 0.5 %: {strict}); wrote {run.final}")
