"""``src/geodesic_tda/_core.pyi`` against the compiled extension: the same names, and every
function and method with the same parameters (names, order, defaults), read off the
signatures pybind11 writes into the docstrings. Regenerate the stub after changing
``cpp/bindings/_core.cpp`` (the command is in its first lines)."""

from __future__ import annotations

import ast
import inspect
import re
from pathlib import Path

import geodesic_tda._core as core

STUB = Path(__file__).resolve().parents[1] / "src" / "geodesic_tda" / "_core.pyi"


def _split_top(text: str) -> list[str]:
    """``text`` split at the commas outside brackets."""
    out, depth, cur = [], 0, ""
    for ch in text:
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        if ch == "," and depth == 0:
            out.append(cur)
            cur = ""
        else:
            cur += ch
    if cur.strip():
        out.append(cur)
    return [p.strip() for p in out]


def compiled_params(obj, name: str) -> list[tuple[str, str | None]]:
    """``[(parameter, default text or None)]`` from pybind11's ``name(a: T, b: U = 1) -> R``."""
    first = (obj.__doc__ or "").splitlines()[0]
    m = re.match(rf"{re.escape(name)}\((.*)\)\s*->", first)
    assert m, f"no pybind11 signature in the docstring of {name}: {first!r}"
    params = []
    for part in _split_top(m.group(1)):
        pname, default, depth = part.split(":", 1)[0].strip(), None, 0
        for i, ch in enumerate(part):
            depth += ch in "([{"
            depth -= ch in ")]}"
            if ch == "=" and depth == 0:
                default = part[i + 1:].strip()
        params.append((pname, default))
    return [p for p in params if p[0] != "self"]


def _norm(default: str | None):
    if default is None:
        return None
    try:
        return ast.literal_eval(default)
    except (ValueError, SyntaxError):
        return default


def stub_functions() -> dict[str, list[tuple[str, object]]]:
    """``{"f": params, "Class.method": params}`` from the stub, and class property names."""
    tree = ast.parse(STUB.read_text())
    out = {}

    def params(fn):
        a = fn.args
        names = [x.arg for x in a.args]
        defaults = [None] * (len(names) - len(a.defaults)) + [ast.unparse(d) for d in a.defaults]
        return [(n, _norm(d)) for n, d in zip(names, defaults) if n != "self"]

    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            out[node.name] = params(node)
        elif isinstance(node, ast.ClassDef):
            out[node.name] = None
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    is_property = any(isinstance(d, ast.Name) and d.id == "property" for d in item.decorator_list)
                    out[f"{node.name}.{item.name}"] = "property" if is_property else params(item)
    return out


def compiled_functions() -> dict[str, object]:
    out = {}
    for name, obj in vars(core).items():
        if name.startswith("_"):
            continue
        if inspect.isclass(obj):
            out[name] = None
            for attr, member in vars(obj).items():
                if attr.startswith("_") and attr != "__init__":
                    continue
                if isinstance(member, property):
                    out[f"{name}.{attr}"] = "property"
                else:
                    out[f"{name}.{attr}"] = [(p, _norm(d)) for p, d in compiled_params(member, attr)]
        elif callable(obj):
            out[name] = [(p, _norm(d)) for p, d in compiled_params(obj, name)]
    return out


def test_the_stub_has_every_name_of_the_extension():
    stub, compiled = stub_functions(), compiled_functions()
    assert sorted(stub) == sorted(compiled), (
        f"only in the extension: {sorted(set(compiled) - set(stub))}; only in the stub: "
        f"{sorted(set(stub) - set(compiled))}")


def test_the_stub_has_the_extensions_parameters():
    stub, compiled = stub_functions(), compiled_functions()
    wrong = {k: (stub[k], v) for k, v in compiled.items() if k in stub and stub[k] != v}
    assert not wrong, "stub vs extension: " + "; ".join(f"{k}: {a} != {b}" for k, (a, b) in wrong.items())


def test_the_stub_lists_its_names():
    tree = ast.parse(STUB.read_text())
    listed = next(ast.literal_eval(n.value) for n in tree.body
                  if isinstance(n, ast.AnnAssign) and getattr(n.target, "id", "") == "__all__")
    assert sorted(listed) == sorted(n for n in vars(core) if not n.startswith("_"))
