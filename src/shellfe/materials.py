"""Shell materials: membrane and bending Voigt matrices on the reference metric.

Both energies are quadratic (Saint Venant-Kirchhoff in 2D for the membrane,
linear in the curvature change for bending) with the isotropic tensor
``C^{abcd} = l G^{ab} G^{cd} + m (G^{ac} G^{bd} + G^{ad} G^{bc})`` built from the
contravariant reference metric ``G^{ab}``:

* :class:`SheetMaterial`: a two-dimensional sheet with membrane Lame constants
  ``lam, mu`` [N/m = nN/nm] and bending stiffness ``c_b`` [nN nm] with bending
  energy ``c_b/2 [nu_b (tr K)^2 + (1 - nu_b) K:K]`` (``nu_b = 0`` by default,
  so a cylinder of curvature change ``k`` stores ``c_b k^2 / 2``, the
  definition by which the paper fits ``c_b``).
* :class:`IsotropicKL`: Young's modulus ``E``, Poisson ratio ``nu`` and
  thickness ``t`` (membrane ``E t/(1-nu^2)``, bending ``E t^3/(12(1-nu^2))``)
  for the shell obstacle course.

Materials are plugins of the same kind as laws: a distribution's ``contactlaws.plugins`` entry point
implements the ``contactlaws_materials`` hook and returns :class:`contactlaws.MaterialSpec` objects (a model
class, or ``"module:Class"``, and named parameter sets); the paper's graphene constants (Appendix B, Table
coil_param) come that way from the paper's plugin. The engine itself knows only the generic models. The
older entry-point group ``shellfe.materials`` is still read, with a DeprecationWarning, for one release.
"""
from __future__ import annotations

import importlib.metadata as md
from dataclasses import replace
from typing import Any

import numpy as np
import pluggy
from pydantic import BaseModel, ConfigDict, Field

from contactlaws.registry import MaterialSpec

PROJECT = "shellfe"
ENTRY_POINT_GROUP = "shellfe.materials"
hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)

_PAIRS = ((0, 0), (1, 1), (0, 1))


def isotropic_voigt(Ginv: np.ndarray, lam: float, mu: float) -> np.ndarray:
    """Voigt matrix (m,3,3) of ``lam G^ab G^cd + mu (G^ac G^bd + G^ad G^bc)`` for ``Ginv`` (m,2,2)."""
    D = np.empty(Ginv.shape[:-2] + (3, 3))
    for I, (a, b) in enumerate(_PAIRS):
        for J, (c, d) in enumerate(_PAIRS):
            D[..., I, J] = lam * Ginv[..., a, b] * Ginv[..., c, d] + mu * (
                Ginv[..., a, c] * Ginv[..., b, d] + Ginv[..., a, d] * Ginv[..., b, c])
    return D


class ShellMaterial(BaseModel):
    """Base: subclasses give ``membrane_lame`` and ``bending_lame`` (l, m) pairs."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    def membrane_lame(self) -> tuple[float, float]:  # pragma: no cover - abstract
        raise NotImplementedError

    def bending_lame(self) -> tuple[float, float]:  # pragma: no cover - abstract
        raise NotImplementedError

    def voigt(self, Ginv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Membrane and bending Voigt matrices at points with inverse reference metric ``Ginv``."""
        return isotropic_voigt(Ginv, *self.membrane_lame()), isotropic_voigt(Ginv, *self.bending_lame())


class SheetMaterial(ShellMaterial):
    """A two-dimensional sheet: membrane Lame constants [N/m = nN/nm], bending stiffness c_b [nN nm]."""

    lam: float = Field(gt=0, lt=1e6, description="Lame constant lambda [N/m]")
    mu: float = Field(gt=0, lt=1e6, description="Lame constant mu [N/m]")
    c_b: float = Field(gt=0, lt=1e5, description="bending stiffness [nN nm]")
    nu_b: float = Field(default=0.0, ge=0.0, lt=0.5, description="bending Poisson ratio (trace term)")

    def membrane_lame(self) -> tuple[float, float]:
        return self.lam, self.mu

    def bending_lame(self) -> tuple[float, float]:
        return self.c_b * self.nu_b, 0.5 * self.c_b * (1 - self.nu_b)

    @property
    def young_2d(self) -> float:
        """2D Young's modulus E_2D = 4 mu (lam + mu)/(lam + 2 mu) [N/m] (2D Hooke's law, Appendix B)."""
        return 4 * self.mu * (self.lam + self.mu) / (self.lam + 2 * self.mu)

    @property
    def poisson(self) -> float:
        """2D Poisson ratio lam/(lam + 2 mu)."""
        return self.lam / (self.lam + 2 * self.mu)


