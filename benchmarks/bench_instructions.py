"""What our dense step and LIGGGHTS's execute, counted by callgrind instead of timed (issue 22).

    bin/yade -n -j1 -x benchmarks/bench_instructions.py [nParticles=3000] [density=0.72] [steps=20] [kinds='frozen,relaxing']
                                                        [D1='49152,12,64'] [LL='1048576,16,64']

This host's speed changes by up to 2x from one minute to the next, so its timings compare only runs next
to each other. Callgrind counts what the code does instead: the instructions executed (Ir), and the misses
of a simulated first-level data cache (``D1``: size, ways, line; this machine's 48 KiB) and of a
simulated last level (``LL``: by default this machine's 1 MiB L2 per core, the level the dense step's
records do not fit in; its 32 MiB L3 holds them). For one binary and one input the counts are the same
whatever else the machine runs: an A/B of a change that keeps the results is then a matter of counts,
not of the host's mood. Both codes run bench_contact_loop.py's dense state (yade_ext.dense_state; made
if missing: 13 min to most of an hour), one thread, as ``frozen`` (every particle blocked, the punch stopped) and
``relaxing`` (the punch stopped, the particles free), energy tracking off; ``kinds='moving'`` counts
ours alone on the rows' step (the punch at 1 m/s, energy tracking on):

- ours (the standard engines with SphereContactLoop): a YADE process under callgrind with its
  instrumentation off until the state is loaded and 100 steps have run, then ``steps`` steps counted
  (client requests of benchmarks/callgrind_marks.c, compiled here);
- LIGGGHTS 3.8: the same packing written as bench_contact_loop.py writes it, with its elastic Hertz
  and with Thornton and Ning's elastic-plastic model (yade_ext.peers.liggghts.MODELS; neither is our
  law), run under callgrind twice, 100 warm-up steps then 0 and then ``steps`` steps; the difference
  of the two counts is the steps'.

Prints per particle-step the counts of both, the largest functions (inclusive), and ours / LIGGGHTS.
Instructions are not time (a miss to memory costs the time of ~100 of them), and LIGGGHTS's law is
simpler than ours: read the counts as where the work is, not as the issue's ratio. Not a test.
"""
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import yade_ext
from yade import O
from yade_ext import callgrind, dense_state, output, params, runner
from yade_ext.peers import liggghts

ROOT = Path(yade_ext.__file__).resolve().parent.parent
SCRIPT = ROOT / "benchmarks" / "bench_instructions.py"
b = params.read_params(dict(nParticles=3000, density=0.72, steps=20, kinds="frozen,relaxing", D1="49152,12,64", LL="1048576,16,64",
                            worker="", out=""))
EVENTS = callgrind.EVENTS
WARMUP = 100


def valgrind_command(out_file, instr_at_start):
    return ["valgrind", "--tool=callgrind", "--cache-sim=yes", f"--D1={b.D1}", f"--LL={b.LL}", f"--instr-atstart={'yes' if instr_at_start else 'no'}",
            f"--callgrind-out-file={out_file}"]


def ours_worker():
    """In the YADE under callgrind: load, warm up, count ``steps`` steps between the client requests."""
    import ctypes
    marks = ctypes.CDLL(b.worker)
    dense_state.load(b.nParticles, b.density, b.kinds)
    runner.run_steps(WARMUP)
    marks.yade_ext_count_start()
    runner.run_steps(b.steps)
    marks.yade_ext_count_stop()


