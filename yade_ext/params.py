"""Scenario parameters: defaults, then a yade-batch table row, then ``name=value`` arguments.

    p = params.read_params(dict(nParticles=100, adhesion=False))
    # bin/yade-batch scripts/tables/x.table scripts/x.py   -> the row's values, description
    # bin/yade -x scripts/x.py nParticles=50 adhesion=True  -> command-line overrides

Values from the table and from the command line are Python expressions (as in YADE's
readParamsFromTable: strings need quotes in a table); a bare word on the command line that is not
an expression is taken as a string. An unknown name is an error that names it.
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


def read_params(defaults, argv=None):
    """Return a namespace with every key of ``defaults`` plus ``description`` (the table row's
    description, ``default`` outside yade-batch, or ``default_<args>`` with command-line overrides)."""
    from yade import O, utils
    defaults = dict(defaults)
    if "description" in defaults:
        raise ValueError("'description' is reserved")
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
    return types.SimpleNamespace(description=description, **values)


def table_rows(path, defaults):
    """Rows of a yade-batch table as {description: namespace of all parameters} (defaults + row),
    read with YADE's own TableParamReader, values evaluated as readParamsFromTable does."""
    from yade.utils import TableParamReader
    rows = {}
    for line, row in sorted(TableParamReader(str(path)).paramDict().items()):
        values = dict(defaults)
        for k, v in row.items():
            if k == "description" or k.startswith("!"):
                continue
            if k not in defaults:
                raise ValueError(f"{path}: line {line}: unknown parameter {k!r}")
            values[k] = defaults[k] if v == "*" else eval(v, dict(vars(math)))
        check_types(values, defaults)
        rows[row["description"]] = types.SimpleNamespace(description=row["description"], **values)
    return rows
