"""The package layers: imports run one way, and the old import paths of moved modules still work (with a
deprecation warning) for one release."""
from __future__ import annotations

import ast
import importlib
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
#: layer of each package: a module may import only from its own layer or below
LAYERS = {"contactlaws": 0, "shellfe": 1, "cntatomistic": 1, "cntstudies": 2}


def _imports(path: Path) -> set[str]:
    """Top-level package names imported anywhere in a module (also inside functions)."""
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module.split(".")[0])
    return out


@pytest.mark.parametrize("package", sorted(LAYERS))
def test_imports_run_one_way(package):
    bad = []
    for path in sorted((SRC / package).rglob("*.py")):
        for name in _imports(path) & set(LAYERS):
            if LAYERS[name] > LAYERS[package] or (LAYERS[name] == LAYERS[package] and name != package):
                bad.append(f"{path.relative_to(SRC)} imports {name}")
    assert not bad, "imports against the layers:\n" + "\n".join(bad)


def test_the_engine_knows_nothing_of_the_papers_cases():
    bad = [str(p.relative_to(SRC)) for p in (SRC / "shellfe").rglob("*.py")
           if any(k in p.read_text() for k in ("PAPER_CASE_DATA", "PAPER_CASES"))]
    assert not bad, f"shellfe modules that use the paper's cases: {bad}"


@pytest.mark.parametrize("old, new", [("contactlaws.fidelity", "cntstudies.fidelity"),
                                      ("contactlaws.scene", "cntstudies.scene"),
                                      ("contactlaws.atomistic.structures", "cntatomistic.structures"),
                                      ("shellfe.scene", "cntstudies.shell_scene")])
def test_old_import_paths_warn_and_give_the_new_module(old, new):
    code = (f"import warnings, importlib\nwith warnings.catch_warnings(record=True) as w:\n"
            f"    warnings.simplefilter('always')\n    m = importlib.import_module({old!r})\n"
            f"import {new} as n\nassert m is n, (m, n)\n"
            f"assert any(issubclass(x.category, DeprecationWarning) and {new!r} in str(x.message) for x in w), w\n")
    subprocess.run([sys.executable, "-c", code], check=True)       # a fresh interpreter: nothing cached


def test_from_import_of_a_moved_module_warns():
    import contactlaws

    contactlaws.__dict__.pop("study", None)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        from contactlaws import study
    assert study is importlib.import_module("cntstudies.study")
    assert any(issubclass(x.category, DeprecationWarning) and "cntstudies.study" in str(x.message) for x in w)
    with pytest.raises(AttributeError, match="no attribute 'nothing_here'"):
        contactlaws.nothing_here


def test_a_name_that_left_the_engine_module_warns():
    import shellfe.walls as engine

    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        cfg_type = engine.WallsConfig
    assert cfg_type is importlib.import_module("cntstudies.walls").WallsConfig
    assert any(issubclass(x.category, DeprecationWarning) and "cntstudies.walls" in str(x.message) for x in w)
    with pytest.raises(AttributeError, match="has no attribute 'nothing'"):
        engine.nothing


