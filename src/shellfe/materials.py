"""Shell materials: membrane and bending Voigt matrices on the reference metric.

Both energies are quadratic (Saint Venant-Kirchhoff in 2D for the membrane,
linear in the curvature change for bending) with the isotropic tensor
``C^{abcd} = l G^{ab} G^{cd} + m (G^{ac} G^{bd} + G^{ad} G^{bc})`` built from the
contravariant reference metric ``G^{ab}``:

* :class:`Graphene`: membrane Lame constants ``lam, mu`` [N/m = nN/nm] (paper
  Appendix B, Table coil_param), bending stiffness ``c_b`` [nN nm] with bending
  energy ``c_b/2 [nu_b (tr K)^2 + (1 - nu_b) K:K]`` (``nu_b = 0`` by default,
  so a cylinder of curvature change ``k`` stores ``c_b k^2 / 2``, the
  definition by which the paper fits ``c_b``).
* :class:`IsotropicKL`: Young's modulus ``E``, Poisson ratio ``nu`` and
  thickness ``t`` (membrane ``E t/(1-nu^2)``, bending ``E t^3/(12(1-nu^2))``)
  for the shell obstacle course.

Materials are pluggable: a distribution registers a hook implementation of
:func:`shellfe_materials` (returning :class:`MaterialSpec`) under the
entry-point group ``shellfe.materials``.
"""
from __future__ import annotations

import importlib.metadata as md
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pluggy
from pydantic import BaseModel, ConfigDict, Field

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


class Graphene(ShellMaterial):
    """Graphene membrane/bending model (Lame constants in N/m = nN/nm, c_b in nN nm)."""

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


@dataclass(frozen=True)
class MaterialSpec:
    """A registered material model with named parameter sets."""

    name: str
    model: type[ShellMaterial]
    parameter_sets: dict[str, dict[str, float]] = field(default_factory=dict)
    description: str = ""


class _Hooks:
    @hookspec
    def shellfe_materials(self) -> list:
        """Return a list of :class:`MaterialSpec`."""


class _Builtin:
    @hookimpl
    def shellfe_materials(self) -> list:
        return [
            MaterialSpec("graphene", Graphene, {
                "REBO+LJ": {"lam": 48.27, "mu": 131.42, "c_b": 0.354},
                "DFT": {"lam": 69.01, "mu": 143.05, "c_b": 0.242},
            }, "graphene membrane + bending, paper Appendix B Table coil_param"),
            MaterialSpec("isotropic_kl", IsotropicKL, {}, "isotropic KL shell (E, nu, thickness)"),
        ]


_SPECS: dict[str, MaterialSpec] | None = None


def _specs() -> dict[str, MaterialSpec]:
    global _SPECS
    if _SPECS is None:
        pm = pluggy.PluginManager(PROJECT)
        pm.add_hookspecs(_Hooks)
        pm.register(_Builtin(), name="builtin")
        for ep in md.entry_points(group=ENTRY_POINT_GROUP):
            pm.register(ep.load(), name=ep.name)
        specs: dict[str, MaterialSpec] = {}
        for lst in pm.hook.shellfe_materials():
            for s in lst:
                if s.name in specs:
                    raise ValueError(f"material {s.name!r} registered twice")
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
    return spec.model(**values)
