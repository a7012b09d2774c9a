"""Sphinx extension of the yade_ext documentation: pages generated from the code at build time.

Directives
  ``.. scenario-parameters:: yade_ext.scenarios.chain``
      A table of the module's ``DEFAULTS`` (name, default, allowed range from ``PARAMETER_RANGES``
      where the module declares them, and the trailing ``# comment`` of the parameter's line in
      the source). Values and ranges come from importing the module (the scenario modules import
      YADE only inside their functions, so this works without YADE); the comments, which Python
      does not keep, come from the source read with ``tokenize``. When the module is a package
      (``die3d`` split into submodules), the file that assigns ``DEFAULTS`` is looked up among the
      package's files, so the page works with either layout.
  ``.. cpp-classes:: cpp/ElastoPlasticAdhesive.hpp [more headers]``
      The reference of our C++ classes from their ``YADE_CLASS_BASE_DOC*`` macros: the class doc,
      its attributes (type, default, doc; hidden ones left out) and its Python methods (``.def``,
      ``.add_property``). Parsed from the headers rather than read from a loaded YADE so that the
      documentation builds on a machine without the (half-hour) YADE build, and so that it is the
      text of this checkout's headers, not of whatever plugin was built last.

Role
  ``:texm:`\\sigma_y=\\min(\\sigma_p,\\sigma_q)``` renders the small subset of TeX used in the doc
  strings (YADE's ``$...$``) as HTML with sub- and superscripts. MathJax would need the network
  (Debian's libjs-mathjax is not among the project's packages), and the site must read offline.
"""
import ast
import html
import importlib
import inspect
import io
import re
import tokenize
import types
from pathlib import Path

from docutils import nodes
from docutils.parsers.rst import Directive
from docutils.statemachine import StringList

ROOT = Path(__file__).resolve().parents[2]

# ----------------------------------------------------------------------------- TeX subset -> HTML
_SYMBOLS = {
    "sigma": "σ", "nu": "ν", "mu": "μ", "pi": "π", "Delta": "Δ", "beta": "β", "rho": "ρ", "alpha": "α",
    "gamma": "γ", "delta": "δ", "epsilon": "ε", "theta": "θ", "lambda": "λ", "omega": "ω", "tau": "τ",
    "phi": "φ", "le": "≤", "ge": "≥", "leq": "≤", "geq": "≥", "infty": "∞", "cdot": "·", "int": "∫",
    "approx": "≈", "times": "×", "sum": "Σ", "mp": "∓", "pm": "±", "otimes": "⊗", "partial": "∂",
    "min": '<span class="op">min</span>', "max": '<span class="op">max</span>', "tan": '<span class="op">tan</span>',
    "asin": '<span class="op">asin</span>', "exp": '<span class="op">exp</span>', "ln": '<span class="op">ln</span>', "to": "→",
    "quad": "\u2003", "left": "", "right": "",
}


def _group(s, i):
    """The argument at s[i:]: a {...} group or one character/command; returns (text, next index)."""
    while i < len(s) and s[i] == " ":
        i += 1
    if i >= len(s):
        return "", i
    if s[i] == "{":
        depth, j = 1, i + 1
        while j < len(s) and depth:
            depth += {"{": 1, "}": -1}.get(s[j], 0)
            j += 1
        return s[i + 1:j - 1], j
    if s[i] == "\\":
        m = re.match(r"\\([A-Za-z]+|.)", s[i:])
        return m.group(0), i + len(m.group(0))
    return s[i], i + 1


