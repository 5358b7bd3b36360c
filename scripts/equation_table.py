"""The table from each equation of the paper to the code that implements it (docs/architecture.md).

    python scripts/equation_table.py [--check FILE | --write FILE]

Every equation label of the paper (``\\label{e:...}``/``\\label{eq:...}`` in the shared TeX source, or the
labels already in the table when that source is absent) is looked up in the docstrings and comments of
``src/`` and ``plugins/``, where the style is ``Eq. (e:label)``; each row names the functions and classes
whose text cites it. ``--check FILE`` exits 1 when the table in FILE differs from the one the code gives;
``--write FILE`` replaces the table in FILE (between its markers).
"""
from __future__ import annotations

import argparse
import ast
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TEX = ROOT.parent / "shared" / "paper" / "mokhalingam-gupta-sauer-2024-friction.tex"
BEGIN, END = "<!-- equation-table:begin -->", "<!-- equation-table:end -->"


def paper_labels(doc: Path | None = None) -> list[str]:
    if TEX.is_file():
        labels = re.findall(r"\\label\{((?:e|eq):[^}]*)\}", TEX.read_text())
    else:                                   # a clone without shared/: the labels of the committed table
        labels = re.findall(r"^\| `\((e:[^)]*|eq:[^)]*)\)`", (doc or ROOT / "docs/architecture.md").read_text(),
                            re.M)
    return sorted(set(labels), key=labels.index)


def _owners(path: Path) -> list[tuple[int, int, str]]:
    """(first line, last line, dotted name) of every function and class in a module."""
    tree = ast.parse(path.read_text())
    out = []

    def visit(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                name = f"{prefix}.{child.name}" if prefix else child.name
                out.append((child.lineno, child.end_lineno, name))
                visit(child, name)
    visit(tree, "")
    return out


def citations() -> dict[str, list[str]]:
    """label -> sorted list of ``module:function`` citing ``Eq. (label)`` (or ``Eqs. ..., (label)``)."""
    found: dict[str, set[str]] = {}
    files = sorted((ROOT / "src").rglob("*.py")) + sorted((ROOT / "plugins").rglob("*.py"))
    for path in files:
        text = path.read_text().splitlines()
        owners = _owners(path)
        rel = path.relative_to(ROOT).as_posix()
        module = re.sub(r"^(src|plugins/[^/]+/src)/", "", rel)[:-3].replace("/", ".").removesuffix(".__init__")
        for i, line in enumerate(text, 1):
            for lab in re.findall(r"\(((?:e|eq):[A-Za-z0-9_]+)\)", line):
                inner = [o for o in owners if o[0] <= i <= o[1]]
                name = max(inner, key=lambda o: o[0])[2] if inner else "(module)"
                found.setdefault(lab, set()).add(f"{module}:{name}")
    return {k: sorted(v) for k, v in found.items()}


def table(labels: list[str]) -> str:
    cites = citations()
    rows = ["| equation | implemented and cited in |", "|---|---|"]
    for lab in labels:
        where = cites.get(lab)
        rows.append(f"| `({lab})` | " + (", ".join(f"`{w}`" for w in where) if where else
                                          "no docstring or comment cites this label") + " |")
    return "\n".join(rows)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", default="", help="a Markdown file holding the table between the markers")
    ap.add_argument("--write", default="", help="a Markdown file whose table (between the markers) is regenerated")
    args = ap.parse_args()
    if args.write:
        doc = Path(args.write)
        head, rest = doc.read_text().split(BEGIN, 1)
        tail = rest.split(END, 1)[1]
        doc.write_text(f"{head}{BEGIN}\n{table(paper_labels(doc))}\n{END}{tail}")
        return 0
    if args.check:
        doc = Path(args.check)
        text = doc.read_text()
        current = text.split(BEGIN, 1)[1].split(END, 1)[0].strip()
        expected = table(paper_labels(doc))
        if current != expected:
            print(f"{doc}: the equation table is stale; regenerate it with python scripts/equation_table.py",
                  file=sys.stderr)
            return 1
        return 0
    print(table(paper_labels()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