class IsotropicKL(ShellMaterial):
    """Isotropic linear-elastic Kirchhoff-Love shell: E [force/area], nu, thickness t [length]."""

    E: float = Field(gt=0)
    nu: float = Field(ge=-0.99, lt=0.5)
    thickness: float = Field(gt=0)

    def membrane_lame(self) -> tuple[float, float]:
        E, nu, t = self.E, self.nu, self.thickness
        return E * nu * t / (1 - nu ** 2), E * t / (2 * (1 + nu))

    def bending_lame(self) -> tuple[float, float]:
        l, m = self.membrane_lame()
        f = self.thickness ** 2 / 12
        return l * f, m * f


class _Hooks:
    @hookspec
    def shellfe_materials(self) -> list:
        """Deprecated: return a list of material specs (use the ``contactlaws_materials`` hook)."""


#: the engine's own, generic models (no parameter sets: give the fields)
BUILTIN = (MaterialSpec("sheet", "shellfe.materials:SheetMaterial", {}, "2D sheet: Lame constants and bending"),
           MaterialSpec("isotropic_kl", "shellfe.materials:IsotropicKL", {}, "isotropic KL shell (E, nu, thickness)"))

_SPECS: dict[str, MaterialSpec] | None = None


def _model(spec: MaterialSpec) -> type[ShellMaterial]:
    """The material class of a spec (``"module:Class"`` imported here)."""
    model = spec.model
    if isinstance(model, str):
        import importlib

        module, _, name = model.partition(":")
        model = getattr(importlib.import_module(module), name)
    if not (isinstance(model, type) and issubclass(model, ShellMaterial)):
        raise TypeError(f"material {spec.name!r}: model {spec.model!r} is not a shellfe.materials.ShellMaterial")
    return model


def _legacy_specs() -> list:
    """Materials from the deprecated ``shellfe.materials`` entry-point group (failures warned, not raised)."""
    import warnings

    eps = list(md.entry_points(group=ENTRY_POINT_GROUP))
    if not eps:
        return []
    pm = pluggy.PluginManager(PROJECT)
    pm.add_hookspecs(_Hooks)
    for ep in eps:
        warnings.warn(f"material plugin {ep.name!r} uses the entry-point group {ENTRY_POINT_GROUP!r}; register it "
                      "with the contactlaws_materials hook in 'contactlaws.plugins' (the old group goes in the next "
                      "release)", DeprecationWarning, stacklevel=3)
        try:
            pm.register(ep.load(), name=ep.name)
        except Exception as exc:                                    # noqa: BLE001  (isolated and named)
            warnings.warn(f"material plugin {ep.name!r} could not be loaded: {type(exc).__name__}: {exc}",
                          RuntimeWarning, stacklevel=3)
    out = []
    for impl in pm.hook.shellfe_materials.get_hookimpls():
        try:
            out += [replace(s, plugin=impl.plugin_name) for s in impl.function()]
        except Exception as exc:                                    # noqa: BLE001
            warnings.warn(f"material plugin {impl.plugin_name!r} failed: {type(exc).__name__}: {exc}",
                          RuntimeWarning, stacklevel=3)
    return out


def _specs() -> dict[str, MaterialSpec]:
    global _SPECS
    if _SPECS is None:
        import contactlaws

        specs: dict[str, MaterialSpec] = {s.name: replace(s, plugin="shellfe") for s in BUILTIN}
        for s in [*contactlaws.registry().materials.values(), *_legacy_specs()]:
            if s.name in specs:
                raise ValueError(f"material {s.name!r} registered twice (plugins {specs[s.name].plugin!r} and "
                                 f"{s.plugin!r})")
            specs[s.name] = s
        _SPECS = specs
    return _SPECS


def available_materials() -> dict[str, list[str]]:
    """Material names and their parameter-set names."""
    return {n: sorted(s.parameter_sets) for n, s in sorted(_specs().items())}


def get_material(name: str, parameters: str | dict[str, Any] | None = None, **overrides: Any) -> ShellMaterial:
    """Build a registered material from a set name (e.g. ``"REBO+LJ"``) or a mapping, validated by pydantic."""
    specs = _specs()
    if name not in specs:
        raise KeyError(f"unknown material {name!r}; available: {sorted(specs)}")
    spec = specs[name]
    if isinstance(parameters, str):
        if parameters not in spec.parameter_sets:
            raise KeyError(f"material {name!r} has no parameter set {parameters!r}; "
                           f"available: {sorted(spec.parameter_sets)}")
        values = dict(spec.parameter_sets[parameters])
    else:
        values = dict(parameters or {})
    values.update(overrides)
    for key in spec.geometry_keys:                 # the rolled wall's geometry: for the scene builders, not the model
        values.pop(key, None)
    return _model(spec)(**values)


def __getattr__(name: str):
    """``Graphene``: the generic :class:`SheetMaterial` (the old name, kept for one release with a warning)."""
    if name == "Graphene":
        import warnings

        warnings.warn("shellfe.materials.Graphene is now shellfe.materials.SheetMaterial (the graphene constants "
                      "are the paper plugin's 'graphene' material)", DeprecationWarning, stacklevel=2)
        return SheetMaterial
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
