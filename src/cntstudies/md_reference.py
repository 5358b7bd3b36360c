"""The committed LAMMPS curves of the paper's Cases 1-3 (package data ``data/md_reference.json``, gathered by
``scripts/md_reference.py`` from the ladder benchmark's records): what the figures overlay where the paper's
figures show molecular dynamics. Our own LAMMPS runs, at the paper's tube length, LJ between the walls."""
from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cache
from importlib import resources

import numpy as np


@dataclass(frozen=True)
class ReferenceCurve:
    """One LAMMPS curve: ``output`` [``units``] over ``variable`` (``u`` [nm] or ``phi`` [rad])."""

    case: int
    mode: str
    model: str
    label: str
    variable: str
    output: str
    units: str
    values: np.ndarray
    curve: np.ndarray
    record: str


@cache
def _all() -> tuple[ReferenceCurve, ...]:
    text = resources.files("cntstudies").joinpath("data", "md_reference.json").read_text()
    return tuple(ReferenceCurve(case=c["case"], mode=c["mode"], model=c["model"], label=c["label"],
                                variable=c["variable"], output=c["output"], units=c["units"],
                                values=np.asarray(c["values"], float), curve=np.asarray(c["curve"], float),
                                record=c["record"]) for c in json.loads(text)["curves"])


def reference_curves(case: int, mode: str) -> list[ReferenceCurve]:
    """The LAMMPS curves of paper case ``case`` (1-3) in ``mode`` ("pullout" or "twist"); [] where none."""
    if case not in (1, 2, 3):
        raise ValueError(f"case must be 1, 2 or 3 (the paper's cases), got {case!r}")
    if mode not in ("pullout", "twist"):
        raise ValueError(f"mode must be 'pullout' or 'twist', got {mode!r}")
    return [c for c in _all() if c.case == case and c.mode == mode]
