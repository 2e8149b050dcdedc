"""docs/mapping.md's table "Every Blender input" is kept true (issue 11 item 5).

Plain Python, no Blender: the table is parsed from the Markdown, the tests it cites and the
add-on's warning tables are read with ``ast`` (nothing imported). It fails when

- a row has no valid status, or neither a test nor an explicit *untested*;
- a cited test file or test function does not exist (renamed, removed);
- a name the add-on's "cannot honour" warnings use (addon/export/unsupported.py ``WARNED``,
  export/passes.py ``UNSUPPORTED``, compat.py's Principled layer tables) has no row marked
  "warned", or a warned row names something no warning uses;
- a warning in addon/export is given as a bare string literal instead of through ``WARNED``
  (unsupported.text / unsupported.named), or names a key ``WARNED`` lacks;
- a link in the table points to no heading of the document.

``python3 tests/blender/test_mapping_table.py`` prints the rows per status and the untested ones.
"""

import ast
import collections
import os
import re

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DOC = os.path.join(REPO, "docs", "mapping.md")
TESTS = os.path.join(REPO, "tests")
EXPORT = os.path.join(REPO, "addon", "export")
HEADING = "## Every Blender input"
COLUMNS = ["Blender input", "VCT", "status", "test"]
STATUSES = {"honoured", "approximated", "ignored", "approximated, warned", "ignored, warned"}
UNTESTED = "*untested*"
REF = re.compile(r"`([^`:]+)::([A-Za-z_][A-Za-z0-9_]*)`")

Row = collections.namedtuple("Row", "line cells status names refs")


def _cells(line):
    return [c.strip() for c in line.strip().strip("|").split("|")]


def parse_table(text):
    """The rows of the first table after HEADING: Row(line number, cells, status, warned names,
    [(file, function)])."""
    lines = text.splitlines()
    start = lines.index(HEADING)
    i = start + 1
    while not lines[i].startswith("|"):
        assert not lines[i].startswith("#"), "no table under %r" % HEADING
        i += 1
    assert _cells(lines[i]) == COLUMNS, lines[i]
    assert set(lines[i + 1].replace("|", "").split()) == {"---"}, lines[i + 1]
    rows = []
    for n in range(i + 2, len(lines)):
        if not lines[n].startswith("|"):
            break
        cells = _cells(lines[n])
        assert len(cells) == 4, "line %d: %d cells, not 4: %s" % (n + 1, len(cells), lines[n])
        status, _, names = cells[2].partition(":")
        names = [s.strip() for s in names.split(",")] if names.strip() else []
        refs = REF.findall(cells[3])
        rows.append(Row(n + 1, cells, status.strip(), names, refs))
    return rows


def slug(heading):
    """GitHub's anchor of a Markdown heading."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lstrip("#").strip().lower()).replace(" ", "-")


def _module(path):
    with open(path, encoding="utf-8") as f:
        return ast.parse(f.read(), path)


def _assigned(tree, name):
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == name
                                                for t in node.targets):
            return ast.literal_eval(node.value)
    raise AssertionError("no module-level %s" % name)


def warned_names():
    """{feature name: where it comes from} of every name the add-on's warnings can use."""
    names = {}
    warned = _assigned(_module(os.path.join(EXPORT, "unsupported.py")), "WARNED")
    for key, (feature, _text) in warned.items():
        if feature is not None:
            names.setdefault(feature, "unsupported.WARNED[%r]" % key)
    for _prop, label in _assigned(_module(os.path.join(EXPORT, "passes.py")), "UNSUPPORTED"):
        names.setdefault(label, "passes.UNSUPPORTED")
    compat = _module(os.path.join(REPO, "addon", "compat.py"))
    for table in ("_UNSUPPORTED_3", "_UNSUPPORTED_4"):
        for _socket, label, _consequence in _assigned(compat, table):
            names.setdefault(label, "compat.%s" % table)
    return names


