"""Python's own argument errors for the compiled functions (docs/python.md#errors).

pybind11 answers a call whose arguments match no signature with
"simulate(): incompatible function arguments. The following argument types are
supported: ..." and a dump of the call. :func:`install` wraps every function and
method of the extension so that such a call raises the TypeError Python's own
functions raise instead::

    simulate() got an unexpected keyword argument 'x'
    Scenario.with_set() missing a required argument: 'set'
    simulate() argument 'jobs' must be int, not str

The wrapper costs one Python call on the way in; the message is worked out only
when pybind11 has refused the call. Each wrapper carries the signature pybind11
writes on the first line of the docstring as ``__signature__``, so help(),
editors and mypy's stubtest see the real parameters.
"""

import ast
import functools
import inspect
import re
from typing import Any, Callable, Dict, List, Optional, Tuple

_FIRST_LINE = re.compile(r"^(?P<name>[\w.]+)\((?P<params>.*)\)\s*->")


class _Default:
    """A default that is not a Python literal, shown as pybind11 wrote it."""

    def __init__(self, text: str) -> None:
        self.text = text

    def __repr__(self) -> str:
        return self.text


def _split(params: str) -> List[str]:
    """The parameters of a signature line, split at the commas outside brackets and quotes."""
    out, cur, depth, quote = [], "", 0, ""
    for ch in params:
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        elif ch == "," and depth == 0:
            out.append(cur.strip())
            cur = ""
            continue
        cur += ch
    if cur.strip():
        out.append(cur.strip())
    return out


def signature_of(fn: Any) -> Optional[inspect.Signature]:
    """The signature pybind11 wrote on the docstring's first line, or None (overloads, no docstring)."""
    doc = (getattr(fn, "__doc__", None) or "").strip()
    m = _FIRST_LINE.match(doc.splitlines()[0]) if doc else None
    if not m or "Overloaded function" in doc.splitlines()[1:3]:
        return None
    params = []
    kind = inspect.Parameter.POSITIONAL_OR_KEYWORD
    for part in _split(m.group("params")):
        if part == "*":
            kind = inspect.Parameter.KEYWORD_ONLY
            continue
        if part.startswith("*"):
            return None  # *args / **kwargs: pybind11 accepts anything, nothing to explain
        head, _, default_text = part.partition(" = ")
        name, _, annotation = head.partition(":")
        default: Any = inspect.Parameter.empty
        if default_text:
            try:
                default = ast.literal_eval(default_text)
            except (ValueError, SyntaxError):
                default = _Default(default_text)
        params.append(inspect.Parameter(name.strip(), kind, default=default, annotation=annotation.strip() or
                                        inspect.Parameter.empty))
    return inspect.Signature(params)


# pybind11's type names -> (the test its converter applies, the name in the message)
def _is_int(v: Any) -> bool:
    return not isinstance(v, float) and (isinstance(v, int) or hasattr(type(v), "__index__"))


def _is_float(v: Any) -> bool:
    return isinstance(v, (int, float)) or hasattr(type(v), "__float__") or hasattr(type(v), "__index__")


def _is_bool(v: Any) -> bool:
    return isinstance(v, bool) or type(v).__name__ == "bool_"


def _is_str(v: Any) -> bool:
    return isinstance(v, (str, bytes))


_SIMPLE: Dict[str, Tuple[Callable[[Any], bool], str]] = {
    "int": (_is_int, "int"),
    "float": (_is_float, "float"),
    "bool": (_is_bool, "bool"),
    "str": (_is_str, "str"),
}