def tex_to_html(s):
    """HTML for the TeX subset of our doc strings (greek letters, relations, _ ^, \\sqrt, \\frac)."""
    out, i = [], 0
    while i < len(s):
        c = s[i]
        if c == "\\":
            m = re.match(r"\\([A-Za-z]+|.)", s[i:])
            name, i = m.group(1), i + len(m.group(0))
            if name.isalpha():  # TeX skips the spaces after a control word
                while i < len(s) and s[i] == " ":
                    i += 1
            if name in _SYMBOLS:
                out.append(_SYMBOLS[name])
            elif name == "sqrt":
                arg, i = _group(s, i)
                inner = tex_to_html(arg)
                out.append("√" + (inner if len(arg) == 1 else f"({inner})"))
            elif name in ("frac", "tfrac", "dfrac"):
                a, i = _group(s, i)
                b, i = _group(s, i)
                if (a, b) == ("1", "2"):
                    out.append("½")
                else:
                    out.append(f"{_paren(a)}/{_paren(b)}")
            elif name == "hat":
                a, i = _group(s, i)
                out.append(tex_to_html(a) + "\u0302")
            elif name in ("mathrel", "mathbf"):
                a, i = _group(s, i)
                out.append(tex_to_html(a))
            elif name in ("mathrm", "text", "operatorname"):  # upright text
                a, i = _group(s, i)
                out.append(f'<span class="op">{html.escape(a)}</span>')
            elif name in (",", ";", " ", "!"):
                out.append({",": "\u2009", ";": " ", " ": " ", "!": ""}[name])
            else:  # an escaped character ({, }, %, ...) or an unknown command: keep its name
                out.append(html.escape(name))
        elif c in "_^":
            a, i = _group(s, i + 1)
            tag = "sub" if c == "_" else "sup"
            out.append(f"<{tag}>{tex_to_html(a)}</{tag}>")
        elif c in "{} ":  # TeX ignores spaces in math: spacing is \, or \ (above)
            i += 1
        elif c.isdigit() or c in "()[]/=+,.;:!|<>-*'":  # upright, as TeX sets them; a true minus sign
            out.append('<span class="op">' + html.escape({"-": "\u2212"}.get(c, c)) + "</span>")
            i += 1
        else:
            out.append(html.escape(c))
            i += 1
    return "".join(out)


def _paren(a):
    h = tex_to_html(a)
    return f"({h})" if re.search(r"[+\-−·\s]", a) else h


def texm_role(name, rawtext, text, lineno, inliner, options=None, content=None):
    src = rawtext[rawtext.index("`") + 1:rawtext.rindex("`")]  # raw: backslashes as written
    return [nodes.raw("", f'<span class="texm">{tex_to_html(src)}</span>', format="html")], []


# ----------------------------------------------------------------------------- scenario parameters
def _defaults_source(module):
    """(path, source) of the file of ``module`` (or of its package) that assigns DEFAULTS."""
    files = [Path(module.__file__)]
    if hasattr(module, "__path__"):
        files = sorted(Path(module.__path__[0]).glob("*.py"))
    for f in files:
        text = f.read_text(encoding="utf-8")
        if re.search(r"^DEFAULTS\s*=", text, re.M):
            return f, text
    raise ValueError(f"no 'DEFAULTS =' in {module.__name__}")


def defaults_comments(source):
    """{parameter: its trailing comment} for the keyword arguments / keys of ``DEFAULTS = ...``.
    A comment on the parameter's own line is its description; comment-only lines right after it
    continue it."""
    tree = ast.parse(source)
    node = next(n for n in tree.body if isinstance(n, ast.Assign)
                and any(isinstance(t, ast.Name) and t.id == "DEFAULTS" for t in n.targets))
    call = node.value
    lines = {}  # line number -> parameter defined on it
    if isinstance(call, ast.Call):
        for kw in call.keywords:
            lines[kw.value.end_lineno] = kw.arg
    elif isinstance(call, ast.Dict):
        for k, v in zip(call.keys, call.values):
            lines[v.end_lineno] = ast.literal_eval(k)
    comments, last = {}, None
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        row = tok.start[0]
        if not (node.lineno <= row <= node.end_lineno):
            continue
        if tok.type == tokenize.COMMENT:
            text = tok.string.lstrip("#").strip()
            if row in lines:
                comments[lines[row]] = text
                last = lines[row]
            elif tok.line.strip().startswith("#") and last is not None:
                comments[last] = (comments.get(last, "") + " " + text).strip()
        elif tok.type not in (tokenize.NL, tokenize.NEWLINE, tokenize.COMMENT) and row in lines:
            last = None if lines[row] not in comments else last
    return comments


def _literal(s):
    """Inline literal text, safe whatever it contains."""
    s = str(s)
    return "``" + s.replace("`", "'") + "``" if s.strip() else "``''``"


def _text(s):
    """Plain text for a table cell: escape what reStructuredText would read as markup."""
    s = re.sub(r"([\\*`|_])", r"\\\1", s)
    return s


