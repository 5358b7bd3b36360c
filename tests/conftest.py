"""Shared fixtures: "install" a plugin distribution without pip or network.

``fake_dist(name, entry_points, files={...}, paths=[...])`` writes a
``<name>-<version>.dist-info`` folder (METADATA + entry_points.txt) into a
temporary directory and puts it (and optional package source paths) on
``sys.path``; ``importlib.metadata`` then discovers it exactly as after
``pip install``. Everything is undone after the test.
"""
from __future__ import annotations

import importlib
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
LJ104_SRC = REPO / "examples" / "plugin-lj104" / "src"


@pytest.fixture
def same_shells():
    """``same_shells(committed, refit, rel=1e-3)``: each shell's corrugation ``Psi_2k(g_n)`` of two multi-shell
    parameter sets agrees over the tubes' gaps (0.29-0.45 nm) to ``rel`` of the shell's largest value. A refit of a
    committed scan need not give the same parameters: steep or nearly cancelling exponentials move by 1e-7 to 3 %
    between LAPACK / scipy builds while the functions they sum to move by 1e-5 at most."""
    import numpy as np

    import contactlaws as cl

    gaps = np.linspace(0.29, 0.45, 33)

    def law(p):
        return cl.get_law("multishell", p.model_dump() if hasattr(p, "model_dump") else p, below_limit="ignore")

    def check(committed, refit, rel=1e-3):
        a, b = law(committed).psi2(gaps)[0], law(refit).psi2(gaps)[0]
        np.testing.assert_array_less(np.abs(a - b).max(axis=0), rel * np.abs(b).max(axis=0) + 1e-300)

    return check


@pytest.fixture
def fake_dist(tmp_path, monkeypatch):
    created_modules: list[str] = []

    def install(name: str, entry_points: dict[str, str], *, version: str = "0.1.0",
                files: dict[str, str] | None = None, paths: tuple[Path, ...] = ()) -> Path:
        site = tmp_path / f"site-{name}"
        info = site / f"{name.replace('-', '_')}-{version}.dist-info"
        info.mkdir(parents=True)
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n")
        lines = ["[contactlaws.plugins]"] + [f"{k} = {v}" for k, v in entry_points.items()]
        (info / "entry_points.txt").write_text("\n".join(lines) + "\n")
        for rel, text in (files or {}).items():
            p = site / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_text(text)
            created_modules.append(rel.split("/")[0].removesuffix(".py"))
        for p in paths:
            monkeypatch.syspath_prepend(str(p))
        monkeypatch.syspath_prepend(str(site))
        importlib.invalidate_caches()
        return site

    yield install
    for mod in list(sys.modules):
        if any(mod == m or mod.startswith(m + ".") for m in created_modules + ["contactlaws_lj104"]):
            del sys.modules[mod]


@pytest.fixture
def lj104_installed(fake_dist):
    """The example plugin ``examples/plugin-lj104`` as if pip-installed."""
    fake_dist("contactlaws-lj104", {"lj104": "contactlaws_lj104.plugin"}, paths=(LJ104_SRC,))
    return LJ104_SRC


@pytest.fixture(autouse=True)
def _isolated_registry():
    """Undo what a test registers in the process-wide registry (sets, laws, variants)."""
    import contactlaws

    reg = contactlaws.registry()
    saved = (dict(reg.laws), dict(reg.parameter_sets), dict(reg.variants), list(reg.problems))
    yield
    contactlaws.reset_registry(reg)
    reg.laws, reg.parameter_sets, reg.variants, reg.problems = (type(s)(s) for s in saved)
