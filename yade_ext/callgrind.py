"""Reading valgrind's callgrind counts (benchmarks/bench_instructions.py): the totals of an output file
and the inclusive counts of its functions as ``callgrind_annotate --inclusive=yes`` prints them.

Callgrind counts the instructions a program executes (Ir) and, with ``--cache-sim=yes``, the misses of
a simulated cache: the same numbers for the same binary and input whatever else the machine does,
which timings on a shared host are not. Pure text parsing, tested without valgrind.
"""
import re
import subprocess

#: The events the benchmarks read: instructions, first-level data misses (read, write), last-level misses.
EVENTS = ("Ir", "D1mr", "D1mw", "DLmr", "DLmw")

_COUNT = r"[\d,]+(?: \(\s*[\d.]+%\))?"


def totals(text):
    """{event: count} of a callgrind output file's text (its ``summary:``/``totals:`` line under ``events:``)."""
    events = re.search(r"^events: (.*)$", text, re.M)
    total = re.search(r"^(?:summary|totals): (.*)$", text, re.M)
    if not events or not total:
        raise ValueError("not a callgrind output file: no 'events:' or 'summary:' line")
    return dict(zip(events.group(1).split(), map(int, total.group(1).split())))


def functions(annotated, events=EVENTS):
    """{function: {event: count}} of ``callgrind_annotate --show=<events>`` output (inclusive or not):
    the function's name without its file and library, counts without thousands separators; of a name
    listed more than once (parts inlined from other files) the line with the most of the first event."""
    row = re.compile(r"^\s*((?:%s\s+){%d})(\S.*?)(?: \[[^\]]*\])?\s*$" % (_COUNT, len(events)))
    out = {}
    for line in annotated.splitlines():
        m = row.match(line)
        if not m or m.group(2) == "PROGRAM TOTALS":
            continue
        values = [int(v.split()[0].replace(",", "")) for v in re.findall(_COUNT, m.group(1))]
        name = m.group(2).split(":", 1)[1] if ":" in m.group(2).split("(")[0].split("::")[0] else m.group(2)
        counts, name = dict(zip(events, values)), name.strip()
        # a function inlined from another file is listed again under that file: the function's own line is the larger
        if name not in out or counts[events[0]] > out[name][events[0]]:
            out[name] = counts
    return out


def read(out_file, events=EVENTS):
    """(totals, inclusive functions) of the callgrind output file ``out_file``, the functions of up to
    99 % of the cost (callgrind_annotate's threshold)."""
    with open(out_file, errors="replace") as f:
        text = f.read()
    r = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=99", f"--show={','.join(events)}", str(out_file)],
                       capture_output=True, text=True, check=True)
    all_totals = totals(text)
    return {e: all_totals.get(e, 0) for e in events}, functions(r.stdout, events)


def difference(longer, shorter):
    """The counts of ``longer`` minus those of ``shorter``, both (totals, functions) as read() gives them:
    the cost of the extra steps of a run that differs from the other only by those steps."""
    (t1, f1), (t0, f0) = longer, shorter
    return ({e: t1[e] - t0.get(e, 0) for e in t1},
            {n: {e: c[e] - f0.get(n, {}).get(e, 0) for e in c} for n, c in f1.items()})
