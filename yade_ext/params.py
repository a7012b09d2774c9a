"""Scenario parameters: defaults, then a yade-batch table row, then ``name=value`` arguments.

    p = params.read_params(dict(nParticles=100, adhesion=False))
    # bin/yade-batch scripts/tables/x.table scripts/x.py   -> the row's values, description
    # bin/yade -x scripts/x.py nParticles=50 adhesion=True  -> command-line overrides

Values from the table and from the command line are Python expressions (as in YADE's
readParamsFromTable: strings need quotes in a table); a bare word on the command line that is not
an expression is taken as a string. An unknown name is an error that names it.

Physical ranges: each scenario module declares, next to its DEFAULTS (a :class:`Defaults`), the
allowed values of every parameter (``PARAMETER_RANGES = dict(impactVelocity=positive(),
steelFraction=fraction(), ...)``, attached as ``DEFAULTS.ranges``); read_params checks them, and so
does the module before it builds anything (:func:`check_ranges`): a bad value is a ValueError naming
the parameter, its value and the allowed range. Bounds may name another parameter
(``interval(0, "maxTime", low_open=True)``: a sampling interval no longer than the run).
"""
import ast
import math
import sys
import types


def _parse_value(text):
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        pass
    try:  # allow math expressions such as 2*pi or 1e-6*5
        return eval(text, {"__builtins__": {}}, dict(vars(math)))
    except Exception:
        return text


# Each kind of range: describe(p) -> text of the allowed values; problem(value, p) -> None when the
# value is allowed, else a detail string ('' when the allowed range says it all).


class Range:
    """Allowed values of a numeric parameter: ``low``/``high`` (None = unbounded, a string = the
    value of that other parameter), each bound closed unless ``*_open``; ``integer`` for counts,
    seeds and the like."""

    def __init__(self, low=None, high=None, low_open=False, high_open=False, integer=False):
        self.low, self.high, self.low_open, self.high_open, self.integer = low, high, low_open, high_open, integer

    @staticmethod
    def _bound(b, p):
        return (getattr(p, b), f"{b}={getattr(p, b)!r}") if isinstance(b, str) else (b, repr(b))

    def describe(self, p):
        kind = "an integer" if self.integer else "a number"
        lo, lo_text = self._bound(self.low, p) if self.low is not None else (None, "")
        hi, hi_text = self._bound(self.high, p) if self.high is not None else (None, "")
        if hi is None:
            return f"{kind} {'>' if self.low_open else '>='} {lo_text}" if lo is not None else kind
        if lo is None:
            return f"{kind} {'<' if self.high_open else '<='} {hi_text}"
        return f"{kind} in {'(' if self.low_open else '['}{lo_text}, {hi_text}{')' if self.high_open else ']'}"

    def problem(self, v, p):
        return None if self._ok(v, p) else ""

    def _ok(self, v, p):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            return False
        if self.integer and not float(v).is_integer():
            return False
        lo = self._bound(self.low, p)[0] if self.low is not None else None
        hi = self._bound(self.high, p)[0] if self.high is not None else None
        if lo is not None and not (v > lo if self.low_open else v >= lo):
            return False
        return hi is None or (v < hi if self.high_open else v <= hi)


class OneOf:
    """A parameter taking one of a few values (e.g. a stop criterion)."""

    def __init__(self, *choices):
        self.choices = choices

    def describe(self, p):
        return "one of " + ", ".join(repr(c) for c in self.choices)

    def problem(self, v, p):
        return None if any(type(v) is type(c) and v == c for c in self.choices) else ""


class Validated:
    """A parameter checked by ``validate(value, p)`` (raising ValueError with the detail, e.g. an
    index set parsed against nParticles), allowed values described by ``allowed``."""

    def __init__(self, validate, allowed):
        self.validate, self.allowed = validate, allowed

    def describe(self, p):
        return self.allowed

    def problem(self, v, p):
        try:
            self.validate(v, p)
        except (ValueError, TypeError, AttributeError) as e:
            return str(e)
        return None


def positive(integer=False):
    return Range(0, None, low_open=True, integer=integer)


def non_negative(integer=False):
    return Range(0, None, integer=integer)


def fraction():
    return Range(0, 1)


def at_least(n, integer=True):
    return Range(n, None, integer=integer)


def interval(low, high, low_open=False, high_open=False, integer=False):
    return Range(low, high, low_open, high_open, integer)


def flag():
    return OneOf(False, True)


class Defaults(dict):
    """A scenario's default parameter values (a plain dict to everything else) carrying the allowed
    values of its parameters, ``ranges`` ({name: Range | OneOf | Validated}): read_params checks
    them, so that a script stops on a bad value before it opens its result directory."""

    def __init__(self, *args, **kw):
        super().__init__(*args, **kw)
        self.ranges = {}