class ScenarioParameters(Directive):
    required_arguments = 1
    has_content = False

    def run(self):
        modname = self.arguments[0]
        module = importlib.import_module(modname)
        path, source = _defaults_source(module)
        env = self.state.document.settings.env
        env.note_dependency(str(path))
        comments = defaults_comments(source)
        defaults = dict(module.DEFAULTS)
        ranges = getattr(module, "PARAMETER_RANGES", None) or getattr(module.DEFAULTS, "ranges", None) or {}
        p = types.SimpleNamespace(**defaults)
        rel = path.relative_to(ROOT)
        rows = [".. list-table::", "   :header-rows: 1", "   :class: parameters",
                "   :widths: " + ("18 14 22 46" if ranges else "20 16 64"), ""]
        rows += ["   * - parameter", "     - default"] + (["     - allowed values"] if ranges else []) + ["     - meaning"]
        for name, value in defaults.items():
            rows.append(f"   * - {_literal(name)}")
            rows.append(f"     - {_literal(repr(value))}")
            if ranges:
                spec = ranges.get(name)
                rows.append("     - " + (_text(spec.describe(p)) if spec is not None else ""))
            rows.append("     - " + _text(comments.get(name, "")))
        intro = (f"Generated from ``DEFAULTS`` in ``{rel}``"
                 + (" and its ``PARAMETER_RANGES``" if ranges else "")
                 + f" ({len(defaults)} parameters). Give any of them as ``name=value`` on the command line"
                 " or as a column of a yade-batch table; strings need quotes (``mode=\"'impact'\"``).")
        if ranges:
            intro += (" A value outside its allowed range stops the run before anything is built,"
                      " naming the parameter, its value and the range (bounds naming another parameter"
                      " are shown with its default).")
        lines = [intro, ""] + rows
        container = nodes.container()
        self.state.nested_parse(StringList(lines, source=str(rel)), self.content_offset, container)
        return container.children


def module_constants(source):
    """[(NAME, value source, comment)] of a module's top-level UPPER_CASE assignments, with the
    ``#:`` comment lines above each (Sphinx's convention) or its trailing comment."""
    tree = ast.parse(source)
    lines = source.splitlines()
    out = []
    for n in tree.body:
        if isinstance(n, ast.Assign) and len(n.targets) == 1 and isinstance(n.targets[0], ast.Name) \
                and n.targets[0].id.isupper():
            doc, k = [], n.lineno - 2
            while k >= 0 and lines[k].lstrip().startswith("#:"):
                doc.insert(0, lines[k].lstrip()[2:].strip())
                k -= 1
            tail = re.search(r"#\s*(.*)$", lines[n.end_lineno - 1][n.end_col_offset:])
            if tail:
                doc.append(tail.group(1))
            out.append((n.targets[0].id, ast.get_source_segment(source, n.value), " ".join(doc)))
    return out


class ModuleConstants(Directive):
    """A table of a module's constants (``NAME = value`` at the top level) and their comments."""
    required_arguments = 1
    option_spec = {"names": lambda x: x.split()}

    def run(self):
        module = importlib.import_module(self.arguments[0])
        self.state.document.settings.env.note_dependency(module.__file__)
        consts = module_constants(Path(module.__file__).read_text(encoding="utf-8"))
        if "names" in self.options:
            consts = [c for c in consts if c[0] in self.options["names"]]
        rows = [".. list-table::", "   :header-rows: 1", "   :class: parameters", "   :widths: 20 25 55", "",
                "   * - constant", "     - value", "     - meaning"]
        for name, value, doc in consts:
            value = " ".join(value.split())
            rows += [f"   * - ``{module.__name__}.{name}``", f"     - {_literal(value if len(value) < 60 else value[:57] + '...')}",
                     f"     - {_text(doc)}"]
        container = nodes.container()
        self.state.nested_parse(StringList(rows, source=module.__name__), self.content_offset, container)
        return container.children


class TimestepCases(Directive):
    """The cases of the time-step study (yade_ext.convergence.cases()): scenario module and overrides."""
    has_content = False

    def run(self):
        from yade_ext import convergence
        rows = [".. list-table::", "   :header-rows: 1", "   :widths: 18 32 50", "",
                "   * - case", "     - scenario module", "     - parameters changed from its DEFAULTS"]
        table_rows = convergence.table_row_cases()
        for name, (module, overrides, *_) in convergence.cases(read_tables=False).items():
            ov = ", ".join(f"{k}={v!r}" for k, v in overrides.items()) or "(none)"
            if name in table_rows:  # its parameters are a table row's (read with YADE's reader when the study runs)
                table, row = table_rows[name]
                ov = f"the row {row} of scripts/tables/{table}; {ov}"
            rows += [f"   * - ``{name}``", f"     - :mod:`{module.__name__}`", f"     - {_literal(ov)}"]
        container = nodes.container()
        self.state.nested_parse(StringList(rows, source="convergence"), self.content_offset, container)
        return container.children


