"""yade_ext.callgrind, the reading of callgrind's counts for benchmarks/bench_instructions.py: totals of an
output file, inclusive counts per function from callgrind_annotate's table, and the difference of two
runs. On text in the formats valgrind 3.19 writes (no valgrind needed); one run of a real program under
valgrind when valgrind is there."""
import shutil
import subprocess

import pytest

from yade_ext import callgrind

OUT_FILE = """# callgrind format
version: 1
creator: callgrind-3.19.0
events: Ir Dr Dw I1mr D1mr D1mw ILmr DLmr DLmw
fl=(1) a.c
fn=(1) main
3 5 2 1 0 0 0 0 0 0
summary: 573129 143113 61911 2254 2887 1193 1999 2051 1129
totals: 573127 143113 61911 2253 2887 1193 1998 2051 1129
"""

ANNOTATED = """--------------------------------------------------------------------------------
Ir               D1mr           D1mw           DLmr           DLmw            file:function
--------------------------------------------------------------------------------
1,573,129 (100.0%) 2,887 (100.0%) 1,193 (100.0%) 2,051 (100.0%) 1,129 (100.0%)  PROGRAM TOTALS
1,328,967 (57.40%) 2,196 (76.07%)   794 (66.55%) 1,749 (85.28%)   771 (68.29%)  ???:yade::SphereContactLoop::action() [/x/libyade_ext.so]
  328,292 ( 5.28%)     0            772 (64.71%)     0            749 (66.34%)  /src/cpp/ContactStep.hpp:yade::epa::advanceContact<double>(int, double) [/x/libyade_ext.so]
    6,968 ( 1.22%)    10 ( 0.35%)     8 ( 0.67%)    10 ( 0.49%)     8 ( 0.71%)  /src/cpp/Other.hpp:yade::epa::advanceContact<double>(int, double) [/x/libyade_ext.so]
       12 ( 0.00%)     1 ( 0.03%)     0              0              0           ./elf/rtld.c:_dl_start [/usr/lib/ld.so]
"""


def test_totals_are_the_summary_line_under_the_events_line():
    t = callgrind.totals(OUT_FILE)
    assert t == dict(Ir=573129, Dr=143113, Dw=61911, I1mr=2254, D1mr=2887, D1mw=1193, ILmr=1999, DLmr=2051, DLmw=1129)
    with pytest.raises(ValueError, match="not a callgrind output file"):
        callgrind.totals("events: Ir\n")


def test_functions_read_the_table_without_separators_files_and_libraries():
    f = callgrind.functions(ANNOTATED)
    assert set(f) == {"yade::SphereContactLoop::action()", "yade::epa::advanceContact<double>(int, double)", "_dl_start"}
    assert f["yade::SphereContactLoop::action()"] == dict(Ir=1328967, D1mr=2196, D1mw=794, DLmr=1749, DLmw=771)
    # zeros are printed without a percentage; a name listed again (inlined from another file): its larger line
    assert f["yade::epa::advanceContact<double>(int, double)"] == dict(Ir=328292, D1mr=0, D1mw=772, DLmr=0, DLmw=749)
    assert f["_dl_start"] == dict(Ir=12, D1mr=1, D1mw=0, DLmr=0, DLmw=0)


def test_difference_is_the_longer_run_minus_the_shorter():
    longer = (dict(Ir=1000, DLmr=30), {"f": dict(Ir=700, DLmr=20), "g": dict(Ir=50, DLmr=1)})
    shorter = (dict(Ir=400, DLmr=10), {"f": dict(Ir=100, DLmr=5)})
    t, f = callgrind.difference(longer, shorter)
    assert t == dict(Ir=600, DLmr=20)
    assert f == {"f": dict(Ir=600, DLmr=15), "g": dict(Ir=50, DLmr=1)}


@pytest.mark.skipif(shutil.which("valgrind") is None or shutil.which("callgrind_annotate") is None, reason="valgrind not installed")
def test_a_real_run_counts_more_for_more_work(tmp_path):
    """Callgrind's counts are exact: a shell loop of 2000 iterations executes more instructions than one
    of 20, and the shell's own startup is in both (their difference is the loops')."""
    runs = []
    for n in (20, 2000):
        out = tmp_path / f"cg{n}.out"
        subprocess.run(["valgrind", "--tool=callgrind", "--cache-sim=yes", f"--callgrind-out-file={out}", "/bin/sh", "-c",
                        f"i=0; while [ $i -lt {n} ]; do i=$((i+1)); done"], check=True, capture_output=True, timeout=300)
        runs.append(callgrind.read(out))
    (t, f) = callgrind.difference(runs[1], runs[0])
    assert t["Ir"] > 0 and runs[0][0]["Ir"] > 0
    assert set(t) == set(callgrind.EVENTS)
    assert any(c["Ir"] > 0 for c in f.values())