def test_the_equation_table_matches_the_code():
    """docs/architecture.md's table from each equation of the paper to the code that cites it is regenerated
    from the docstrings (scripts/equation_table.py); a stale table fails."""
    root = Path(__file__).resolve().parents[1]
    proc = subprocess.run([sys.executable, str(root / "scripts/equation_table.py"), "--check",
                           str(root / "docs/architecture.md")], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr


def test_one_equation_label_style():
    """Docstrings cite the paper's equations as ``Eq. (e:label)``: no bare or prefix-less labels."""
    import re

    bad = []
    for path in sorted(SRC.rglob("*.py")) + sorted((SRC.parent / "plugins").rglob("*.py")):
        for i, line in enumerate(path.read_text().splitlines(), 1):
            if re.search(r"\bEqs?\. (?!\((?:e|eq):)", line):
                bad.append(f"{path.name}:{i}: {line.strip()[:80]}")
    assert not bad, "equation citations not in the style Eq. (e:label):\n" + "\n".join(bad)


def test_no_module_over_450_lines():
    """Short modules with one job each: none of the packages' or plugins' modules is over 450 lines."""
    long = [f"{p.relative_to(SRC.parent)} ({n} lines)" for p in sorted(SRC.rglob("*.py")) +
            sorted((SRC.parent / "plugins").rglob("*.py")) if (n := len(p.read_text().splitlines())) > 450]
    assert not long, "modules over 450 lines: " + ", ".join(long)


def test_one_loading_class_for_every_scene_and_engine():
    """One loading description: the scene's and both shell scene files' loadings are the same class, the shell
    files' older field names are accepted, and the shell engines refuse a path they cannot walk."""
    import re

    from cntstudies.loading import Loading
    from cntstudies.scene import Scene
    from cntstudies.shell_scene import SceneConfig
    from cntstudies.walls import WallsConfig

    defs = [p.name for p in SRC.rglob("*.py") if re.search(r"^class \w*Loading\w*\(", p.read_text(), re.M)]
    assert defs == ["loading.py"]
    assert type(Scene.paper_case(1).loading) is Loading
    assert SceneConfig.model_fields["loading"].annotation is Loading is WallsConfig.model_fields["loading"].annotation
    old = Loading.model_validate({"kind": "twist", "max": 0.2, "n_steps": 4})
    assert (old.mode, old.stop, old.steps) == ("twist", 0.2, 4) == (old.kind, old.max, old.n_steps)
    assert np.allclose(old.path(1.0), [0.0, 0.05, 0.1, 0.15, 0.2])
    assert np.allclose(Loading(mode="pullout", stop=0.4, steps=4).values(None), [0, 0.1, 0.2, 0.3, 0.4])
    with pytest.raises(ValueError, match="for bilayer scenes"):
        SceneConfig(loading={"mode": "slide"})
    with pytest.raises(ValueError, match="relaxed state"):
        WallsConfig(loading={"start": 0.1, "stop": 0.3})


def _module_graph() -> dict[str, set[str]]:
    """Module -> modules of src/ it imports at run time (anywhere in it; imports under TYPE_CHECKING excluded)."""
    def name_of(p: Path) -> str:
        parts = list(p.relative_to(SRC).with_suffix("").parts)
        return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)

    mods = {name_of(p): p for p in SRC.rglob("*.py")}
    graph = {}
    for m, p in mods.items():
        tree = ast.parse(p.read_text())
        pkg = m if p.name == "__init__.py" else m.rsplit(".", 1)[0]
        typing_only = {id(n) for node in ast.walk(tree) if isinstance(node, ast.If)
                       and getattr(node.test, "id", "") == "TYPE_CHECKING" for n in ast.walk(node)}
        deps = set()
        for node in ast.walk(tree):
            if id(node) in typing_only:
                continue
            if isinstance(node, ast.ImportFrom):
                base = pkg.split(".")[:len(pkg.split(".")) - (node.level - 1)] if node.level else []
                target = ".".join(base + ([node.module] if node.module else []))
                cands = [target] + [f"{target}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                cands = [a.name for a in node.names]
            else:
                continue
            deps |= {c for c in cands if c in mods and c != m}
        graph[m] = deps
    return graph


def test_no_import_cycle_between_modules():
    """Imports between modules run one way too (a package's __init__ re-exporting its submodules aside)."""
    graph = _module_graph()
    cycles = []

    def visit(start, node, path):
        for n in graph[node]:
            if n.startswith(node + "."):                       # package -> its own submodule
                continue
            if n == start:
                cycles.append(" -> ".join(path + [n]))
            elif n not in path and len(path) < 8:
                visit(start, n, path + [n])

    for m in graph:
        visit(m, m, [m])
    assert not cycles, "import cycles:\n" + "\n".join(sorted(set(cycles))[:10])
