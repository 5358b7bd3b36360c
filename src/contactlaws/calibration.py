"""Calibration of registered contact laws against energy data (Sec. 4.2 of the paper).

Data: an xarray Dataset with ``energy`` [nN/nm] on dims ``(g_n, g_a, g_z)`` [nm]
(e.g. :func:`cntatomistic.scans.flat_scan` or an archive read with
:func:`contactlaws.archive.read`), or a flat list: a Dataset with ``energy`` on one
dim and ``g_n, g_a, g_z`` coordinates on it, or a mapping / array with those columns.

* :func:`fit_law` -- generic: least squares (``scipy.optimize.least_squares``) of
  the chosen fields of any registered law's parameter model to all points in a
  normal-gap range; the other fields stay at a base set's values.
* :func:`calibrate_mgs2024` -- the paper's two-stage procedure (Sec. 4.2):
  ``Psi_1`` (Eq. (e:psi1)) from the data at the registry point where ``PsiT = 0``
  (Eq. (e:Psit); ``g_a = 3 a_cc/8``, ``g_z = sqrt(3) a_cc/4``), then ``Psi_2``
  (Eq. (e:psi2)) from ``(Psi_flat - Psi_1) / PsiT`` averaged over the registry grid
  at each ``g_n`` (Eq. (e:Psif)).
* :func:`fit_range_sensitivity` -- the fitted values over several fit ranges.

Both return a :class:`CalibrationResult`: fitted values, fit errors (absolute and
relative, as Fig. 5: ``e_abs = |Psi^data - Psi|``, ``e_rel = e_abs/|Psi|``), the fit
range, and the dataset it came from; ``register(name)`` makes the set usable at once
through :func:`contactlaws.get_law`, ``write_toml(path, name)`` writes a parameter file.
"""
from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
from scipy.optimize import least_squares

from . import archive
from .calibration_data import CalibrationError, EnergyData, _check_range, energy_data  # noqa: F401
from .calibration_data import STACKINGS, stacking_summary  # noqa: F401
from .parameters import validate_parameters


# -- results --------------------------------------------------------------------
@dataclass
class StageResult:
    """One least-squares fit: fitted ``values`` of ``fields``, the fit range [nm] and the errors.

    ``errors`` is a Dataset on the fitted points with ``data``, ``model``,
    ``abs_error = |data - model|`` and ``rel_error = abs_error / |model|`` (Fig. 5).
    ``std`` are linearized standard errors of the fitted values (from the Jacobian).
    """

    name: str
    fields: tuple[str, ...]
    values: dict[str, float]
    fit_range: tuple[float, float]
    n_points: int
    errors: xr.Dataset
    std: dict[str, float]
    cost: float
    message: str

    def summary(self) -> dict[str, Any]:
        e = self.errors
        return {"stage": self.name, "fields": list(self.fields), "values": self.values, "std": self.std,
                "fit_range_nm": list(self.fit_range), "n_points": self.n_points,
                "max_abs_error": float(e.abs_error.max()), "rms_abs_error": float(np.sqrt((e.abs_error**2).mean())),
                "max_rel_error": float(e.rel_error.max()), "optimizer": self.message}


