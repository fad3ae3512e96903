"""The stub _eostab.pyi matches the compiled module: names, members and parameter names, both ways."""

import ast
import inspect
import re
from pathlib import Path

import eostab
import eostab._eostab as ext

STUB = Path(eostab.__file__).with_name("_eostab.pyi")
ALIASES = {"PathLike", "SetArg", "ShardArg", "ArrayLike", "FloatArray"}  # typing helpers of the stub only


def stub_tree():
    return ast.parse(STUB.read_text())


def public(names):
    return {n for n in names if not n.startswith("_")} | ({"__version__"} & set(names))


def stub_top_level():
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


def stub_params(fn):
    a = fn.args
    names = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs]
    return [n for n in names if n != "self"]


def module_params(obj):
    """Parameter names from pybind11's signature line(s) "name(a: T, *, b: T = ...) -> R"."""
    doc = obj.__doc__ or ""
    first = doc.strip().splitlines()[0]
    m = re.match(r"^[\w.]+\((.*)\)\s*->", first)
    assert m, first
    names = []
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
                names.append(part.split(":")[0].strip())
            continue
        cur += ch
    return [n for n in names if n != "self"]


def test_every_public_name_is_in_the_stub_and_back():
    module_names = public(dir(ext))
    stub_names = set(stub_top_level()) - ALIASES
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