def check_ranges(p, ranges):
    """Raise a ValueError naming the first parameter of ``p`` (a namespace) outside its range in
    ``ranges`` ({name: Range | OneOf | Validated}), with its value and the allowed range. Checked in
    the order of ``ranges``, so a bound that names another parameter is checked after it."""
    for name, spec in ranges.items():
        if not hasattr(p, name):
            raise ValueError(f"parameter {name} is missing")
        v = getattr(p, name)
        detail = spec.problem(v, p)
        if detail is not None:
            raise ValueError(f"parameter {name}={v!r} is outside its allowed range: {spec.describe(p)}" + (f" ({detail})" if detail else ""))
    return p


def parse_assignments(argv, defaults):
    """``['a=1', 'b=x']`` -> dict, checking names against ``defaults``."""
    out = {}
    for arg in argv:
        if "=" not in arg:
            raise ValueError(f"argument {arg!r} is not of the form name=value")
        name, text = arg.split("=", 1)
        name = name.strip()
        if name not in defaults:
            raise ValueError(f"unknown parameter {name!r}; known parameters: {', '.join(sorted(defaults))}")
        out[name] = _parse_value(text.strip())
    return out


def check_types(values, defaults):
    """Ints where ints are expected, bools where bools are, numbers where floats are."""
    for k, default in defaults.items():
        v = values[k]
        if isinstance(default, bool):
            if not isinstance(v, bool):
                raise ValueError(f"parameter {k}={v!r} must be True or False")
        elif isinstance(default, int) and not isinstance(default, bool):
            if isinstance(v, float) and v.is_integer():
                values[k] = int(v)
            elif not isinstance(v, int) or isinstance(v, bool):
                raise ValueError(f"parameter {k}={v!r} must be an integer")
        elif isinstance(default, float):
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ValueError(f"parameter {k}={v!r} must be a number")
            values[k] = float(v)
            if not math.isfinite(values[k]):
                raise ValueError(f"parameter {k}={v!r} must be finite")
    return values


def table_value(path, line, column, text):
    """A yade-batch table cell evaluated as YADE's readParamsFromTable does (a Python expression,
    with math's names), but a cell that is not an expression (a bare word such as ``release``
    instead of ``'release'``) is a ValueError naming the table, line, column and value instead of
    YADE's bare NameError."""
    try:
        return eval(text, dict(vars(math)))
    except Exception as e:
        raise ValueError(f"{path}: line {line}: column {column}: value {text!r} is not a Python expression "
                         f"({type(e).__name__}: {e}); strings need quotes in a table, e.g. '{text}'") from None


def _table_row_values(path, line, row, defaults):
    """Parameter values of one table row (defaults for the others), every cell checked first."""
    values = dict(defaults)
    for k, v in row.items():
        if k == "description" or k.startswith("!"):
            continue
        if k not in defaults:
            raise ValueError(f"{path}: line {line}: unknown parameter {k!r} (column); known parameters: {', '.join(sorted(defaults))}")
        values[k] = defaults[k] if v == "*" else table_value(path, line, k, v)
    try:
        check_types(values, defaults)
    except ValueError as e:
        raise ValueError(f"{path}: line {line}: {e}") from None
    return values


def _batch_table_line():
    """(table path, line) of the yade-batch job we run in ($YADE_BATCH=table:line), else None."""
    import os
    spec = os.environ.get("YADE_BATCH", "")
    if not spec:
        return None
    path, _, line = spec.rpartition(":")
    return path, int(line)


def read_params(defaults, argv=None):
    """Return a namespace with every key of ``defaults`` plus ``description`` (the table row's
    description, ``default`` outside yade-batch, or ``default_<args>`` with command-line overrides)."""
    from yade import O, utils
    ranges = getattr(defaults, "ranges", {})
    defaults = dict(defaults)
    if "description" in defaults:
        raise ValueError("'description' is reserved")
    batch = _batch_table_line()
    if batch is not None:
        # check the row's cells with errors naming line, column and value before YADE evaluates
        # them (it would stop with a bare NameError); a missing line stays YADE's error
        path, line = batch
        row = utils.TableParamReader(path).paramDict().get(line)
        if row is not None:
            _table_row_values(path, line, row, defaults)
    utils.readParamsFromTable(noTableOk=True, unknownOk=False, **defaults)
    import yade.params.table as table
    values = {k: getattr(table, k) for k in defaults}
    argv = sys.argv[1:] if argv is None else list(argv)
    overrides = parse_assignments(argv, defaults)
    values.update(overrides)
    check_types(values, defaults)
    description = O.tags["description"] if O.tags["line"] != "l!" else "default"
    if overrides:
        description += "_" + "_".join(f"{k}={v}" for k, v in sorted(overrides.items()))
    description = "".join(c if (c.isalnum() or c in "-_=.") else "_" for c in description)
    return check_ranges(types.SimpleNamespace(description=description, **values), ranges)


def table_rows(path, defaults):
    """Rows of a yade-batch table as {description: namespace of all parameters} (defaults + row),
    read with YADE's own TableParamReader, values evaluated as readParamsFromTable does (errors name
    the line, the column and the value)."""
    from yade.utils import TableParamReader
    rows = {}
    for line, row in sorted(TableParamReader(str(path)).paramDict().items()):
        values = _table_row_values(path, line, row, defaults)
        rows[row["description"]] = types.SimpleNamespace(description=row["description"], **values)
    return rows
