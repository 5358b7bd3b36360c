"""Old import paths of modules that moved out of the law package (kept for one release, with a warning).

The scenes, fidelities, studies, plots and the command line moved to :mod:`cntstudies`, the atomistic
reference to :mod:`cntatomistic`, the shell engine's scene descriptions (``shellfe.scene``, the
configuration half of ``shellfe.walls``) and its command line to :mod:`cntstudies` too (docs/architecture.md). ``import contactlaws.fidelity`` and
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
         "contactlaws.cli": "cntstudies.cli", "contactlaws.atomistic": "cntatomistic",
         "shellfe.scene": "cntstudies.shell_scene", "shellfe.cli": "cntstudies.shell_cli"}
#: names that left a module which itself stayed (module, name) -> new module
MOVED_NAMES = {**{("shellfe.walls", n): "cntstudies.walls"
                  for n in ("WallsConfig", "WallMesh", "run_walls", "load_walls", "common_axial_period")},
               **{("cntstudies.fidelity", n): "cntstudies.ladder" for n in ("compare", "auto")}}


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


def moved_name(module: str, name: str):
    """The object ``name`` that moved out of ``module`` (with a warning), or raise AttributeError."""
    new = MOVED_NAMES.get((module, name))
    if new is None:
        raise AttributeError(f"module {module!r} has no attribute {name!r}")
    warn(f"{module}.{name}", f"{new}.{name}")
    return getattr(importlib.import_module(new), name)