class Benchmarks(Directive):
    """A table of benchmarks/: each script's command line (the usage line of its doc string) and
    what it measures (the doc string's first paragraph), read from the files at build time."""
    has_content = False

    def run(self):
        env = self.state.document.settings.env
        rows = [".. list-table::", "   :header-rows: 1", "   :widths: 42 58", "",
                "   * - command", "     - what it measures (from the file's doc string)"]
        for f in sorted((ROOT / "benchmarks").iterdir()):
            if f.suffix == ".py":
                doc = ast.get_docstring(ast.parse(f.read_text(encoding="utf-8"))) or ""
                lines = [l.strip() for l in doc.splitlines()]
                k = next((i for i, l in enumerate(lines) if l.startswith("bin/yade")), None)
                usage = "" if k is None else lines[k]
                while k is not None and k + 1 < len(lines) and lines[k + 1].startswith("["):  # continued options
                    k += 1
                    usage += " " + lines[k]
            elif f.suffix == ".cpp":
                comments = [l[2:].strip() for l in f.read_text(encoding="utf-8").splitlines() if l.startswith("//")]
                usage = next((l for l in comments if l.startswith(("g++", "c++"))), "")
                doc = "\n".join(l for l in comments if l != usage)
            else:
                continue
            env.note_dependency(str(f))
            first = " ".join(doc.split("\n\n")[0].split())
            if first.startswith("Benchmark: "):
                first = first[len("Benchmark: "):]
            first = first[:1].upper() + first[1:]
            # the doc strings use reStructuredText literals; shown as written where they are valid
            rows += [f"   * - {_literal(usage or 'benchmarks/' + f.name)}",
                     f"     - {first if _rst_problem(first) is None else _text(first)}"]
        container = nodes.container()
        self.state.nested_parse(StringList(rows, source="benchmarks"), self.content_offset, container)
        return container.children


class PythonModules(Directive):
    """An autodoc section for every module of a package, found at build time (pkgutil), so that a
    module added or split (die3d into a package) appears without editing the page."""
    required_arguments = 1
    option_spec = {"exclude": lambda x: x.split()}

    def run(self):
        import pkgutil
        from sphinx.util.nodes import nested_parse_with_titles
        pkg = importlib.import_module(self.arguments[0])
        names = [pkg.__name__] + sorted(m.name for m in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + ".")
                                        if not m.name.rsplit(".", 1)[-1].startswith("_"))
        names = [n for n in names if n not in self.options.get("exclude", [])]
        lines = []
        for n in names:
            lines += [n, "~" * len(n), "", f".. automodule:: {n}", ""]
        container = nodes.section()
        container.document = self.state.document
        nested_parse_with_titles(self.state, StringList(lines, source="python-modules"), container)
        return container.children


class ModuleDocstring(Directive):
    """The doc string of a module (or the part after the line ``:after:``, up to ``:until:``),
    parsed as reStructuredText: a page shows the definitions the code itself states."""
    required_arguments = 1
    option_spec = {"after": lambda x: x, "until": lambda x: x}

    def run(self):
        module = importlib.import_module(self.arguments[0])
        self.state.document.settings.env.note_dependency(module.__file__)
        lines = inspect.getdoc(module).splitlines()
        if "after" in self.options:
            lines = lines[[l.strip() for l in lines].index(self.options["after"].strip()) + 1:]
        if "until" in self.options:
            lines = lines[:[l.strip() for l in lines].index(self.options["until"].strip())]
        container = nodes.container()
        self.state.nested_parse(StringList(lines, source=module.__name__), self.content_offset, container)
        return container.children


# ----------------------------------------------------------------------------- C++ classes
_MACRO = re.compile(r"YADE_CLASS_BASE_DOC(_ATTRS)?(_CTOR)?(_PY)?\s*\(")