@dataclass
class CalibrationResult:
    """Fitted parameter set of law ``law`` (full model ``values``) with its provenance."""

    law: str
    values: dict[str, float]
    fitted_fields: tuple[str, ...]
    stages: list[StageResult]
    data_source: str
    data_sha256: str
    method: str
    overall_errors: xr.Dataset | None = None
    notes: dict[str, Any] = field(default_factory=dict)

    @property
    def source(self) -> str:
        return (f"contactlaws.calibration ({self.method}) of {self.data_source} "
                f"[sha256 {self.data_sha256}]")

    def parameters(self):
        """The validated parameter model."""
        from . import registry

        spec = registry().law_spec(self.law)
        return validate_parameters(spec.parameter_model, self.values, where=f"calibrated {self.law!r}")

    def law_instance(self, **options: Any):
        from . import get_law

        return get_law(self.law, parameters=dict(self.values), **options)

    def register(self, name: str, description: str = "") -> None:
        """Register as parameter set ``name`` of :attr:`law` (usable at once with ``get_law``)."""
        from . import register_parameter_set

        register_parameter_set(self.law, name, self.values, source=self.source,
                               description=description or f"fit ({self.method}) to {self.data_source}")

    def to_dict(self) -> dict[str, Any]:
        return {"law": self.law, "values": self.values, "fitted_fields": list(self.fitted_fields),
                "method": self.method, "data_source": self.data_source, "data_sha256": self.data_sha256,
                "stages": [s.summary() for s in self.stages], "notes": self.notes}

    def write_toml(self, path: str | os.PathLike[str], name: str, description: str = "") -> Path:
        """Write a parameter file readable by :func:`contactlaws.load_parameter_file` (atomically)."""
        path = Path(path)
        lines = [f"law = {json.dumps(self.law)}", f"name = {json.dumps(name)}",
                 f"source = {json.dumps(self.source)}",
                 f"description = {json.dumps(description or 'fit ' + self.method)}", "", "[values]"]
        lines += [f"{k} = {float(v)!r}" for k, v in self.values.items()]
        lines += ["", "[calibration]"] + [f"{json.dumps(s.name)} = {json.dumps(json.dumps(s.summary()))}"
                                          for s in self.stages]
        fd, tmp = tempfile.mkstemp(prefix=path.name + ".", dir=path.parent if str(path.parent) else ".")
        with os.fdopen(fd, "w") as fh:
            fh.write("\n".join(lines) + "\n")
        os.replace(tmp, path)
        return path


# -- generic least squares --------------------------------------------------------
def _positive(model: type, name: str) -> bool:
    for meta in model.model_fields[name].metadata:
        if getattr(meta, "gt", None) is not None and meta.gt >= 0:
            return True
    return False


def _lsq(residual, names: Sequence[str], x0: Mapping[str, float], positive: Mapping[str, bool]):
    """Least squares in log space for positive fields (scale-free), linear otherwise."""
    def to_x(v):
        return np.array([math.log(v[n]) if positive[n] else v[n] for n in names])

    def to_v(x):
        return {n: (math.exp(xi) if positive[n] else float(xi)) for n, xi in zip(names, x)}

    for n in names:
        if positive[n] and not x0[n] > 0:
            raise CalibrationError(f"initial value of positive field {n!r} must be > 0, got {x0[n]!r}")
    sol = least_squares(lambda x: residual(to_v(x)), to_x(x0), method="lm", xtol=1e-14, ftol=1e-14, gtol=1e-14,
                        max_nfev=20000)
    vals = to_v(sol.x)
    std = {n: float("nan") for n in names}
    try:
        J = sol.jac
        dof = max(sol.fun.size - len(names), 1)
        s2 = 2.0 * sol.cost / dof
        cov = np.linalg.pinv(J.T @ J) * s2
        for i, n in enumerate(names):
            sd = math.sqrt(max(cov[i, i], 0.0))
            std[n] = sd * vals[n] if positive[n] else sd
    except np.linalg.LinAlgError:  # pragma: no cover
        pass
    return vals, std, sol


def _errors_ds(coords: dict[str, np.ndarray], data: np.ndarray, model: np.ndarray, what: str) -> xr.Dataset:
    absolute = np.abs(data - model)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = absolute / np.abs(model)
    dims = tuple(coords)
    attrs = lambda u, ln: {"units": u, "long_name": ln}  # noqa: E731
    cds = {k: (k, v, attrs("nm", {"g_n": "normal gap", "g_a": "tangential gap along the armchair direction",
                                  "g_z": "tangential gap along the zigzag direction", "point": "data point"}.get(k, k)))
           for k, v in coords.items()}
    return xr.Dataset({"data": (dims, data, attrs("nN/nm", f"{what} from the data")),
                       "model": (dims, model, attrs("nN/nm", f"{what} of the fitted law")),
                       "abs_error": (dims, absolute, attrs("nN/nm", f"absolute error |data - model| of {what}")),
                       "rel_error": (dims, rel, attrs("1", f"relative error |data - model|/|model| of {what}"))},
                      coords=cds)


