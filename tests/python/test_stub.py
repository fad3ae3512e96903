"""The stub _eostab.pyi matches the compiled module: names, members and parameter names, both ways."""

import ast
import inspect
import re
from pathlib import Path

import pytest

import eostab
import eostab._eostab as ext

STUB = Path(eostab.__file__).with_name("_eostab.pyi")
ALIASES = {"_PathLike", "_SetArg", "_ShardArg", "_ArrayLike", "_FloatArray", "_ComplexArray"}  # typing helpers of the stub only


def stub_tree():
    return ast.parse(STUB.read_text())


def public(names):
    return {n for n in names if not n.startswith("_")} | ({"__version__"} & set(names))


def stub_top_level():
    """The stub's top-level names (the private typing aliases left out)."""
    out = {}
    for node in stub_tree().body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            out[node.name] = node
        elif isinstance(node, ast.AnnAssign):
            out[node.target.id] = node
        elif isinstance(node, ast.Assign):
            for t in node.targets:
                out[t.id] = node
    return out


def literal(text):
    """A default value as a Python value when it is a literal, else its text."""
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


def stub_params(fn):
    """[(name, default)] of a stub function, default None when there is none ("<none>" for None)."""
    a = fn.args
    positional = a.posonlyargs + a.args
    defaults = [None] * (len(positional) - len(a.defaults)) + list(a.defaults)
    out = [(x.arg, d) for x, d in zip(positional, defaults)] + list(zip([x.arg for x in a.kwonlyargs], a.kw_defaults))
    return [(n, None if d is None else literal(ast.unparse(d))) for n, d in out if n != "self"]


def module_params(obj):
    """[(name, default)] from pybind11's signature line "name(a: T, *, b: T = 0) -> R"; a method written
    in Python (eostab/_results.py: to_dataframe, to_lti) from its own signature."""
    if getattr(obj, "__module__", None) == "eostab._results":
        return [(n, None if p.default is inspect.Parameter.empty else p.default)
                for n, p in inspect.signature(obj).parameters.items() if n != "self"]
    doc = obj.__doc__ or ""
    first = doc.strip().splitlines()[0]
    m = re.match(r"^[\w.]+\((.*)\)\s*->", first)
    assert m, first
    params = []
    depth = 0
    cur = ""
    for ch in m.group(1) + ",":
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        if ch == "," and depth == 0:
            part = cur.strip()
            cur = ""
            if part and part != "*":
                name = part.split(":")[0].strip()
                default = literal(part.split(" = ", 1)[1]) if " = " in part else None
                params.append((name, default))
            continue
        cur += ch
    return [p for p in params if p[0] != "self"]


def test_every_public_name_is_in_the_stub_and_back():
    module_names = public(dir(ext))
    stub_names = set(stub_top_level()) - ALIASES
    assert ALIASES <= set(stub_top_level())
    assert module_names == stub_names


def test_functions_have_the_same_parameters():
    stub = stub_top_level()
    for name, node in stub.items():
        if isinstance(node, ast.FunctionDef):
            assert module_params(getattr(ext, name)) == stub_params(node), name
            assert ast.get_docstring(node), f"{name}: no docstring in the stub"


DUNDERS = {"__init__", "__getitem__", "__iter__", "__len__"}  # the protocol methods the stub types


def test_classes_have_the_same_members_and_parameters():
    checked = 0
    for name, node in stub_top_level().items():
        if not isinstance(node, ast.ClassDef):
            continue
        cls = getattr(ext, name)
        assert ast.get_docstring(node), f"{name}: no docstring in the stub"
        if issubclass(cls, BaseException):
            continue
        stub_members = {n.name: n for n in node.body if isinstance(n, ast.FunctionDef)}
        module_members = {n for n in vars(cls) if not n.startswith("_") or n in DUNDERS}
        if not (cls.__init__.__doc__ or "").startswith("__init__("):
            module_members.discard("__init__")  # no constructor: pybind11's placeholder raises TypeError
        assert module_members == set(stub_members) - {"__eq__"}, name
        for m, fn in stub_members.items():
            attr = vars(cls).get(m)
            if attr is None or isinstance(attr, property):
                continue
            target = attr.__func__ if isinstance(attr, staticmethod) else attr
            assert module_params(target) == stub_params(fn), f"{name}.{m}"
            checked += 1
    assert checked >= 15  # methods whose parameters were compared


def test_the_package_exports_the_module_and_iter_sweep():
    assert set(eostab.__all__) == public(dir(ext)) | {"iter_sweep"}
    for n in eostab.__all__:
        assert getattr(eostab, n) is not None
    assert "buffer" in inspect.signature(eostab.iter_sweep).parameters
    assert eostab.dask.sweep.__module__ == "eostab.dask"


ALLOWLIST = Path(__file__).with_name("stubtest-allowlist.txt")


def test_mypy_stubtest_agrees():
    """mypy's stubtest compares names, parameter kinds and defaults with the runtime objects.

    The allowlist holds only pybind11's own differences (its metaclass, the placeholder
    __init__ of classes without a constructor)."""
    import os
    import subprocess
    import sys

    pytest.importorskip("mypy.stubtest")
    env = dict(os.environ, MYPY_CACHE_DIR=os.devnull)
    p = subprocess.run([sys.executable, "-m", "mypy.stubtest", "eostab._eostab", "--allowlist", str(ALLOWLIST)],
                       capture_output=True, text=True, env=env, cwd="/")
    assert p.returncode == 0, p.stdout + p.stderr