def _scan(s, i):
    """Index just past the parenthesised expression whose '(' is at s[i-1], skipping C strings."""
    depth = 1
    while depth:
        c = s[i]
        if c == '"':
            i += 1
            while s[i] != '"':
                i += 2 if s[i] == "\\" else 1
        elif c == "/" and s[i + 1] == "*":
            i = s.index("*/", i) + 1
        elif c == "/" and s[i + 1] == "/":
            i = s.index("\n", i)
        elif c in "([{":
            depth += 1
        elif c in ")]}":
            depth -= 1
        i += 1
    return i


def _split_top(s):
    """Split s at commas outside parentheses and strings."""
    parts, depth, cur, i = [], 0, [], 0
    while i < len(s):
        c = s[i]
        if c == '"':
            j = i + 1
            while s[j] != '"':
                j += 2 if s[j] == "\\" else 1
            cur.append(s[i:j + 1])
            i = j + 1
            continue
        if c in "([{<" and not (c == "<" and depth == 0 and False):
            depth += c in "([{"
        if c in ")]}":
            depth -= 1
        if c == "," and depth == 0:
            parts.append("".join(cur))
            cur = []
        else:
            cur.append(c)
        i += 1
    parts.append("".join(cur))
    return [p.strip() for p in parts]


def _strings(s):
    """The concatenated C string literals in s, unescaped."""
    lits = re.findall(r'"((?:\\.|[^"\\])*)"', s)
    return "".join(bytes(x, "utf-8").decode("unicode_escape").encode("latin-1").decode("utf-8") for x in lits)


def _doc_rst(doc, ours):
    """YADE's doc markup -> ours: $...$ -> :texm:, :yref: -> our class or YADE's online reference."""
    def yref(m):
        body = m.group(1)
        mm = re.match(r"(.*)<(.*)>$", body)
        text, target = (mm.group(1), mm.group(2)) if mm else (body, body)
        cls = target.split(".")[0]
        if cls in ours:
            return f":ref:`{text} <cpp-{cls}>`"
        page = "yade.utils" if target.startswith("yade._utils") else "yade.wrapper"
        anchor = target if target.startswith("yade.") else "yade.wrapper." + target.replace("O.", "Omega.")
        return f"`{text} <https://yade-dem.org/doc/{page}.html#{anchor}>`__"
    doc = re.sub(r":yref:`([^`]*)`", yref, doc)
    doc = re.sub(r"\$([^$]+)\$", lambda m: r":texm:`" + m.group(1) + "`", doc)
    return doc


def parse_header(path):
    """[(class, base, doc, [(type, name, default, doc)], [(kind, name, doc)])] of a header's macros."""
    s = Path(path).read_text(encoding="utf-8")
    out = []
    for m in _MACRO.finditer(s):
        end = _scan(s, m.end())
        args = _split_top(s[m.end():end - 1])
        name, base, doc = args[0], args[1], _strings(args[2])
        attrs = []
        if m.group(1) and len(args) > 3:
            for a in re.finditer(r"\(\(", args[3]):
                j = _scan(args[3], a.end())
                f = _split_top(args[3][a.end():j - 1])
                if "hidden" in f[3]:
                    continue
                attrs.append((f[0], f[1], f[2], _strings(",".join(f[4:]))))
        methods = []
        tail = ",".join(args[4:]) if m.group(1) else ",".join(args[3:])
        for d in re.finditer(r"\.(def|add_property)\(\s*\"(\w+)\"", tail):
            j = _scan(tail, d.end() - len(d.group(0)) + len(d.group(1)) + 2)
            body = tail[d.start():j]
            lits = re.findall(r'"((?:\\.|[^"\\])*)"', body)
            doc_m = _strings('"' + lits[-1] + '"') if len(lits) > 1 else ""
            static = ".staticmethod(" in tail[j:j + 40]
            methods.append(("property" if d.group(1) == "add_property" else ("static method" if static else "method"), d.group(2), doc_m))
        out.append((name, base, doc, attrs, methods))
    return out