def _base_values(law: str, base: Any) -> tuple[type, dict[str, float]]:
    from . import registry

    spec = registry().law_spec(law)
    if base is None:
        base = spec.default_parameter_set
    if isinstance(base, str):
        values = dict(registry().parameter_set(law, base).values)
    elif base is None:
        values = {}
    else:
        values = dict(base.model_dump() if hasattr(base, "model_dump") else base)
    return spec, values


def fit_law(law: str, data: Any, fields: Iterable[str] | None = None, initial: Mapping[str, float] | None = None,
            base: Any = None, gn_range: Sequence[float] | None = None, relative: bool = False,
            source: str | None = None, starts: str | Sequence[Mapping[str, float]] | None = None) -> CalibrationResult:
    """Fit ``fields`` of law ``law``'s parameter model to all data points with ``g_n`` in ``gn_range`` [nm].

    Generic path for any registered law: the residual is ``Psi_law(g) - Psi_data`` [nN/nm]
    (divided by ``|Psi_data|`` if ``relative``) on the points; fields not fitted keep the
    values of ``base`` (a set name, mapping or model; default: the law's default set), and
    ``initial`` overrides the starting values. Positive-constrained fields are fitted in
    log space. The optimizer is local: ``starts`` adds starting points (mappings, or
    ``"registered"`` for every registered set of the law) and the lowest cost wins.
    """
    d = energy_data(data, source)
    spec, values = _base_values(law, base)
    model_cls = spec.parameter_model
    names = tuple(fields) if fields is not None else tuple(model_cls.model_fields)
    unknown = [n for n in names if n not in model_cls.model_fields]
    if unknown:
        raise CalibrationError(f"fields {unknown} are not in the parameter model of {law!r} "
                               f"(fields: {list(model_cls.model_fields)})")
    if not names:
        raise CalibrationError("fields must name at least one parameter to fit")
    x0 = dict(values)
    x0.update(initial or {})
    missing = [n for n in model_cls.model_fields if n not in x0 and model_cls.model_fields[n].is_required()]
    if missing:
        raise CalibrationError(f"no starting value for field(s) {missing} of {law!r}: pass initial= or base=")
    lo, hi = _check_range("gn_range", gn_range, d.gaps[:, 0])
    sel = (d.gaps[:, 0] >= lo) & (d.gaps[:, 0] <= hi)
    if sel.sum() < len(names):
        raise CalibrationError(f"only {int(sel.sum())} points with g_n in [{lo}, {hi}] nm for {len(names)} fields")
    g, e = d.gaps[sel], d.energy[sel]
    scale = np.abs(e) if relative else np.ones_like(e)
    if relative and np.any(scale == 0):
        raise CalibrationError("relative=True needs non-zero data energies")

    def build(v):
        full = dict(x0)
        full.update(v)
        return spec.factory(model_cls.model_validate(full), below_limit="ignore")

    def residual(v):
        return (build(v).evaluate(g, order=0).energy - e) / scale

    positive = {n: _positive(model_cls, n) for n in names}
    start_list = [{n: x0[n] for n in names}]
    if starts == "registered":
        from . import registry

        start_list += [{n: ps.values.get(n, x0[n]) for n in names}
                       for (l, _), ps in sorted(registry().parameter_sets.items()) if l == law]
    elif starts is not None:
        start_list += [{n: dict(st).get(n, x0[n]) for n in names} for st in starts]
    best = None
    for st in start_list:
        try:
            out = _lsq(residual, names, st, positive)
        except (ValueError, FloatingPointError, OverflowError):
            continue
        if best is None or out[2].cost < best[2].cost:
            best = out
    if best is None:
        raise CalibrationError(f"least squares failed from every starting point {start_list}")
    vals, std, sol = best
    full = dict(x0)
    full.update(vals)
    fitted_law = build(vals)
    err = _errors_ds({"point": np.arange(g.shape[0])}, e, fitted_law.evaluate(g, order=0).energy, "Psi")
    for k, c in zip(("g_n", "g_a", "g_z"), g.T):
        err = err.assign_coords({k: ("point", c, {"units": "nm", "long_name": k})})
    stage = StageResult("all", names, vals, (lo, hi), int(g.shape[0]), err, std, float(sol.cost), sol.message)
    return CalibrationResult(law, {k: float(v) for k, v in full.items()}, names, [stage], d.source, d.sha256,
                             method="generic least squares on Psi", overall_errors=err)


