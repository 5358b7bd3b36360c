"""Old import paths of modules that moved out of the law package (kept for one release, with a warning).

The scenes, fidelities, studies, plots and the command line moved to :mod:`cntstudies`, the atomistic
reference to :mod:`cntatomistic` (docs/architecture.md). ``import contactlaws.fidelity`` and
``from contactlaws import fidelity`` still work and give the new module, with a :class:`DeprecationWarning`
that names the new path. The law package itself imports none of them: the alias is resolved by name.
"""
from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import warnings

MOVED = {"contactlaws.scene": "cntstudies.scene", "contactlaws.fidelity": "cntstudies.fidelity",
         "contactlaws.study": "cntstudies.study", "contactlaws.plots": "cntstudies.plots",
         "contactlaws.cli": "cntstudies.cli", "contactlaws.atomistic": "cntatomistic"}


def new_name(old: str) -> str | None:
    """The module that ``old`` (a moved module or one below it) is now, or None."""
    for prefix, target in MOVED.items():
        if old == prefix or old.startswith(prefix + "."):
            return target + old[len(prefix):]
    return None


def warn(old: str, new: str, stacklevel: int = 3) -> None:
    warnings.warn(f"{old} moved to {new}; import {new} instead (the old path goes in the next release)",
                  DeprecationWarning, stacklevel=stacklevel)


class _Alias(importlib.abc.Loader):
    def __init__(self, target: str) -> None:
        self.target = target

    def create_module(self, spec):
        warn(spec.name, self.target, stacklevel=8)
        return importlib.import_module(self.target)

    def exec_module(self, module) -> None:      # the target is already executed
        pass


class _Finder(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname, path=None, target=None):
        new = new_name(fullname)
        if new is None:
            return None
        return importlib.machinery.ModuleSpec(fullname, _Alias(new))


def install() -> None:
    if not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.insert(0, _Finder())