class CppClasses(Directive):
    """Arguments: headers or glob patterns relative to the repository (``cpp/*.hpp``); ``:exclude:``
    headers documented elsewhere. A glob picks up a header added later without editing the page."""
    required_arguments = 1
    optional_arguments = 20
    has_content = False
    option_spec = {"exclude": lambda x: x.split()}

    def run(self):
        env = self.state.document.settings.env
        headers = []
        for pattern in self.arguments:
            for f in sorted(ROOT.glob(pattern)):
                h = str(f.relative_to(ROOT))
                if h not in headers and h not in self.options.get("exclude", []):
                    headers.append(h)
        classes = []
        for h in headers:
            env.note_dependency(str(ROOT / h))
            classes += [(h,) + c for c in parse_header(ROOT / h)]
        ours = {c[1] for c in classes}
        for h in sorted((ROOT / "cpp").glob("*.hpp")):  # links to classes documented on other pages
            ours |= {c[0] for c in parse_header(h)}
        lines = []
        for header, name, base, doc, attrs, methods in classes:
            lines += [f".. _cpp-{name}:", "", name, "~" * len(name), "",
                      f"``{header}`` · base: " + (f":ref:`{base} <cpp-{base}>`" if base in ours else
                                                 f"`{base} <https://yade-dem.org/doc/yade.wrapper.html#yade.wrapper.{base}>`__"),
                      "", _doc_rst(doc, ours), ""]
            if attrs:
                lines += [".. list-table::", "   :header-rows: 1", "   :class: cppattrs", "   :widths: 20 14 10 56", "",
                          "   * - attribute", "     - type", "     - default", "     - meaning"]
                for typ, an, default, adoc in attrs:
                    lines += [f"   * - ``{an}``", f"     - ``{typ}``", "     - " + (f"``{default}``" if default else ""),
                              "     - " + _doc_rst(adoc, ours).replace("\n", " ")]
                lines.append("")
            for kind, mn, mdoc in methods:
                lines += [f"``{mn}`` ({kind})", "    " + _doc_rst(mdoc, ours).replace("\n", " "), ""]
        from sphinx.util.nodes import nested_parse_with_titles
        container = nodes.section()
        container.document = self.state.document
        nested_parse_with_titles(self.state, StringList(lines, source="cpp"), container)
        return container.children


# ----------------------------------------------------------------------------- doc strings
_SPHINX_ROLE = re.compile(r":(?:py:)?(?:func|class|mod|data|meth|attr|obj|exc|ref|doc|texm):`")
#: Doc strings shown preformatted because they are not valid reStructuredText (name -> first problem);
#: tools/docs.sh prints them so that they can be fixed in the code.
PREFORMATTED = {}


def _rst_problem(text):
    """The first docutils complaint about ``text`` as reStructuredText, or None. Sphinx's own roles
    are neutralised first (plain docutils does not know them)."""
    import docutils.core
    stream = io.StringIO()
    docutils.core.publish_doctree(_SPHINX_ROLE.sub("`", text), settings_overrides={
        "report_level": 2, "halt_level": 5, "warning_stream": stream, "file_insertion_enabled": False,
        "raw_enabled": False})
    out = stream.getvalue().strip()
    return out.splitlines()[0] if out else None


def docstring_as_text_if_not_rst(app, what, name, obj, options, lines):
    """Our doc strings are written for ``help()`` in the YADE console first; most are also valid
    reStructuredText, and render as such. One that is not (``|F|`` for a magnitude reads as a
    substitution, an indented continuation as a block quote) is shown preformatted, exactly as
    written, instead of failing the build or rendering garbled."""
    if not lines:
        return
    problem = _rst_problem("\n".join(lines))
    if problem:
        PREFORMATTED[name] = problem
        lines[:] = [".. code-block:: text", ""] + ["    " + l if l.strip() else "" for l in lines] + [""]


def _report_preformatted(app, exception):
    if PREFORMATTED and exception is None:
        print(f"yade_ext_docs: {len(PREFORMATTED)} doc strings are not valid reStructuredText and are shown "
              "preformatted: " + ", ".join(sorted(PREFORMATTED)))


def setup(app):
    # conf.py sets this to a hash of this file: a changed extension re-reads every page (an
    # incremental build would otherwise keep the tables generated by the old code)
    app.add_config_value("yade_ext_docs_hash", "", "env")
    app.connect("autodoc-process-docstring", docstring_as_text_if_not_rst)
    app.connect("build-finished", _report_preformatted)
    app.add_role("texm", texm_role)
    app.add_directive("scenario-parameters", ScenarioParameters)
    app.add_directive("cpp-classes", CppClasses)
    app.add_directive("module-docstring", ModuleDocstring)
    app.add_directive("module-constants", ModuleConstants)
    app.add_directive("timestep-cases", TimestepCases)
    app.add_directive("benchmarks", Benchmarks)
    app.add_directive("python-modules", PythonModules)
    app.add_css_file("yade_ext.css")
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
