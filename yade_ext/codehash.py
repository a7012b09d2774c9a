"""Fingerprints of code by its content, not its comments: what a cached result (a settled fill)
is keyed on, so that a change of the code that made it gives a new key and a comment does not.

- Python: the module's syntax tree (``ast.dump``) without its docstrings;
- C and C++: the source with ``//`` and ``/* */`` comments removed (string and character literals
  kept as they are) and runs of white space made one space;
- shell: lines without their ``#`` comments, white space collapsed;
- anything else (patches): the bytes as they are.
"""
import ast
import functools
import hashlib
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def python_code(text):
    """The code of a Python module: its syntax tree without docstrings (comments are not in it)."""
    tree = ast.parse(text)
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) and node.body:
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and isinstance(first.value.value, str):
                node.body = node.body[1:] or [ast.Pass()]
    return ast.dump(tree, annotate_fields=False)


def c_code(text):
    """C/C++ source without comments (a small scanner: a ``//`` inside a string is not a comment)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(text[i:j + 1])
            i = j + 1
        elif text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            out.append(" ")
            i = n if j < 0 else j + 2
        else:
            out.append(c)
            i += 1
    return re.sub(r"\s+", " ", "".join(out)).strip()


def shell_code(text):
    """Shell script lines without comments (``#`` at the start of a word), white space collapsed."""
    lines = (re.sub(r"(^|\s)#.*$", "", line) for line in text.splitlines())
    return re.sub(r"\s+", " ", "\n".join(lines)).strip()


def code_of(path):
    """The content of one file that counts as code (see the module's doc)."""
    path = Path(path)
    return _code(path.suffix, path.read_text())


@functools.lru_cache(maxsize=256)
def _code(suffix, text):
    """(cached by content: a fill key reads the same dozen files each time)"""
    if suffix == ".py":
        return python_code(text)
    if suffix in (".cpp", ".hpp", ".h", ".cc", ".c"):
        return c_code(text)
    if suffix == ".sh":
        return shell_code(text)
    return text


def fingerprint(patterns, root=ROOT):
    """sha256 (hex) of the code of the files matching ``patterns`` (glob patterns relative to
    ``root``), each with its relative path, in sorted order. A pattern matching nothing is an error
    (a renamed file must not silently drop out of a key)."""
    root = Path(root)
    h = hashlib.sha256()
    for pattern in patterns:
        files = sorted(root.glob(pattern))
        if not files:
            raise FileNotFoundError(f"codehash: no file matches {pattern!r} under {root}")
        for f in files:
            h.update(str(f.relative_to(root)).encode() + b"\0" + code_of(f).encode() + b"\0")
    return h.hexdigest()
