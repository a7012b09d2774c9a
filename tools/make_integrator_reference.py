"""Store reference_data/integrator/newton_integrator.npz: the states and energy terms of the scenes of
tests/integrator_scenes.py as this build's NewtonIntegrator integrates them (bin/yade, one thread; use
tools/make_integrator_reference.sh). tests/test_newton_integrator.py compares the build with it.

It was made with YADE 2025.2.0 and patches 0001-0003, before patch 0004 changed when NewtonIntegrator
reads memory and how it adds its energy terms: so the test says that 0004 changed no result."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

import yade_ext  # noqa: E402

ROOT = Path(yade_ext.__file__).resolve().parent.parent  # (bin/yade -x runs the file without its __file__)
sys.path.insert(0, str(ROOT / "tests"))
import integrator_scenes as sc  # noqa: E402
from yade import O  # noqa: E402
from yade.wrapper import NewtonIntegrator  # noqa: E402

if O.numThreads != 1:
    raise SystemExit("make_integrator_reference: run with one thread (bin/yade -j1)")
arrays, energies = {"box:start": sc.box_start()}, {}
for name, settings in sc.BOX_SETTINGS.items():
    arrays[f"box:{name}"], energies[f"box:{name}"], _ = sc.run_box(NewtonIntegrator, settings, arrays["box:start"])
for name in sc.OTHER_SCENES:
    arrays[name], energies[name] = sc.run_other(name, NewtonIntegrator)
patches = sorted(p.name for p in (ROOT / "tools" / "yade-patches").glob("*.patch"))
commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
out = ROOT / "reference_data" / "integrator"
out.mkdir(parents=True, exist_ok=True)
np.savez(out / "newton_integrator.npz", **arrays)
(out / "newton_integrator.json").write_text(json.dumps(dict(
    energies=energies, made_by="tools/make_integrator_reference.sh", commit=commit, yade_patches=patches,
    note="every body's pos, vel, angVel, ori (the .npz, one array per scene) and the energy terms after the run; box:start: the box's radius, velocity and spin per sphere, from which it starts"), indent=1, sort_keys=True) + "\n")
print(f"make_integrator_reference: {len(arrays) - 1} scenes stored in {out} (commit {commit}, patches {patches})")
