#!/usr/bin/env python3
"""The layers of the tree, checked over its #include lines.

    grammar, runtime  <  compiler  <  behaviour, plot  <  include/hjc  <  cli, python

A file may include files of its own layer or of a lower one, never of a
higher one (a back edge), and the include graph between files has no cycle.
bench/ sits beside cli/ (its problems header is shared with the tests);
tests/ may include anything. Prints every back edge and cycle and exits 1
if there is one; `--list` prints the layer of every folder.

Usage: python3 scripts/check_layers.py [ROOT]
"""
import re
import sys
from pathlib import Path

LAYERS = [
    ("grammar", 0), ("runtime", 0),
    ("compiler", 1),
    ("behaviour", 2), ("plot", 2),
    ("include/hjc", 3),
    ("cli", 4), ("python", 4), ("bench", 4),
    ("tests", 5),
]
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
SOURCES = (".hpp", ".cpp", ".h", ".in")


def layer_of(rel: str):
    for prefix, level in LAYERS:
        if rel == prefix or rel.startswith(prefix + "/"):
            return prefix, level
    return None, None


def resolve(root: Path, src: Path, name: str):
    """The project file an include names: relative to the root (the sources'
    style, `runtime/grid.hpp`), to include/ (`hjc/hjc.hpp`), or to the
    including file's folder; None for a system or generated header."""
    for base in (root, root / "include", src.parent):
        p = (base / name).resolve()
        if p.is_file() and root in p.parents:
            return p
    return None


def main(argv):
    root = Path(argv[1] if len(argv) > 1 and not argv[1].startswith("-") else Path(__file__).parent.parent).resolve()
    files = [p for prefix, _ in LAYERS for p in (root / prefix).rglob("*")
             if p.suffix in SOURCES and p.is_file() and "build" not in p.relative_to(root).parts[:1]]
    graph, problems = {}, []
    for f in files:
        rel = f.relative_to(root).as_posix()
        _, lf = layer_of(rel)
        edges = []
        for name in INCLUDE.findall(f.read_text(errors="replace")):
            target = resolve(root, f, name)
            if target is None:
                continue
            trel = target.relative_to(root).as_posix()
            tprefix, lt = layer_of(trel)
            if lt is not None and lt > lf:
                problems.append(f"back edge: {rel} (layer {lf}) includes {trel} ({tprefix}, layer {lt})")
            edges.append(trel)
        graph[rel] = edges
    # cycles: depth-first search with colours
    colour, stack = {}, []

    def visit(n):
        colour[n] = 1
        stack.append(n)
        for m in graph.get(n, []):
            if colour.get(m) == 1:
                problems.append("include cycle: " + " -> ".join(stack[stack.index(m):] + [m]))
            elif colour.get(m) is None:
                visit(m)
        stack.pop()
        colour[n] = 2

    sys.setrecursionlimit(10000)
    for n in sorted(graph):
        if colour.get(n) is None:
            visit(n)
    if "--list" in argv:
        for prefix, level in LAYERS:
            print(f"layer {level}: {prefix}/")
    for p in problems:
        print(p)
    edges = sum(len(v) for v in graph.values())
    print(f"{len(graph)} files, {edges} project includes, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