def ours(kind, work, marks):
    out_file = work / f"ours_{kind}.out"
    env = dict(os.environ, OMP_NUM_THREADS="1", YADE_EXT_WRAPPER=" ".join(valgrind_command(out_file, instr_at_start=False)))
    r = subprocess.run([str(ROOT / "bin" / "yade"), "-n", "-j1", "-x", str(SCRIPT), f"worker={marks}", f"kinds={kind}",
                        f"nParticles={b.nParticles}", f"density={b.density}", f"steps={b.steps}"], env=env, capture_output=True, text=True)
    dumps = sorted(work.glob(f"ours_{kind}.out.*"))
    if r.returncode != 0 or not dumps:
        sys.exit(f"bench_instructions: ours under callgrind failed:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
    return callgrind.read(dumps[0])


def peer(kind, work, meta, model):
    """LIGGGHTS's counts of ``steps`` steps with its normal ``model`` on the packing in O: (warm-up + steps)
    minus (warm-up + 0)."""
    result = []
    for steps in (0, b.steps):
        run = work / f"liggghts_{model}_{kind}_{steps}"
        run.mkdir()
        atoms = dense_state.write_liggghts_input(run, meta, steps, kind == "relaxing", WARMUP, "bench_instructions", model)
        r = subprocess.run(valgrind_command(run / "cg.out", instr_at_start=True) + [liggghts.EXECUTABLE, "-in", "bench.in", "-echo", "none", "-log", "none"],
                           cwd=run, capture_output=True, text=True, env={"PATH": "/usr/bin:/bin", "OMP_NUM_THREADS": "1"})
        if r.returncode != 0 or f"for {steps} steps with {atoms} atoms" not in r.stdout:
            sys.exit(f"bench_instructions: LIGGGHTS under callgrind failed or lost atoms:\n{r.stdout[-3000:]}\n{r.stderr[-2000:]}")
        result.append(callgrind.read(run / "cg.out"))
    return callgrind.difference(result[1], result[0])


def show(who, totals, functions, n, patterns):
    print(f"  {who}: " + ", ".join(f"{e} {totals[e] / n:,.0f}" for e in EVENTS) + " per particle-step")
    shown = [(name, c) for name, c in functions.items() if any(re.search(p, name) for p in patterns)]
    for name, c in sorted(shown, key=lambda x: -x[1]["Ir"])[:8]:
        print(f"      {c['Ir'] / n:9,.0f} Ir {(c['DLmr'] + c['DLmw']) / n:7.2f} LL misses  {name[:110]}")


def main():
    meta = dense_state.ensure(b.nParticles, b.density, "bench_instructions")
    n = len(meta["ids"]) * b.steps
    work = (Path(b.out) if b.out else output.out_root() / "bench_instructions").resolve()
    work.mkdir(parents=True, exist_ok=True)
    marks = work / "callgrind_marks.so"
    subprocess.run(["gcc", "-shared", "-fPIC", "-O1", "-o", str(marks), str(ROOT / "benchmarks" / "callgrind_marks.c")], check=True)
    summary = {}
    for kind in b.kinds.split(","):
        with tempfile.TemporaryDirectory(dir=work) as tmp:
            tmp = Path(tmp)
            o_tot, o_fun = ours(kind, tmp, marks)
            print(f"{kind}: {len(meta['ids'])} particles at relative density {meta['density']:.3f}, {b.steps} steps counted after {WARMUP}, "
                  f"1 thread (D1 {b.D1}, LL {b.LL}):")
            show("ours    ", o_tot, o_fun, n, [r"::action\(\)$", r"lawStep|stepParticlePair|stepToolPair|asin|sincos"])
            summary[kind] = dict(ours=o_tot)
            # LIGGGHTS has no moving punch here: its counts are for the frozen and relaxing packings only
            peers = liggghts.MODELS if liggghts.available() and kind != "moving" else ()
            if peers:
                O.load(str(dense_state.paths(b.nParticles, b.density)[0]))  # the packing LIGGGHTS is given
            for model in peers:
                l_tot, l_fun = peer(kind, tmp, meta, model)
                show(f"LIGGGHTS {model}", l_tot, l_fun, n, [r"PairGran::compute\(|FixWallGran::post_force\(|initial_integrate|final_integrate|Neighbor::build"])
                summary[kind][f"liggghts_{model}"] = l_tot
                print(f"  ours / LIGGGHTS {model}: " + ", ".join(f"{e} {o_tot[e] / max(l_tot[e], 1):.2f}" for e in EVENTS))
    (work / "summary.json").write_text(json.dumps(dict(params=vars(b), particles=len(meta["ids"]), summary=summary), indent=1))


if b.worker:
    ours_worker()
else:
    main()
