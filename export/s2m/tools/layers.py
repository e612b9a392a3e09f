"""python -m s2m.tools.layers [--root export/s2m]: the Python package's layers, checked (npm run lint runs it).

The subpackages stand in this order, each importing only from those below it (and from itself):

    paths, jsonfile < shared < data < model < eval < train < study, tools

- shared: what both languages compute the same way (features, geometry, marking, post-processing, the contracts);
- data: the synthetic corpus and imported recordings;
- model: the networks, their configs and the ONNX export;
- eval: measuring a model or a corpus (metrics, reports, selection scores);
- train: fitting models (which evaluates as it goes);
- study, tools: the applications on top (the study host; command-line tools, vectors). They may not import each
  other.

Any import of a higher layer (a back-edge) fails, and so does any circle of imports between modules, wherever it
is (a function-local import counts: it is a dependency all the same). Each finding names the file, the line and the
import."""

from __future__ import annotations

import argparse
import ast
import sys
from pathlib import Path

ORDER = (("paths", "jsonfile"), "shared", "data", "model", "eval", "train", ("study", "tools"))
PACKAGE = "s2m"


def rank(layer: str) -> int | None:
    for i, entry in enumerate(ORDER):
        if layer == entry or (isinstance(entry, tuple) and layer in entry):
            return i
    return None


def module_of(root: Path, file: Path) -> str:
    parts = list(file.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join([PACKAGE, *parts])


def imports(root: Path, file: Path) -> list[tuple[int, str]]:
    """(line, module) of every import of the package in file, relative imports resolved."""
    tree = ast.parse(file.read_text(), filename=str(file))
    here = module_of(root, file).split(".")
    if file.name != "__init__.py":
        here = here[:-1]
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names if a.name.split(".")[0] == PACKAGE]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(here[: len(here) - node.level + 1] + ([base] if base else []))
            if base.split(".")[0] != PACKAGE:
                continue
            for a in node.names:  # `from s2m.x import y` may name the module s2m.x.y
                full = f"{base}.{a.name}"
                out.append(
                    (node.lineno, full if (root / Path(*full.split(".")[1:])).with_suffix(".py").exists() else base)
                )
    return out


def layer_of(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def graph(root: Path) -> dict[str, list[tuple[int, str, Path]]]:
    """module → [(line, imported module, file)] for every module of the package under root."""
    known = {module_of(root, f): f for f in root.rglob("*.py")}
    g: dict[str, list[tuple[int, str, Path]]] = {}
    for mod, f in sorted(known.items()):
        edges = []
        for line, target in imports(root, f):
            while target not in known and "." in target:
                target = target.rsplit(".", 1)[0]
            if target in known and target != mod and not mod.startswith(target + "."):
                edges.append((line, target, f))
        g[mod] = edges
    return g


def back_edges(g) -> list[str]:
    found: list[str] = []
    for mod, edges in g.items():
        a = layer_of(mod)
        for line, target, f in edges:
            b = layer_of(target)
            ra, rb = rank(a), rank(b)
            if a == b or ra is None or rb is None:
                continue
            why = f"{f}:{line}: {mod} ({a}) imports {target} ({b}), a layer above or beside it"
            if rb >= ra and why not in found:
                found.append(why)
    return found


def circles(g) -> list[list[str]]:
    """Every strongly connected set of two or more modules (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for _, w, _ in g.get(v, []):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in g:
        if v not in index:
            visit(v)
    return out


def problems(root: Path) -> list[str]:
    g = graph(root)
    unknown = sorted({layer_of(m) for m in g if layer_of(m) and rank(layer_of(m)) is None})
    found = [f"{root / u}: a subpackage not in the layer order; add it to s2m.tools.layers.ORDER" for u in unknown]
    found += back_edges(g)
    found += [f"circle of imports: {' ↔ '.join(c)}" for c in circles(g)]
    return found


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m s2m.tools.layers", description=__doc__)
    ap.add_argument("--root", type=Path, default=Path(__file__).resolve().parents[1])
    a = ap.parse_args(argv)
    found = problems(a.root)
    for p in found:
        print(p, file=sys.stderr)
    if found:
        print(f"{len(found)} layer problem(s); the order is in s2m/tools/layers.py", file=sys.stderr)
        return 1
    print("Python layers: no back-edge, no circle")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
