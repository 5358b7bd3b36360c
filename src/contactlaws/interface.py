"""The contact-law interface that every registered law implements.

A law maps the gap ``g = (g_n, g_a, g_z)`` [nm] (normal gap; tangential gaps
along the armchair and zigzag directions of the neighbouring lattice,
``g_a = g_z = 0`` is AA stacking) to

* the energy per reference area ``Psi`` [nN/nm],
* the traction ``t = -dPsi/dg`` [nN/nm^2],
* the tangent ``dt/dg`` [nN/nm^3] (symmetric 3x3),

vectorized over any batch shape. The caller chooses what it needs with
``order`` (0: energy, 1: + traction, 2: + tangent); nothing more is computed.

Some laws need per-point data besides the gap (e.g. the curvature correction
of Eq. (e:Psic) needs the mean and Gaussian curvature and the reference gap);
they list them in :attr:`ContactLaw.required_fields` and receive them as
keyword arrays broadcastable to the batch shape. The known field names and
their units are in :data:`FIELDS`.
"""
from __future__ import annotations

import math
import warnings
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import BaseModel

#: Conservative-range limit of the paper's law (Sec. model_limit) [nm].
CONSERVATIVE_GAP_MIN = 0.29

#: Per-point fields a law may require: name -> (units, description, sample range).
FIELDS: dict[str, tuple[str, str, tuple[float, float]]] = {
    "mean_curvature": ("1/nm", "mean curvature H_0 of the slave surface, signed w.r.t. the "
                       "direction towards the neighbouring sheet (Eq. (e:dA0))", (-0.6, 0.4)),
    "gaussian_curvature": ("1/nm^2", "Gaussian curvature kappa_0 of the slave surface", (-0.05, 0.1)),
    "reference_gap": ("nm", "initial (reference) normal gap G_n", (0.3, 0.36)),
    "stretch_a": ("1", "stretch lambda_a of the neighbouring lattice along armchair (Remark r:strain)",
                  (0.98, 1.02)),
    "stretch_z": ("1", "stretch lambda_z of the neighbouring lattice along zigzag (Remark r:strain)",
                  (0.98, 1.02)),
}

#: Fields with a physical domain (open lower bound): a value outside is an input error (GapError).
FIELD_DOMAINS: dict[str, float] = {"reference_gap": 0.0, "stretch_a": 0.0, "stretch_z": 0.0}

BelowLimit = Literal["warn", "error", "ignore"]


class TangentialRangeWarning(UserWarning):
    """Tangential gaps beyond a law's documented ``tangential_range``: outside what it was verified on."""


class GapError(ValueError):
    """The gap argument is outside the domain of the law (non-positive, NaN, inf, bad shape)."""


class ConservativeRangeWarning(UserWarning):
    """A normal gap is below the limit where the law is conservative (Sec. model_limit)."""


class LawOutputError(ArithmeticError):
    """A law returned a non-finite energy, traction or tangent, or arrays of the wrong shape (a defect of
    the law or of its parameters at these gaps; the solvers treat it like a failed evaluation)."""


class OrderError(AttributeError):
    """A derivative that was not requested was accessed."""


@dataclass(frozen=True, slots=True)
class LawEvaluation:
    """Result of :meth:`ContactLaw.evaluate`.

    ``energy`` [nN/nm] has the batch shape ``(...)``, ``traction`` [nN/nm^2]
    ``(..., 3)`` and ``tangent`` [nN/nm^3] ``(..., 3, 3)``; components are
    ordered ``(n, a, z)``. Accessing a derivative beyond ``order`` raises
    :class:`OrderError`.
    """

    order: int
    _energy: np.ndarray
    _traction: np.ndarray | None = None
    _tangent: np.ndarray | None = None

    @property
    def energy(self) -> np.ndarray:
        return self._energy

    @property
    def traction(self) -> np.ndarray:
        if self._traction is None:
            raise OrderError("traction was not computed: evaluate(..., order=1 or 2)")
        return self._traction

    @property
    def tangent(self) -> np.ndarray:
        if self._tangent is None:
            raise OrderError("tangent was not computed: evaluate(..., order=2)")
        return self._tangent

    def scaled(self, factor: np.ndarray | float) -> "LawEvaluation":
        """All quantities multiplied by a per-point factor (batch shape)."""
        f = np.asarray(factor, dtype=float)
        return LawEvaluation(
            self.order,
            self._energy * f,
            None if self._traction is None else self._traction * f[..., None],
            None if self._tangent is None else self._tangent * f[..., None, None],
        )