def defined_tests(path):
    """Names of the module-level test functions (and test methods) of a test file."""
    names = set()
    for node in ast.walk(_module(path)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.name.startswith("test"):
            names.add(node.name)
    return names


@pytest.fixture(scope="module")
def doc():
    with open(DOC, encoding="utf-8") as f:
        return f.read()


@pytest.fixture(scope="module")
def rows(doc):
    return parse_table(doc)


def test_the_table_has_rows(rows):
    assert len(rows) > 50, len(rows)
    inputs = [r.cells[0] for r in rows]
    assert len(set(inputs)) == len(inputs), [i for i in inputs if inputs.count(i) > 1]


def test_every_row_has_a_status_and_tests(rows):
    bad = []
    for r in rows:
        if r.status not in STATUSES:
            bad.append("line %d: status %r not one of %s" % (r.line, r.status, sorted(STATUSES)))
        if r.status.endswith("warned") != bool(r.names):
            bad.append("line %d: a warned status lists the warned names after ':' (and only it)"
                       % r.line)
        test_cell = r.cells[3]
        if test_cell == UNTESTED:
            continue
        if not r.refs:
            bad.append("line %d: no test (`file::function`) nor %s" % (r.line, UNTESTED))
        rest = REF.sub("", test_cell).replace(",", "").strip()
        if rest:
            bad.append("line %d: test cell holds more than `file::function` refs: %r" % (r.line, rest))
    assert not bad, "\n".join(bad)


def test_every_cited_test_exists(rows):
    cache, bad = {}, []
    for r in rows:
        for path, func in r.refs:
            full = os.path.join(TESTS, path)
            if not os.path.basename(path).startswith("test_") or not os.path.isfile(full):
                bad.append("line %d: no test file tests/%s" % (r.line, path))
                continue
            if full not in cache:
                cache[full] = defined_tests(full)
            if func not in cache[full]:
                bad.append("line %d: tests/%s has no test %s" % (r.line, path, func))
    assert not bad, "\n".join(bad)


def test_every_warned_name_has_a_warned_row_and_back(rows):
    names = warned_names()
    in_rows = {}
    for r in rows:
        for name in r.names:
            assert name not in in_rows, "%r is in two rows (lines %d, %d)" % (name, in_rows[name], r.line)
            in_rows[name] = r.line
    missing = ["%s (%s)" % (n, where) for n, where in sorted(names.items()) if n not in in_rows]
    stale = ["%r (line %d)" % (n, line) for n, line in sorted(in_rows.items()) if n not in names]
    assert not missing, "warned by the add-on but no 'warned' row in docs/mapping.md: %s" % missing
    assert not stale, "rows name warnings the add-on does not give: %s" % stale
    for n in names:
        assert "," not in n and ":" not in n, "feature names hold no ',' or ':': %r" % n


def _string_built(node):
    """Whether ``node`` builds a string from a literal: 'x', f'x', 'x' % y, 'x'.format(y), 'a' + b."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return True
    if isinstance(node, ast.JoinedStr):
        return True
    if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Mod, ast.Add)):
        return _string_built(node.left) or _string_built(node.right)
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "format":
        return _string_built(node.func.value)
    return False


def _receiver(node):
    """The last name of a call's receiver: problems.append -> 'problems', self._issues.add -> '_issues'."""
    value = node.func.value if isinstance(node.func, ast.Attribute) else None
    if isinstance(value, ast.Name):
        return value.id
    if isinstance(value, ast.Attribute):
        return value.attr
    return None


def export_sources():
    return sorted(os.path.join(EXPORT, f) for f in os.listdir(EXPORT) if f.endswith(".py"))


def test_the_export_warns_only_through_the_table():
    warned = _assigned(_module(os.path.join(EXPORT, "unsupported.py")), "WARNED")
    skipped = _assigned(_module(os.path.join(EXPORT, "features.py")), "SKIPPED_OBJECT_TYPES")
    used, bad = set(skipped.values()), []
    assert set(skipped.values()) <= set(warned), set(skipped.values()) - set(warned)
    for path in export_sources():
        rel = os.path.relpath(path, REPO)
        for node in ast.walk(_module(path)):
            if not isinstance(node, ast.Call):
                continue
            func = node.func
            if isinstance(func, ast.Name) and func.id in ("text", "named") or \
                    isinstance(func, ast.Attribute) and func.attr in ("text", "named") \
                    and isinstance(func.value, ast.Name) and func.value.id == "unsupported":
                key = node.args[0] if node.args else None
                if isinstance(key, ast.Constant) and isinstance(key.value, str):
                    if key.value not in warned:
                        bad.append("%s:%d: warning key %r is not in WARNED" % (rel, node.lineno, key.value))
                    used.add(key.value)
                continue
            if not isinstance(func, ast.Attribute):
                continue
            receiver = _receiver(node) or ""
            if func.attr == "append" and receiver.endswith("problems"):
                args = node.args
            elif func.attr == "add" and receiver in ("issues", "_issues"):
                args = node.args[1:]   # (kind, name, detail): the kind is the issue group
            else:
                continue
            for arg in args:
                if _string_built(arg):
                    bad.append("%s:%d: a warning built from a string literal; add it to "
                               "unsupported.WARNED (and a row to docs/mapping.md)" % (rel, node.lineno))
    assert not bad, "\n".join(bad)
    assert not set(warned) - used, "WARNED keys no warning uses: %s" % sorted(set(warned) - used)


def test_the_table_links_point_to_headings(rows, doc):
    anchors = {slug(line) for line in doc.splitlines() if line.startswith("#")}
    bad = []
    for r in rows:
        for target in re.findall(r"\]\(#([^)]+)\)", " ".join(r.cells)):
            if target not in anchors:
                bad.append("line %d: no heading for #%s" % (r.line, target))
    assert not bad, "\n".join(bad)


if __name__ == "__main__":
    with open(DOC, encoding="utf-8") as f:
        table = parse_table(f.read())
    counts = collections.Counter(r.status for r in table)
    print("%d rows: %s" % (len(table), ", ".join("%s %d" % kv for kv in sorted(counts.items()))))
    untested = [r for r in table if r.cells[3] == UNTESTED]
    print("untested %d:" % len(untested))
    for r in untested:
        print("  [%s] %s" % (r.status, r.cells[0]))