def explain(qualname: str, sig: inspect.Signature, args: Tuple[Any, ...], kwargs: Dict[str, Any]) -> Optional[str]:
    """The message Python would give for this call, or None when it cannot tell what is wrong."""
    for k in kwargs:  # as Python: an unknown keyword before anything else
        if k not in sig.parameters or sig.parameters[k].kind == inspect.Parameter.POSITIONAL_ONLY:
            return f"{qualname}() got an unexpected keyword argument '{k}'"
    positional = [p for p in sig.parameters.values()
                  if p.kind in (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)]
    if len(args) > len(positional):  # CPython's words (ceval.c, too_many_positional), self counted
        low = sum(1 for p in positional if p.default is inspect.Parameter.empty)
        high = len(positional)
        takes = f"{high}" if low == high else f"from {low} to {high}"
        kwonly = sum(1 for k in kwargs if sig.parameters[k].kind == inspect.Parameter.KEYWORD_ONLY)
        given = len(args)
        also = f" positional argument{'s' if given != 1 else ''} (and {kwonly} keyword-only " \
               f"argument{'s' if kwonly != 1 else ''})" if kwonly else ""
        return f"{qualname}() takes {takes} positional argument{'s' if high != 1 or low != high else ''} " \
               f"but {given}{also} {'was' if given == 1 and not kwonly else 'were'} given"
    for p, _ in zip(positional, args):
        if p.name in kwargs:
            return f"{qualname}() got multiple values for argument '{p.name}'"
    given = {p.name for p, _ in zip(positional, args)} | set(kwargs)
    for kind, what in ((inspect.Parameter.POSITIONAL_OR_KEYWORD, "positional"),
                       (inspect.Parameter.KEYWORD_ONLY, "keyword-only")):
        missing = [p.name for p in sig.parameters.values()
                   if p.kind == kind and p.default is inspect.Parameter.empty and p.name not in given]
        if missing:
            q = [repr(n) for n in missing]  # as CPython lists them: 'a', 'a' and 'b', 'a', 'b', and 'c'
            names = q[0] if len(q) == 1 else f"{q[0]} and {q[1]}" if len(q) == 2 else ", ".join(q[:-1]) + ", and " + q[-1]
            return f"{qualname}() missing {len(missing)} required {what} argument{'s' if len(missing) > 1 else ''}: " \
                   f"{names}"
    try:
        bound = sig.bind(*args, **kwargs)
    except TypeError as e:  # nothing left that the checks above do not say; kept for safety
        return f"{qualname}() {e}"
    for name, value in bound.arguments.items():
        annotation = sig.parameters[name].annotation
        if not isinstance(annotation, str):
            continue
        optional = annotation.startswith("Optional[") and annotation.endswith("]")
        inner = annotation[len("Optional["):-1] if optional else annotation
        if optional and value is None:
            continue
        if inner in _SIMPLE:
            accepts, shown = _SIMPLE[inner]
            if not accepts(value):
                return f"{qualname}() argument '{name}' must be {shown}{' or None' if optional else ''}, " \
                       f"not {type(value).__name__}"
    return None


def wrap(fn: Any, qualname: str) -> Any:
    """fn with Python's argument errors; fn itself when its signature cannot be read."""
    sig = signature_of(fn)
    if sig is None:
        return fn
    refused = f"{fn.__name__}(): incompatible "  # "... function arguments" / "... constructor arguments"

    @functools.wraps(fn)
    def call(*args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except TypeError as e:
            if not str(e).startswith(refused):
                raise
            message = explain(qualname, sig, args, kwargs)
            if message is None:
                raise
        raise TypeError(message)

    call.__qualname__ = qualname
    call.__signature__ = sig  # type: ignore[attr-defined]
    del call.__wrapped__  # inspect and stubtest read __signature__, not pybind11's builtin
    return call


def install(module: Any) -> None:
    """Wraps every public function of the module, and every method (and constructor) of its classes."""
    for name, obj in list(vars(module).items()):
        if name.startswith("_"):
            continue
        if isinstance(obj, type):
            if issubclass(obj, BaseException):
                continue
            for attr, member in list(vars(obj).items()):
                if attr.startswith("_") and attr != "__init__":
                    continue
                if isinstance(member, staticmethod):
                    setattr(obj, attr, staticmethod(wrap(member.__func__, f"{name}.{attr}")))
                elif type(member).__name__ == "instancemethod":
                    setattr(obj, attr, wrap(member.__func__, f"{name}.{attr}"))
        elif callable(obj) and type(obj).__name__ == "builtin_function_or_method":
            setattr(module, name, wrap(obj, name))
