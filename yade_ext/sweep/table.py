"""The rows of a yade-batch table as yade-sweep runs them (:func:`read_rows`), and whether a row's
result is already there for the same values (:func:`result_is_current`)."""
import json
from dataclasses import dataclass
from pathlib import Path

from .files import PARAMS_FILE, SUMMARY_FILE


@dataclass
class Row:
    line: int
    description: str  # as yade-batch / read_params name the result directory
    values: dict  # column -> value as written in the table ('description' and '!' columns excluded)
    threads: int = None  # the row's !THREADS / !OMP_NUM_THREADS, None = --threads-per-job


def result_name(description):
    """The result directory's name for a table description (as yade_ext.params.read_params makes it)."""
    return "".join(c if (c.isalnum() or c in "-_=.") else "_" for c in description)


def read_rows(table):
    """The rows of a yade-batch table, read with YADE's own TableParamReader (same parsing, same
    synthesized descriptions, '=' repeats). ValueError for columns yade-sweep cannot honour and for
    two rows that would write the same result directory."""
    from yade.utils import TableParamReader  # YADE's parser; needs YADE's Python package
    table = Path(table)
    if not table.is_file():
        raise ValueError(f"table {str(table)!r} does not exist")
    rows, seen = [], {}
    for line, cols in sorted(TableParamReader(str(table)).paramDict().items()):
        threads = None
        for col, value in cols.items():
            if col in ("!THREADS", "!OMP_NUM_THREADS"):
                try:
                    threads = int(value)
                except ValueError:
                    raise ValueError(f"{table}: line {line}: column {col}={value!r} must be an integer") from None
                if threads < 1:
                    raise ValueError(f"{table}: line {line}: column {col}={value!r} must be >= 1")
            elif col.startswith("!"):
                raise ValueError(f"{table}: line {line}: column {col!r} is not supported by yade-sweep "
                                 "(only !THREADS / !OMP_NUM_THREADS; the script is the command-line argument)")
        name = result_name(cols["description"])
        if name in seen:
            raise ValueError(f"{table}: lines {seen[name]} and {line} both have description {name!r} "
                             "(they would write the same result directory)")
        seen[name] = line
        values = {k: v for k, v in cols.items() if k != "description" and not k.startswith("!")}
        rows.append(Row(line, name, values, threads))
    if not rows:
        raise ValueError(f"table {str(table)!r} has no rows")
    return rows


def result_is_current(result_dir, row):
    """True when ``result_dir`` holds a finished result (summary.json) made for exactly this row's
    values with no command-line overrides (its params.json)."""
    result_dir = Path(result_dir)
    if not (result_dir / SUMMARY_FILE).is_file():
        return False
    try:
        params = json.loads((result_dir / PARAMS_FILE).read_text())
    except (OSError, ValueError):
        return False  # made before params.json existed, or unreadable: parameters unknown, so rerun
    return params.get("row") == row.values and not params.get("argv")