def as_gap(gap: Any) -> np.ndarray:
    """Convert to a float64 array of shape ``(..., 3)`` or raise :class:`GapError`."""
    try:
        g = np.asarray(gap, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise GapError(f"gap must be a numeric array of shape (..., 3) in nm: {exc}") from None
    if g.ndim == 0 or g.shape[-1] != 3:
        raise GapError(f"gap must have shape (..., 3) with components (g_n, g_a, g_z) in nm, got shape {g.shape}")
    return g


class ContactLaw(ABC):
    """Base class of every contact law.

    Subclasses implement :meth:`_evaluate` on validated input. The framework
    sets :attr:`name`, :attr:`parameter_set` and :attr:`plugin` when a law is
    built through :func:`contactlaws.get_law`.

    Attributes
    ----------
    parameters
        The validated parameter model (pydantic), units in its field metadata.
    required_fields
        Names of per-point fields (see :data:`FIELDS`) ``evaluate`` needs.
    lattice_periods
        ``(l_a, l_z)`` [nm] of the neighbouring lattice if the law is periodic
        in ``(g_a, g_z)``; a law that declares periods must depend on the
        tangential gaps only through ``g_a / l_a`` and ``g_z / l_z`` (this is
        what the strain-adjusted variant relies on).
    symmetry
        ``"hexagonal"`` if the energy has the symmetries of the graphene
        bilayer registry (checked by the verification kit), else ``"none"``.
    gap_range
        ``(min, max)`` [nm] of normal gaps over which the law is documented to
        give finite values (the verification kit checks the whole range).
    conservative_gap_min
        Below this normal gap [nm] the law is not conservative; evaluation
        then warns (or raises, see ``below_limit``).
    """

    name: str = "unnamed"
    description: ClassVar[str] = ""
    required_fields: tuple[str, ...] = ()
    lattice_periods: tuple[float, float] | None = None
    symmetry: str = "none"
    gap_range: tuple[float, float] = (0.2, 100.0)
    tangential_range: float = 1.0e4
    conservative_gap_min: float | None = CONSERVATIVE_GAP_MIN

    def __init__(self, parameters: BaseModel, *, below_limit: BelowLimit = "warn") -> None:
        if below_limit not in ("warn", "error", "ignore"):
            raise ValueError(f"below_limit must be 'warn', 'error' or 'ignore', got {below_limit!r}")
        self.parameters = parameters
        self.below_limit: BelowLimit = below_limit
        self.parameter_set: str | None = None
        self.plugin: str | None = None
        self.variants: tuple[str, ...] = ()

    # -- public API -------------------------------------------------------
    def evaluate(self, gap: Any, order: int = 2, **fields: Any) -> LawEvaluation:
        """Energy [nN/nm], traction [nN/nm^2] and tangent [nN/nm^3] at ``gap`` [nm].

        ``order`` 0, 1 or 2 selects how many derivatives are computed.
        ``fields`` are the per-point arrays named in :attr:`required_fields`.
        """
        if order not in (0, 1, 2):
            raise ValueError(f"order must be 0 (energy), 1 (+traction) or 2 (+tangent), got {order!r}")
        g = as_gap(gap)
        self._check_gap(g)
        missing = [f for f in self.required_fields if f not in fields]
        if missing:
            raise TypeError(f"law {self.name!r} needs per-point field(s) {missing} "
                            f"(see contactlaws.FIELDS for units)")
        unused = sorted(f for f in fields if f not in self.required_fields)
        if unused:
            raise TypeError(f"law {self.name!r} does not use per-point field(s) {unused} (a typo?); it uses "
                            f"{list(self.required_fields) or 'none'}")
        batch = g.shape[:-1]
        arrays = {}
        for key in self.required_fields:
            try:
                arrays[key] = np.broadcast_to(np.asarray(fields[key], dtype=np.float64), batch)
            except ValueError:
                raise GapError(f"field {key!r} with shape {np.shape(fields[key])} does not broadcast "
                               f"to the gap batch shape {batch}") from None
            if not np.all(np.isfinite(arrays[key])):
                raise GapError(f"field {key!r} contains NaN or inf")
            low = FIELD_DOMAINS.get(key)
            if low is not None and np.any(arrays[key] <= low):
                raise GapError(f"field {key!r} must be > {low:g} {FIELDS.get(key, ('',))[0]}, got min "
                               f"{float(arrays[key].min()):.6g}")
        return self._checked(self._evaluate(g, order, arrays), g, order)

    def _checked(self, ev: "LawEvaluation", g: np.ndarray, order: int) -> "LawEvaluation":
        """The law's output checked once for every law: a non-finite energy, traction or tangent raises
        :class:`LawOutputError` naming the gap (shapes and types are checked when the law is built,
        :meth:`contactlaws.registry.Registry.build`)."""
        if not isinstance(ev, LawEvaluation):
            return ev
        batch = len(g.shape) - 1
        for what, arr in (("energy", ev._energy), ("traction", ev._traction), ("tangent", ev._tangent)):
            if arr is None:
                continue
            arr = np.asarray(arr)
            if arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
                bad = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0][:batch])
                raise LawOutputError(f"law {self.name!r} returned a non-finite {what} at gap "
                                     f"{g[bad].tolist() if len(bad) == batch else g.tolist()} nm (point {bad})")
        return ev

    def fourier_modes(self, gn: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """Optional: the law as a Fourier series in the tangential gaps.

        Returns ``(mean, amplitudes, wavevectors)`` with
        ``Psi(g_n, g_a, g_z) = mean + sum_k amplitudes[..., k] cos(wavevectors[k] . (g_a, g_z))``
        (``mean`` [nN/nm] shape ``(...)``, ``amplitudes`` [nN/nm] ``(..., K)``,
        ``wavevectors`` [1/nm] ``(K, 2)``), or ``None`` if the law has no such
        form. Laws that provide it get closed-form rigid-tube results
        (:mod:`contactlaws.analytical`). Variants that rescale the energy
        per point (curvature) are applied by the caller.
        """
        return None

    def energy(self, gap: Any, **fields: Any) -> np.ndarray:
        """Shortcut for ``evaluate(gap, 0).energy`` [nN/nm]."""
        return self.evaluate(gap, 0, **fields).energy

    def provenance(self) -> dict[str, Any]:
        """Attributes that identify this law in a result archive."""
        import json

        return {
            "law": self.name,
            "law_plugin": self.plugin or "",
            "parameter_set": self.parameter_set or "custom",
            "parameters": json.dumps(self.parameters.model_dump(mode="json"), sort_keys=True),
            "parameter_units": json.dumps(parameter_units(type(self.parameters)), sort_keys=True),
            "variants": ",".join(self.variants),
        }

    def __repr__(self) -> str:
        var = f", variants={list(self.variants)}" if self.variants else ""
        return f"<{type(self).__name__} {self.name!r} parameters={self.parameter_set or 'custom'}{var}>"

    # -- to implement -----------------------------------------------------
    @abstractmethod
    def _evaluate(self, gap: np.ndarray, order: int, fields: dict[str, np.ndarray]) -> LawEvaluation:
        """Evaluate on a validated float64 gap array of shape (..., 3)."""

    # -- helpers ----------------------------------------------------------
    def _check_gap(self, g: np.ndarray) -> None:
        if not np.all(np.isfinite(g)):
            bad = np.argwhere(~np.isfinite(g))[0]
            raise GapError(f"gap contains NaN or inf (first at index {tuple(int(i) for i in bad)})")
        gn = g[..., 0]
        gt = float(np.abs(g[..., 1:]).max()) if g.size else 0.0
        if gt > self.tangential_range:
            warnings.warn(f"tangential gap up to {gt:.4g} nm is beyond the {self.tangential_range:g} nm that law "
                          f"{self.name!r} documents and was verified on", TangentialRangeWarning, stacklevel=3)
        if np.any(gn <= 0.0):
            raise GapError(f"normal gap g_n must be > 0 nm, got min {gn.min():.6g} nm "
                           "(interpenetrating sheets are outside every law's domain)")
        limit = self.conservative_gap_min
        if limit is not None and self.below_limit != "ignore" and np.any(gn < limit):
            msg = (f"normal gap down to {gn.min():.4g} nm is below {limit} nm, where sliding "
                   f"is dissipative and law {self.name!r} is not conservative (paper Sec. model_limit)")
            if self.below_limit == "error":
                raise GapError(msg)
            warnings.warn(msg, ConservativeRangeWarning, stacklevel=3)


def parameter_units(model: type[BaseModel]) -> dict[str, str]:
    """Units of the fields of a parameter model (from ``json_schema_extra``)."""
    out = {}
    for name, field in model.model_fields.items():
        extra = field.json_schema_extra or {}
        if isinstance(extra, dict) and "units" in extra:
            out[name] = str(extra["units"])
    return out


def reduce_periodic(x: np.ndarray, period: float | np.ndarray) -> np.ndarray:
    """Phase ``2 pi x / period`` with ``x`` reduced exactly modulo ``period``.

    ``np.fmod`` is exact in floating point, so the phase keeps full accuracy
    for tangential gaps of any size (e.g. 1e4 nm).
    """
    return (2.0 * math.pi) * (np.fmod(x, period) / period)
