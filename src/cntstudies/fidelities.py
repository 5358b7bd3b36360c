"""Which fidelities there are, where their runners live and what each declares it can model.

:func:`cntstudies.fidelity.run` looks a fidelity up here: it imports the runner (``module:function``) and
refuses a scene outside the fidelity's :class:`Capabilities` with a FidelityUnavailable that says why.
:func:`register_fidelity` adds one (a third party's model, a variant of a built-in).
"""
from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Capabilities:
    """What a fidelity can model: scene kinds (``tubes``, ``bilayer``), loading modes (``pullout``, ``twist``,
    ``slide``), whether it returns contact fields, the modules it needs, what its ``size`` counts."""

    scenes: tuple[str, ...]
    modes: tuple[str, ...]
    fields: bool
    requires: tuple[str, ...] = ()
    size_kind: str = ""
    summary: str = ""

    def unsupported(self, scene: Any) -> str | None:
        """Why this fidelity cannot run ``scene`` (None: it can, as far as the declaration goes)."""
        if scene.kind not in self.scenes:
            return f"models {' and '.join(self.scenes)} scenes, not {scene.kind}"
        if scene.loading.mode not in self.modes:
            return f"walks {', '.join(self.modes)} paths, not {scene.loading.mode}"
        for module in self.requires:
            if importlib.util.find_spec(module) is None:
                return f"needs the module {module!r}, which is not installed"
        return None

    def to_dict(self) -> dict[str, Any]:
        return {"scenes": list(self.scenes), "modes": list(self.modes), "fields": self.fields,
                "requires": list(self.requires), "size_kind": self.size_kind, "summary": self.summary}


#: The fidelities in order of increasing cost, and where their runners live (``module:function``).
RUNNERS: dict[str, str] = {
    "analytical": "cntstudies.fidelity:run_analytical",
    "rigid": "cntstudies.fidelity:run_rigid",
    "fe": "cntstudies.fidelity:run_fe",
    "fe-both": "cntstudies.fidelity:run_fe_both",
    "atomistic": "cntstudies.fidelity:run_atomistic",
}
#: What each fidelity declares it can do; :func:`run` refuses a scene outside it (FidelityUnavailable).
CAPABILITIES: dict[str, Capabilities] = {
    "analytical": Capabilities(("tubes", "bilayer"), ("pullout", "twist", "slide"), False, (), "Fourier terms",
                               "closed form for rigid tubes (laws with a Fourier form) or the flat law itself"),
    "rigid": Capabilities(("tubes", "bilayer"), ("pullout", "twist", "slide"), False, (), "quadrature points",
                          "quadrature over the rigid slave tube, or the flat law along the path"),
    "fe": Capabilities(("tubes",), ("pullout", "twist"), True, ("shellfe",), "degrees of freedom",
                       "shell FE slave against a rigid master cylinder"),
    "fe-both": Capabilities(("tubes",), ("pullout", "twist"), True, ("shellfe",), "degrees of freedom",
                            "every wall a shell FE, no rigid master"),
    "atomistic": Capabilities(("tubes", "bilayer"), ("pullout", "twist", "slide"), False, ("lammps",), "atoms",
                              "LAMMPS molecular statics (tubes) or rigid scans (bilayers), extra [md]"),
}


def order() -> tuple[str, ...]:
    """The fidelities in order of increasing cost: the built-ins, then the registered ones."""
    return tuple(RUNNERS)


def register_fidelity(name: str, runner: str, capabilities: Capabilities, *, override: bool = False) -> None:
    """Add a fidelity (``runner`` = ``"module:function"`` taking a Scene and returning a curve dataset in the
    archive schema) with what it can do; it joins :func:`order` after the built-ins. A registered name is
    refused unless ``override=True``."""
    if not isinstance(name, str) or not name or ":" in name:
        raise ValueError(f"fidelity name must be a non-empty string without ':' (got {name!r})")
    if not isinstance(runner, str) or runner.count(":") != 1:
        raise ValueError(f"runner must be 'module:function' (got {runner!r})")
    if not isinstance(capabilities, Capabilities):
        raise TypeError(f"capabilities must be a Capabilities, got {type(capabilities).__name__}")
    if name in RUNNERS and not override:
        raise ValueError(f"fidelity {name!r} is already registered (override=True replaces it)")
    RUNNERS[name] = runner
    CAPABILITIES[name] = capabilities


def capabilities() -> dict[str, dict[str, Any]]:
    """Every fidelity's declaration, in :func:`order` (for listings and documentation)."""
    return {name: CAPABILITIES[name].to_dict() for name in RUNNERS if name in CAPABILITIES}