# -- the paper's two-stage procedure ------------------------------------------------
def psit(g_a: np.ndarray, g_z: np.ndarray, a_cc: float) -> np.ndarray:
    """``PsiT`` of Eq. (e:Psit) with ``l_a = 3 a_cc``, ``l_z = sqrt(3) a_cc`` [lengths nm]."""
    l_a, l_z = 3.0 * a_cc, math.sqrt(3.0) * a_cc
    return np.cos(4 * np.pi * g_a / l_a) + 2.0 * np.cos(2 * np.pi * g_a / l_a) * np.cos(2 * np.pi * g_z / l_z)


def calibrate_mgs2024(data: Any, psi1_range: Sequence[float] | None = (0.29, 1.0),
                      psi2_range: Sequence[float] | None = (0.29, 0.45), psit_min: float = 0.5,
                      psi1_reference: str = "data", psi2_residual: str = "absolute", a_cc: float | None = None,
                      base: Any = "LJ", source: str | None = None, tol: float = 1e-6) -> CalibrationResult:
    """Two-stage calibration of ``mgs2024`` (Sec. 4.2).

    Stage 1: fit ``p01, g01`` of Eq. (e:psi1) to ``Psi_flat`` at the registry point
    where ``PsiT = 0`` (``g_a = 3 a_cc/8``, ``g_z = sqrt(3) a_cc/4``, or any grid point with
    ``|PsiT| < tol``), ``g_n`` in ``psi1_range`` [nm].
    Stage 2: at each ``g_n`` in ``psi2_range``, ``Psi_2 = mean over registry points with
    |PsiT| >= psit_min of (Psi_flat - Psi_1) / PsiT`` (Eq. (e:Psif)); ``Psi_1`` is the
    data at the PsiT = 0 point (``psi1_reference="data"``, removes the Psi_1 fit error,
    which is larger than the LJ corrugation) or the stage-1 fit (``"fit"``). Then fit
    ``p02, g02`` of Eq. (e:psi2), residuals ``"absolute"`` [nN/nm] or ``"log"``
    (``ln Psi_2``; weights all g_n alike).
    The data must be on a ``(g_n, g_a, g_z)`` grid. ``a_cc`` [nm] defaults to ``base``'s.
    """

    d = energy_data(data, source)
    if d.grid is None:
        raise CalibrationError("calibrate_mgs2024 needs data on a (g_n, g_a, g_z) grid; use fit_law for point lists")
    if psi1_reference not in ("data", "fit"):
        raise CalibrationError(f"psi1_reference must be 'data' or 'fit', got {psi1_reference!r}")
    if psi2_residual not in ("absolute", "log"):
        raise CalibrationError(f"psi2_residual must be 'absolute' or 'log', got {psi2_residual!r}")
    if not (0.0 < psit_min <= 3.0):
        raise CalibrationError(f"psit_min must be in (0, 3] (|PsiT| ranges over [0, 3]), got {psit_min!r}")
    spec, values = _base_values("mgs2024", base)
    if a_cc is not None:
        values["a_cc"] = float(a_cc)
    a = float(values.get("a_cc", 0.1397))
    grid = d.grid
    gn, ga, gz = grid.g_n.values, grid.g_a.values, grid.g_z.values
    T = psit(ga[:, None], gz[None, :], a)
    zero = np.argwhere(np.abs(T) < tol)
    if zero.size == 0:
        raise CalibrationError(f"the registry grid has no point with PsiT = 0 (e.g. g_a = 3 a_cc/8 = {3 * a / 8:.6g} nm, "
                               f"g_z = sqrt(3) a_cc/4 = {math.sqrt(3) * a / 4:.6g} nm); min |PsiT| = {np.abs(T).min():.3g}")
    j0, k0 = zero[0]
    E = grid.values
    psi1_data = E[:, j0, k0]

    # stage 1
    lo1, hi1 = _check_range("psi1_range", psi1_range, gn)
    s1 = (gn >= lo1) & (gn <= hi1)
    if s1.sum() < 3:
        raise CalibrationError(f"psi1_range ({lo1}, {hi1}) nm holds {int(s1.sum())} g_n values; need >= 3")
    law0 = spec.factory(spec.parameter_model.model_validate(values), below_limit="ignore")

    def psi1_model(v, x):
        r = v["g01"] / x
        return v["p01"] * v["g01"] * (0.1 * r**10 - 0.25 * r**4)

    x1, y1 = gn[s1], psi1_data[s1]
    pos = {"p01": True, "g01": True, "p02": True, "g02": True}
    start1 = {"p01": values.get("p01", 5.0), "g01": float(x1[np.argmin(y1)])}
    v1, std1, sol1 = _lsq(lambda v: psi1_model(v, x1) - y1, ("p01", "g01"), start1, pos)
    err1 = _errors_ds({"g_n": x1}, y1, psi1_model(v1, x1), "Psi_1")
    st1 = StageResult("psi1", ("p01", "g01"), v1, (lo1, hi1), int(s1.sum()), err1, std1, float(sol1.cost), sol1.message)

    # stage 2
    lo2, hi2 = _check_range("psi2_range", psi2_range, gn)
    s2 = (gn >= lo2) & (gn <= hi2)
    if s2.sum() < 2:
        raise CalibrationError(f"psi2_range ({lo2}, {hi2}) nm holds {int(s2.sum())} g_n values; need >= 2")
    use = np.abs(T) >= psit_min
    if not use.any():
        raise CalibrationError(f"no registry point has |PsiT| >= psit_min = {psit_min}")
    ref = psi1_data if psi1_reference == "data" else psi1_model(v1, gn)
    ratios = (E - ref[:, None, None]) / np.where(use, T, np.nan)[None]
    psi2_all = np.nanmean(ratios, axis=(1, 2))
    psi2_spread = np.nanstd(ratios, axis=(1, 2))
    x2, y2 = gn[s2], psi2_all[s2]
    if psi2_residual == "log" and np.any(y2 <= 0):
        raise CalibrationError("psi2_residual='log' needs Psi_2 > 0 at every g_n of psi2_range; "
                               f"min is {y2.min():.3g} nN/nm (narrow psi2_range)")

    def psi2_model(v, x):
        return v["p02"] * v["g02"] * np.exp(-x / v["g02"])

    i_best = int(np.argmax(y2 > 0)) if np.any(y2 > 0) else 0
    start2 = {"p02": values.get("p02", 1e5), "g02": values.get("g02", 0.03)}
    if psi2_residual == "absolute":
        res2 = lambda v: psi2_model(v, x2) - y2  # noqa: E731
        # a log-space pre-fit gives a robust start for the absolute fit
        good = y2 > 0
        if good.sum() >= 2:
            slope, icpt = np.polyfit(x2[good], np.log(y2[good]), 1)
            if slope < 0:
                g02 = -1.0 / slope
                start2 = {"p02": math.exp(icpt) / g02, "g02": g02}
    else:
        res2 = lambda v: np.log(psi2_model(v, x2)) - np.log(y2)  # noqa: E731
    del i_best
    v2, std2, sol2 = _lsq(res2, ("p02", "g02"), start2, pos)
    err2 = _errors_ds({"g_n": x2}, y2, psi2_model(v2, x2), "Psi_2")
    err2["spread"] = ("g_n", psi2_spread[s2], {"units": "nN/nm",
                                               "long_name": "std of (Psi_flat - Psi_1)/PsiT over the registry points"})
    st2 = StageResult("psi2", ("p02", "g02"), v2, (lo2, hi2), int(s2.sum()), err2, std2, float(sol2.cost), sol2.message)

    full = dict(values)
    full.update(v1)
    full.update(v2)
    fitted = spec.factory(spec.parameter_model.model_validate(full), below_limit="ignore")
    G = np.stack(np.meshgrid(gn, ga, gz, indexing="ij"), axis=-1)
    overall = _errors_ds({"g_n": gn, "g_a": ga, "g_z": gz}, E, fitted.evaluate(G, order=0).energy, "Psi_flat")
    del law0
    notes = {"psit_zero_point_nm": [float(ga[j0]), float(gz[k0])], "psit_min": psit_min,
             "psi1_reference": psi1_reference, "psi2_residual": psi2_residual,
             "registry_points_used": int(use.sum()), "registry_points": int(use.size)}
    return CalibrationResult("mgs2024", {k: float(v) for k, v in full.items()}, ("p01", "g01", "p02", "g02"),
                             [st1, st2], d.source, d.sha256, method="two-stage Sec. 4.2 (psi1 at PsiT=0, psi2 averaged)",
                             overall_errors=overall, notes=notes)


