"""The import rules of foldfin's layers, checked with ``ast`` (``tests/test_layers.py``).

A *unit* is a sub-package of ``foldfin`` or one of its top-level modules. Each unit has a
layer (``docs/architecture.md`` draws them); the rules, over every import statement of
``src/foldfin`` (module level, function level, under ``TYPE_CHECKING``):

1. **downward only**: a unit imports units of its own layer or lower ones;
2. **no siblings**: two different units of one layer never import each other (the study
   packages, the kernels of one layer, the layer-0 formats);
3. **no private names across modules**: ``from X import _name`` only inside one module
   (the generated ``_generated_eom`` module is public to its package);
4. **no cycles** between modules, function-level imports included;
5. **lazy imports only where they pay**: a function-level import of a foldfin module only in
   ``cli`` (start-up time of ``foldfin --version``).

The root ``foldfin/__init__.py`` is the facade of facades: it imports lazily (PEP 562) from
every layer (eagerly only ``foldfin.version`` and ``foldfin.compile_cache``, whose
``install`` must run before anything compiles) and is exempt from rule 1; nothing in the
package imports a name from it.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path

LAYERS: dict[str, int] = {
    "formats": 0, "progress": 0, "paper_values": 0, "data": 0, "version": 0,
    "compile_cache": 0,
    "config": 1,
    "model": 2, "integrators": 2,
    "result": 3,
    "simulation": 4,
    "metrics": 5,
    "views": 6,
    "parallel": 7,
    "sweep": 8,
    "studies": 9, "identification": 9, "design": 9, "control": 9,
    "video": 10,
    "cli": 11, "envs": 11,
}
"""Layer of every unit of ``foldfin``; a new sub-package must be given one here."""

LAZY_OK = {"cli"}
"""Units allowed function-level imports of foldfin modules (rule 5)."""

PUBLIC_PRIVATE = {"_generated_eom"}
"""Underscored module names that their package may import (rule 3)."""


@dataclass(frozen=True)
class Import:
    source: str          # importing module, dotted
    target: str          # imported module, dotted (resolved to a submodule where it is one)
    names: tuple[str, ...]
    line: int
    lazy: bool           # inside a function


def module_name(root: Path, path: Path) -> str:
    """Dotted name of ``path`` under ``root`` (the folder holding the top package)."""
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _resolve(source: str, is_package: bool, level: int, module: str | None) -> str:
    if level == 0:
        return module or ""
    base = source.split(".") if is_package else source.split(".")[:-1]
    if level > 1:
        base = base[: -(level - 1)]
    return ".".join(base + ([module] if module else []))


def _import_statements(node: ast.AST, lazy: bool):
    """The import statements under ``node`` in source order, each with whether it sits inside
    a function. An import is a statement, and no statement sits inside an expression (a
    lambda's body is one), so the expressions, most of a generated module's nodes, are
    skipped."""
    for child in ast.iter_child_nodes(node):
        if isinstance(child, (ast.Import, ast.ImportFrom)):
            yield child, lazy
        elif not isinstance(child, ast.expr):
            yield from _import_statements(
                child, lazy or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)))


def imports_of(root: Path, package: str = "foldfin") -> tuple[list[Import], set[str]]:
    """Every import of ``package``'s own modules in the tree under ``root``, and the set of
    the package's module names."""
    files = sorted((root / package).rglob("*.py"))
    modules = {module_name(root, f) for f in files}
    found: list[Import] = []
    for path in files:
        source = module_name(root, path)
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for node, lazy in _import_statements(tree, False):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name.split(".")[0] == package:
                        found.append(Import(source, alias.name, (), node.lineno, lazy))
            elif isinstance(node, ast.ImportFrom):
                target = _resolve(source, path.name == "__init__.py", node.level, node.module)
                if target.split(".")[0] != package:
                    continue
                names = tuple(a.name for a in node.names)
                subs = [n for n in names if f"{target}.{n}" in modules]
                if subs:  # `from pkg import submodule`: an import of the submodule
                    for n in subs:
                        found.append(Import(source, f"{target}.{n}", (n,), node.lineno, lazy))
                    rest = tuple(n for n in names if n not in subs)
                    if rest:
                        found.append(Import(source, target, rest, node.lineno, lazy))
                else:
                    found.append(Import(source, target, names, node.lineno, lazy))
    return found, modules


def unit(module: str) -> str | None:
    """The unit of a dotted module name (None for the root package itself)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def violations(root: Path, layers: dict[str, int] = LAYERS, package: str = "foldfin",
               lazy_ok: set[str] = LAZY_OK) -> list[str]:
    """Every broken rule, one line each (``module:line: rule: detail``); empty when clean."""
    found, modules = imports_of(root, package)
    problems: list[str] = []
    for name in sorted({unit(m) for m in modules} - {None} - set(layers)):
        problems.append(f"{package}.{name}: layer: no layer assigned (add it to LAYERS)")
    edges: dict[str, set[str]] = {}
    for imp in found:
        where = f"{imp.source}:{imp.line}"
        src, dst = unit(imp.source), unit(imp.target)
        if imp.source != package:  # the facade's imports are lazy or for type checkers
            edges.setdefault(imp.source, set()).add(imp.target)
        if src is None:  # the root facade: lazy by construction (PEP 562), checked below
            continue
        if dst is None:
            problems.append(f"{where}: facade: imports {imp.names} from the root package "
                            "(import them from their own module)")
            continue
        if src != dst and src in layers and dst in layers:
            if layers[dst] > layers[src]:
                problems.append(f"{where}: upward: {src} (layer {layers[src]}) imports "
                                f"{imp.target} (layer {layers[dst]})")
            elif layers[dst] == layers[src]:
                problems.append(f"{where}: sibling: {src} imports {imp.target} "
                                f"(both layer {layers[src]})")
        if imp.target != imp.source:
            private = [n for n in imp.names if n.startswith("_") and not n.startswith("__")
                       and n not in PUBLIC_PRIVATE]
            if private:
                problems.append(f"{where}: private: imports {private} from {imp.target}")
        last = imp.target.rsplit(".", 1)[-1]
        if last.startswith("_") and not last.startswith("__") and last not in PUBLIC_PRIVATE:
            problems.append(f"{where}: private: imports the private module {imp.target}")
        if imp.lazy and src not in lazy_ok and imp.target != imp.source:
            problems.append(f"{where}: lazy: function-level import of {imp.target} "
                            "(import it at module level)")
    facade = root / package / "__init__.py"
    if facade.exists():
        for node in ast.parse(facade.read_text(encoding="utf-8")).body:
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                mod = node.module if isinstance(node, ast.ImportFrom) else node.names[0].name
                if (mod or "").split(".")[0] == package and mod not in (
                        f"{package}.version", f"{package}.compile_cache"):
                    problems.append(f"{package}:{node.lineno}: facade: the root package must "
                                    "import lazily (PEP 562) or under TYPE_CHECKING")
    for component in cycles(edges):
        problems.append(f"cycle: {' <-> '.join(component)}")
    return problems
