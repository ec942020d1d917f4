"""The type stubs carry the runtime docstrings (IDE hovers read the stubs)."""

import ast
import os
import re
import subprocess
import sys

import ceramdem

TOOL = os.path.join(os.path.dirname(__file__), "..", "tools", "stub_docs.py")
STUB = os.path.join(os.path.dirname(__file__), "..", "python", "ceramdem", "__init__.pyi")


def test_the_stub_docstrings_are_the_runtime_ones():
    out = subprocess.run([sys.executable, TOOL, "--check"], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_every_public_name_has_a_stub_with_a_docstring():
    tree = ast.parse(open(STUB, encoding="utf-8").read())
    documented = {
        n.name
        for n in tree.body
        if isinstance(n, (ast.FunctionDef, ast.ClassDef)) and ast.get_docstring(n)
    }
    native = [n for n in ceramdem.__all__ if n != "records"]
    assert set(native) <= documented, sorted(set(native) - documented)


def test_a_drifted_docstring_is_found(tmp_path):
    sys.path.insert(0, os.path.dirname(TOOL))
    try:
        import stub_docs
    finally:
        sys.path.pop(0)
    text = open(STUB, encoding="utf-8").read()
    drifted = text.replace('"""Compressive strength: the peak axial stress (Pa)."""', '"""Strength (MPa)."""', 1)
    assert drifted != text
    fixed, missing = stub_docs.render(drifted, ceramdem)
    assert missing == [] and fixed == text


# A unit in parentheses: "(m)", "(Pa, ...)", "(-, ...)", "(m/s each)", "(1/s)".
_UNIT = re.compile(r"\((?:[^()]*?[ ,;])?(m|Pa|s|N|rad|m/s|1/s|J|-|m\^2|m/s\^2|kg/m\^3)(?=[ ,;)^/])")


def _until_next_name(doc, start):
    """The text after a name up to the next backticked name (or 160 characters): where that
    name's unit must stand."""
    end = doc.find("`", doc.find("`", start) + 1 if doc.startswith("`", start) else start)
    return doc[start : min(end if end >= 0 else len(doc), start + 160)]


def _unitless(stub_text):
    """The float arguments of the stubs' functions and methods whose docstring does not give
    them a unit in parentheses before the next backticked name (an `__init__`'s may be in its
    class's docstring)."""
    tree = ast.parse(stub_text)
    bad = []

    def walk(nodes, owner="", classdoc=""):
        for n in nodes:
            if isinstance(n, ast.ClassDef):
                walk(n.body, n.name + ".", ast.get_docstring(n) or "")
            elif isinstance(n, ast.FunctionDef) and (not n.name.startswith("_") or n.name == "__init__"):
                doc = (ast.get_docstring(n) or "") + ("\n" + classdoc if n.name == "__init__" else "")
                for a in n.args.args + n.args.kwonlyargs:
                    ann = ast.unparse(a.annotation) if a.annotation is not None else ""
                    if a.arg == "self" or "float" not in ann or "Callable" in ann or ann.startswith("_"):
                        continue
                    named = re.finditer(r"(?<![A-Za-z0-9_])" + re.escape(a.arg) + r"(?![A-Za-z0-9_])", doc)
                    if not any(_UNIT.search(_until_next_name(doc, m.end())) for m in named):
                        bad.append(f"{owner}{n.name}({a.arg})")

    walk(tree.body)
    return bad


def test_every_float_argument_has_its_unit_in_the_docstring():
    assert _unitless(open(STUB, encoding="utf-8").read()) == []


def test_a_missing_unit_is_found():
    text = open(STUB, encoding="utf-8").read()
    planted = text.replace("`platen_speed` (m/s, each platen)", "`platen_speed`")
    assert planted != text
    assert "ucs(platen_speed)" in _unitless(planted)