def fit_range_sensitivity(data: Any, psi1_ranges: Sequence[Sequence[float]] = ((0.29, 1.0), (0.30, 1.0), (0.31, 0.8),
                                                                            (0.29, 1.5)),
                          psi2_ranges: Sequence[Sequence[float]] = ((0.29, 0.45), (0.30, 0.40), (0.31, 0.5),
                                                                    (0.33, 0.45)),
                          **options: Any) -> xr.Dataset:
    """Fitted ``p01, g01`` per ``psi1_range`` and ``p02, g02`` per ``psi2_range`` [nm]
    (each stage is independent of the other's range when ``psi1_reference="data"``)."""
    d = energy_data(data, options.pop("source", None))
    r1 = [calibrate_mgs2024(d, psi1_range=r, psi2_range=psi2_ranges[0], **options) for r in psi1_ranges]
    r2 = [calibrate_mgs2024(d, psi1_range=psi1_ranges[0], psi2_range=r, **options) for r in psi2_ranges]
    att = lambda u, ln: {"units": u, "long_name": ln}  # noqa: E731
    ds = xr.Dataset(
        {"p01": ("psi1_case", [r.values["p01"] for r in r1], att("nN/nm^2", "fitted p01")),
         "g01": ("psi1_case", [r.values["g01"] for r in r1], att("nm", "fitted g01")),
         "p02": ("psi2_case", [r.values["p02"] for r in r2], att("nN/nm^2", "fitted p02")),
         "g02": ("psi2_case", [r.values["g02"] for r in r2], att("nm", "fitted g02")),
         "psi1_max_abs_error": ("psi1_case", [float(r.stages[0].errors.abs_error.max()) for r in r1],
                                att("nN/nm", "max |Psi_1 data - fit| in the range"))},
        coords={"psi1_case": ("psi1_case", np.arange(len(r1)), att("1", "Psi_1 fit range index")),
                "psi2_case": ("psi2_case", np.arange(len(r2)), att("1", "Psi_2 fit range index")),
                "psi1_range": (("psi1_case", "bound"), np.asarray(psi1_ranges, float), att("nm", "Psi_1 fit range")),
                "psi2_range": (("psi2_case", "bound"), np.asarray(psi2_ranges, float), att("nm", "Psi_2 fit range"))})
    ds.attrs.update(archive.provenance(fidelity="calibration", data_source=d.source, data_sha256=d.sha256))
    return ds
