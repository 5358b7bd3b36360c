"""Scenes: one validated description of a tube pair, its law, loading and outputs.

A scene runs at any fidelity (:mod:`cntstudies.fidelity`); each fidelity reads
only the sections it needs (``fe`` for the shell engine, ``atomistic`` for
LAMMPS). Loadable from TOML::

    name = "case1-pullout"
    [tubes]
    inner = [26, 0]
    outer = [35, 0]
    unit_cells = 24          # or length = 10.0584 (nm)
    radii = "relaxed"        # "unrelaxed" (chirality), "relaxed" (Table cnt_geo_after_relax) or [r_in, r_out]
    [law]
    name = "mgs2024"
    parameters = "LJ"
    variants = ["curvature"] # default for tubes
    [loading]
    mode = "pullout"         # or "twist"
    stop = 0.4191            # nm (pullout) or rad (twist); default one period
    steps = 24
"""
from __future__ import annotations

import functools
import math
import tomllib
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, ValidationError, model_validator

from contactlaws.nanotube import A_CC, PAPER_CASE_DATA, PAPER_CASES, ChiralityError, TubePair
from contactlaws.parameters import ParameterError, PositiveFinite, describe_validation_error

from .errors import SceneError
from .loading import Loading


class _Model(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class TubesConfig(_Model):
    inner: tuple[int, int]
    outer: tuple[int, int]
    unit_cells: int | None = Field(default=None, gt=0, description="length in common axial periods")
    length: PositiveFinite | None = Field(default=None, description="tube length [nm]")
    radii: Literal["unrelaxed", "relaxed", "predicted"] | tuple[PositiveFinite, PositiveFinite] = Field(
        default="unrelaxed", description="unrelaxed: chirality radii; relaxed: Table cnt_geo_after_relax (paper cases, "
        "an MD output); predicted: the walls relaxed by the continuum itself (contactlaws.relaxation, the scene's law "
        "and fe.material); or [r_in, r_out] in nm")
    a_cc: PositiveFinite | None = Field(default=None, description="C-C bond length of the walls' lattice [nm]; "
                                        "default the law's parameter set's a_cc (the lattice it was calibrated on; "
                                        "0.1397 for a law without one)")
    # the law's a_cc, set by the scene (never dumped: a scene with another law resolves it anew)
    _law_a_cc: float | None = PrivateAttr(default=None)

    @model_validator(mode="after")
    def _check(self) -> "TubesConfig":
        try:
            pair = self.pair
        except ChiralityError as exc:
            raise ValueError(str(exc)) from None
        if self.unit_cells is not None and self.length is not None:
            raise ValueError("give tubes.unit_cells or tubes.length, not both")
        if self.unit_cells is not None and pair.axial_period is None:
            raise ValueError(f"tubes {pair} are incommensurate: give tubes.length in nm")
        if self.radii == "relaxed" and self.paper_case(pair) is None:
            raise ValueError("tubes.radii = 'relaxed' uses Table cnt_geo_after_relax: paper cases only; "
                             "give [r_in, r_out] in nm instead")
        if isinstance(self.radii, tuple) and self.radii[1] <= self.radii[0]:
            raise ValueError(f"tubes.radii: r_out {self.radii[1]} nm must exceed r_in {self.radii[0]} nm")
        return self

    @staticmethod
    def paper_case(pair: TubePair) -> int | None:
        return next((k for k, v in PAPER_CASES.items() if v == pair), None)

    @property
    def pair(self) -> TubePair:
        return TubePair.from_indices(self.inner, self.outer, self.a_cc or self._law_a_cc or A_CC)

    @property
    def resolved_length(self) -> float:
        """Tube length [nm]: given, or unit cells x common period, or the paper's, or ~10 nm."""
        pair = self.pair
        if self.length is not None:
            return float(self.length)
        case = self.paper_case(pair)
        period = pair.axial_period
        if self.unit_cells is not None:
            return self.unit_cells * period
        if case is not None:
            return PAPER_CASE_DATA[case]["unit_cells"] * period
        if period is None:
            return 10.0
        return period * max(1, round(10.0 / period))

    @property
    def resolved_radii(self) -> tuple[float, float]:
        """``(r_in, r_out)`` [nm] (``"predicted"`` needs the law: :attr:`Scene.resolved_radii`)."""
        pair = self.pair
        if self.radii == "predicted":
            raise SceneError("tubes.radii = 'predicted' depends on the scene's law and material: use "
                             "Scene.resolved_radii")
        if self.radii == "unrelaxed":
            return pair.inner.radius, pair.outer.radius
        if self.radii == "relaxed":
            d = PAPER_CASE_DATA[self.paper_case(pair)]
            return d["r_inner_relaxed"], d["r_outer_relaxed"]
        return tuple(float(r) for r in self.radii)  # type: ignore[return-value]


class BilayerConfig(_Model):
    """A flat bilayer sliding along a straight path (paper Sec. 4.3, Figs. energy and F_AB1)."""

    g_n: PositiveFinite = Field(default=0.3366, description="normal gap [nm] (0.3366: AB equilibrium, LJ)")
    direction: Literal["armchair", "zigzag"] | float = Field(
        default="armchair", description="sliding direction: armchair, zigzag, or an angle from armchair [rad]")
    offset: tuple[float, float] = Field(default=(0.0, 0.0), description="start (g_a, g_z) [nm]; (a_cc, 0) is AB")
    a_cc: PositiveFinite = 0.1397

    @property
    def angle(self) -> float:
        """Direction of the path from the armchair axis [rad]."""
        if self.direction == "armchair":
            return 0.0
        if self.direction == "zigzag":
            return math.pi / 2
        return float(self.direction)

    @property
    def period(self) -> float:
        """Lattice period along armchair (3 a_cc) or zigzag (sqrt(3) a_cc) [nm]; armchair otherwise."""
        return math.sqrt(3.0) * self.a_cc if self.direction == "zigzag" else 3.0 * self.a_cc

    def gaps(self, s: np.ndarray) -> np.ndarray:
        """``(g_n, g_a, g_z)`` [nm] along the path at arc lengths ``s`` [nm]."""
        c, sn = math.cos(self.angle), math.sin(self.angle)
        return np.stack([np.full_like(s, self.g_n), self.offset[0] + c * s, self.offset[1] + sn * s], axis=-1)


class LawConfig(_Model):
    name: str = "mgs2024"
    parameters: str | dict[str, Any] = "LJ"
    variants: list[str] | None = Field(default=None, description="default: ['curvature'] for tubes")
    below_limit: Literal["warn", "error", "ignore"] = Field(
        default="warn", description="gaps below the conservative limit 0.29 nm: warn (recorded), error or ignore")

    def build(self, default_variants: tuple[str, ...] = ("curvature",), **options: Any):
        import contactlaws

        variants = tuple(self.variants) if self.variants is not None else default_variants
        options.setdefault("below_limit", self.below_limit)
        return contactlaws.get_law(self.name, parameters=self.parameters, variants=variants, **options)


LoadingConfig = Loading          #: the one loading description (:mod:`cntstudies.loading`)


class OutputsConfig(_Model):
    fields: bool = Field(default=False, description="surface fields p, t1, t2 (shell FE only)")
    field_steps: list[int] = Field(default_factory=list, description="load steps with field output")


class RigidConfig(_Model):
    slave: Literal["inner", "outer"] = "outer"
    n_circ: int | None = Field(default=None, ge=4, description="circumferential points (default: adaptive)")


#: the explicit ("fixed") mesh when only some of degree / n_axial / n_circ are given
FIXED_MESH_DEFAULTS = {"degree": 3, "n_axial": 16, "n_circ": 96}


class FEConfig(_Model):
    """Shell FE settings. ``mesh = "auto"`` (the default) picks the coarsest mesh of a ladder whose force
    amplitude is converged to ``tolerance`` (:func:`cntstudies.fidelity.run_fe`); giving ``n_axial``,
    ``n_circ`` or ``degree`` makes the mesh explicit (``"fixed"``) and it is honoured."""

    material: str = Field(default="REBO+LJ", description="graphene material set: REBO+LJ or DFT (Table coil_param), "
                          "AIREBO or REBO (measured with the reference's potentials, plugin contactlaws-reference)")
    slave: Literal["inner", "outer"] = "outer"
    mesh: Literal["auto", "fixed"] = Field(default="auto", description="auto: coarsest mesh meeting `tolerance`; "
                                           "fixed: degree / n_axial / n_circ as given (defaults 3, 16, 96); "
                                           "giving n_axial or n_circ makes it fixed")
    tolerance: float = Field(default=0.005, gt=0, lt=1, description="auto mesh: relative error of the force "
                             "amplitude (max - min) that the chosen mesh must meet (estimated)")
    degree: int | None = Field(default=None, ge=2, le=4, description="B-spline degree (auto: 2, fixed: 3)")
    n_axial: int | None = Field(default=None, ge=2, description="elements along the axis (n_axial + degree made "
                                "odd for finite tubes)")
    n_circ: int | None = Field(default=None, ge=8, description="elements around the circumference")
    periodic: bool = Field(default=False, description="infinitely long tubes: a periodic cell of whole axial periods, "
                           "results scaled to tubes.length")
    cell_length: float | None = Field(default=None, gt=0, description="periodic cell [nm]; default the smallest "
                                      "whole number of common axial periods >= 2 nm")
    integration: Literal["inner", "outer", "both"] = Field(default="both", description="fe-both: which wall of a pair "
                                                           "is integrated; both = symmetric two-half-pass")
    interaction: Literal["law", "atoms"] = Field(default="law", description="fe-both: how the walls interact: 'law' "
                                                 "(the scene's contact law) or 'atoms' (each wall carries its "
                                                 "lattice's atoms, which interact through fe.pair_potential; "
                                                 "periodic cells; cntstudies.lattice_walls)")
    pair_potential: str = Field(default="LJ-AIREBO", description="interaction = 'atoms': the atoms' pair potential "
                                "(LJ-AIREBO: AIREBO's LJ; KC-REBO: KC with the paper's constants, periodic only)")
    walls: Literal["shell", "lattice"] = Field(default="shell", description="interaction = 'atoms', periodic: "
                                               "'shell' (Kirchhoff-Love walls) or 'lattice' (each wall's stiffness "
                                               "its own lattice's to second order, with the sublattices' inner "
                                               "displacement; needs LAMMPS; cntstudies.lattice_stiffness)")
    options: dict[str, Any] = Field(default_factory=dict, description="engine options passed through")

    @model_validator(mode="before")
    @classmethod
    def _explicit_mesh(cls, data: Any) -> Any:
        # an explicit n_axial or n_circ is a fixed mesh, and it is honoured (a degree alone keeps the
        # automatic ladder, in that degree)
        if isinstance(data, dict) and any(data.get(k) is not None for k in ("n_axial", "n_circ")):
            data = {**data, "mesh": "fixed"}
        return data

    def fixed_mesh(self) -> dict[str, int]:
        """degree, n_axial, n_circ of an explicit mesh (defaults for the ones not given)."""
        return {k: (getattr(self, k) if getattr(self, k) is not None else v) for k, v in FIXED_MESH_DEFAULTS.items()}


class AtomisticConfig(_Model):
    potential: Literal["LJ", "KC", "Lebedeva"] = "LJ"
    relax: bool = Field(default=True, description="flexible walls (REBO) with minimization; False: rigid scan")
    options: dict[str, Any] = Field(default_factory=dict)


class Scene(_Model):
    """A double-walled tube scene (see module docstring)."""

    name: str = Field(default="scene", pattern=r"^[A-Za-z0-9_.+-]+$")
    tubes: TubesConfig | None = None
    bilayer: BilayerConfig | None = None
    law: LawConfig = LawConfig()
    loading: LoadingConfig = LoadingConfig()
    outputs: OutputsConfig = OutputsConfig()
    rigid: RigidConfig = RigidConfig()
    fe: FEConfig = FEConfig()
    atomistic: AtomisticConfig = AtomisticConfig()

    @model_validator(mode="after")
    def _geometry(self) -> "Scene":
        if (self.tubes is None) == (self.bilayer is None):
            raise ValueError("a scene has exactly one of [tubes] or [bilayer]")
        if self.bilayer is not None and self.loading.mode != "slide":
            raise ValueError("loading.mode must be 'slide' for a bilayer scene")
        if self.tubes is not None and self.loading.mode == "slide":
            raise ValueError("loading.mode 'slide' is for bilayer scenes; tubes take 'pullout' or 'twist'")
        if self.tubes is not None and self.tubes.a_cc is None:
            # the walls' lattice is the law's: a set calibrated at REBO's bond builds its tubes at REBO's bond
            self.tubes._law_a_cc = _law_a_cc(self.law)
        if self.tubes is not None and self.tubes.radii == "relaxed" and self.tubes.paper_case(self.tubes.pair) is None:
            raise ValueError(f"tubes.radii = 'relaxed' (Table cnt_geo_after_relax) holds for the paper's lattice, "
                             f"a_cc = 0.1397 nm; the walls here are at {self.tubes.pair.inner.a_cc} nm (the law's): "
                             "use 'predicted' or give [r_in, r_out] in nm")
        return self

    @property
    def output_units(self) -> str:
        return {"pullout": "nN", "twist": "nN nm", "slide": "nN/nm^2"}[self.loading.mode]

    @property
    def kind(self) -> str:
        return "tubes" if self.tubes is not None else "bilayer"

    @classmethod
    def paper_case(cls, case: int, mode: str = "pullout", **kw: Any) -> "Scene":
        """Case 1-3 of Table cnt_geo with relaxed radii (as the paper's FE)."""
        if case not in PAPER_CASES:
            raise SceneError(f"paper case must be 1, 2 or 3, got {case!r}")
        pair = PAPER_CASES[case]
        data = {"name": f"case{case}-{mode}",
                "tubes": {"inner": (pair.inner.n, pair.inner.m), "outer": (pair.outer.n, pair.outer.m),
                          "radii": "relaxed"},
                "loading": {"mode": mode}}
        for key, value in kw.items():
            data[key] = {**data.get(key, {}), **value} if isinstance(value, dict) else value
        return cls.from_dict(data)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "Scene":
        try:
            return cls.model_validate(data)
        except ValidationError as exc:
            raise SceneError(f"invalid scene: {describe_validation_error(exc, with_input=False)}") from None

    @classmethod
    def from_toml(cls, path: str | Path) -> "Scene":
        path = Path(path)
        if not path.is_file():
            raise SceneError(f"scene file {str(path)!r} does not exist")
        try:
            data = tomllib.loads(path.read_text())
        except tomllib.TOMLDecodeError as exc:
            raise SceneError(f"cannot parse scene file {str(path)!r}: {exc}") from None
        return cls.from_dict(data)

    def with_changes(self, **sections: Any) -> "Scene":
        """A copy with some sections updated, e.g. ``fe={"n_circ": 96}``."""
        data = self.model_dump()
        for key, value in sections.items():
            data[key] = {**data[key], **value} if isinstance(value, dict) and isinstance(data.get(key), dict) else value
        return self.from_dict(data)

    @property
    def resolved_radii(self) -> tuple[float, float]:
        """``(r_in, r_out)`` [nm] of the tubes; for ``tubes.radii = "predicted"`` those of :meth:`radial_relaxation`."""
        if self.tubes.radii != "predicted":
            return self.tubes.resolved_radii
        r = self.radial_relaxation()
        return float(r.radii[0]), float(r.radii[1])

    def radial_relaxation(self):
        """Both walls relaxed from their chirality radii by the continuum (:func:`contactlaws.relaxation.relaxed_radii`)
        under the scene's law and the ``graphene`` material set ``fe.material``: milliseconds, no MD input."""
        return _relax(self.tubes.inner, self.tubes.outer, self.law.model_dump_json(), self.fe.material,
                      self.tubes.pair.inner.a_cc)

    def law_instance(self, **options: Any):
        try:
            # tubes need the curvature correction (Sec. 3.2); a flat scene does not
            return self.law.build(("curvature",) if self.kind == "tubes" else (), **options)
        except ParameterError as exc:
            raise SceneError(f"law.parameters: {exc}") from None

    def path_values(self) -> np.ndarray:
        if self.bilayer is not None:
            return self.loading.values(None, self.bilayer.period)
        return self.loading.values(self.tubes.pair)

    def describe(self) -> str:
        p = self.path_values()
        if self.bilayer is not None:
            b = self.bilayer
            return (f"{self.name}: flat bilayer at g_n = {b.g_n} nm sliding {b.direction} from {b.offset} nm, "
                    f"{self.law.name}, s {p[0]:.4g}..{p[-1]:.4g} nm in {self.loading.steps} steps")
        r_in, r_out = self.resolved_radii
        unit = "nm" if self.loading.mode == "pullout" else "rad"
        return (f"{self.name}: {self.tubes.pair} L={self.tubes.resolved_length:.4f} nm r=({r_in:.4f}, {r_out:.4f}) nm, "
                f"{self.law.name}:{self.law.parameters if isinstance(self.law.parameters, str) else 'custom'}, "
                f"{self.loading.mode} {p[0]:.4g}..{p[-1]:.4g} {unit} in {self.loading.steps} steps")


@functools.lru_cache(maxsize=64)
def _relax(inner: tuple[int, int], outer: tuple[int, int], law_json: str, material_set: str, a_cc: float):
    import contactlaws
    from contactlaws.relaxation import relaxed_radii

    from contactlaws.nanotube import free_radius

    pair = TubePair.from_indices(inner, outer, a_cc)
    law = LawConfig.model_validate_json(law_json).build(("curvature",))
    spec = contactlaws.registry().materials.get("graphene")
    sets = spec.parameter_sets if spec is not None else {}
    if material_set not in sets:
        raise SceneError(f"tubes.radii = 'predicted' needs the graphene material set fe.material = {material_set!r}; "
                         f"registered: {sorted(sets)}")
    values = sets[material_set]                    # walls start at their free radii where the set gives them
    r0 = [free_radius(pair.inner, values), free_radius(pair.outer, values)]
    # the registry the walls hold at the start of the path (u = 0): the harmonics along the axis at their phase
    from contactlaws.rigid import RigidTubes

    registry = {s: RigidTubes(pair, law, 1.0, s, r_inner=r0[0], r_outer=r0[1]).registry_samples()
                for s in ("inner", "outer")}
    return relaxed_radii(r0, law, values, registry=[registry])


@functools.lru_cache(maxsize=64)
def _law_a_cc_cached(law_json: str) -> float:
    try:
        law = LawConfig.model_validate_json(law_json).build(("curvature",))
    except Exception:                    # a bad law is reported where it is built (Scene.law_instance)
        return A_CC
    return float(getattr(law.parameters, "a_cc", A_CC))


def _law_a_cc(law: "LawConfig") -> float:
    """The C-C bond length [nm] of the law's parameter set (the lattice it was calibrated on); 0.1397 without one."""
    return _law_a_cc_cached(law.model_dump_json())
