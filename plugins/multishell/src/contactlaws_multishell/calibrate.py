"""Calibration of the multi-shell law from registry scans (generalizes Sec. 4.2).

At each normal gap the scan over the registry cell is projected onto the shell
functions by linear least squares::

    Psi(g_n, g_t) = c_0(g_n) + sum_k c_k(g_n) PsiT^(k)(g_t)

(``c_0`` is the registry average, since every ``PsiT^(k)`` averages to zero
over the cell). Then Eq. (e:psi1) is fitted to ``c_0`` and, per shell, the decay
law ``p0_k g0_k exp(-g_n / g0_k)`` to ``c_k`` (least squares, as the paper's
Psi_2). With one shell this is the paper's procedure with the registry average
in place of the single point where ``PsiT = 0`` (for K > 1 that point is no
longer a zero of the corrugation).

Errors are reported on the corrugation ``Psi - c_0`` (nN/nm), which is what
the tangential tractions and the pull-out forces depend on; the total energy
is dominated by ``Psi_1``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from contactlaws.calibration import CalibrationError, energy_data

from .law import MultiShellLaw, MultiShellParameters, reciprocal_shells


def shell_functions(gt: np.ndarray, count: int, a_cc: float) -> np.ndarray:
    """``PsiT^(k)(g_a, g_z)`` for k = 1..count at tangential gaps ``gt`` (N, 2) [nm] -> (N, count)."""
    l = np.array([3.0 * a_cc, math.sqrt(3.0) * a_cc])
    cols = []
    for shell in reciprocal_shells(count):
        b = 2.0 * math.pi * np.array(shell, dtype=float) / l
        cols.append(np.cos(gt @ b.T).sum(axis=-1))
    return np.stack(cols, axis=-1)


@dataclass
class MultiShellFit:
    """Fitted parameters and errors for one shell count."""

    shells: int
    parameters: MultiShellParameters
    gn: np.ndarray                 # normal gaps of the projection [nm]
    coefficients: np.ndarray       # c_0..c_K per g_n [nN/nm], shape (n_gn, K+1)
    corrugation_rms: float         # RMS of (Psi_fit - Psi_data) corrugation [nN/nm]
    corrugation_max_rel: float     # max |error| / max |corrugation| per g_n, over 0.30 <= g_n <= 0.40 nm
    projection_residual: float     # RMS residual of the per-g_n projection [nN/nm]
    source: str = ""
    sha256: str = ""
    rank_ok: bool = True
    notes: list[str] = field(default_factory=list)

    def values(self) -> dict[str, Any]:
        return self.parameters.model_dump()

    def law(self, **options: Any) -> MultiShellLaw:
        return MultiShellLaw(self.parameters, **options)

    def write_toml(self, path: str | Path, name: str, potential: str) -> Path:
        """A parameter file for ``contactlaws.load_parameter_file`` citing the scan."""
        P = self.parameters
        shells = ", ".join(f"{{ amplitude = {s.amplitude!r}, decay = {s.decay!r}"
                           + (f", amplitude2 = {s.amplitude2!r}, decay2 = {s.decay2!r}" if s.amplitude2 else "") + " }"
                           for s in P.shells)
        text = (f'law = "multishell"\nname = "{name}"\n'
                f'source = "fit of {self.shells} shells to the rigid flat-bilayer LAMMPS scan {Path(self.source).name} '
                f'({potential}; sha256 {self.sha256[:16]}), g_n {self.gn.min():.2f}-{self.gn.max():.2f} nm"\n'
                f'description = "{potential}, {self.shells} shells; corrugation RMS error '
                f'{self.corrugation_rms:.3e} nN/nm"\n\n[values]\n'
                f"p01 = {P.p01!r}\ng01 = {P.g01!r}\na_cc = {P.a_cc!r}\nshells = [{shells}]\n")
        path = Path(path)
        tmp = path.with_suffix(".tmp")
        tmp.write_text(text)
        tmp.replace(path)
        return path


def _project(gaps, energy, count, a_cc, gn_range):
    gn_all = gaps[:, 0]
    gns = np.unique(np.round(gn_all, 10))
    gns = gns[(gns >= gn_range[0]) & (gns <= gn_range[1])]
    if gns.size < 3:
        raise CalibrationError(f"need at least 3 normal gaps in gn_range={gn_range} nm, found {gns.size}")
    coeffs, resid, rank_ok = [], [], True
    for g in gns:
        sel = np.isclose(gn_all, g, rtol=0, atol=1e-9)
        A = np.concatenate([np.ones((sel.sum(), 1)), shell_functions(gaps[sel, 1:], count, a_cc)], axis=1)
        c, res, rank, _ = np.linalg.lstsq(A, energy[sel], rcond=None)
        if rank < count + 1:
            rank_ok = False
        coeffs.append(c)
        resid.append(energy[sel] - A @ c)
    return gns, np.array(coeffs), np.concatenate(resid), rank_ok


def _fit_psi1(gn, c0):
    def model(x):
        p01, g01 = np.exp(x)
        r = g01 / gn
        return p01 * g01 * (0.1 * r**10 - 0.25 * r**4)
    x = least_squares(lambda x: model(x) - c0, np.log([5.5, 0.34]), method="lm").x
    return tuple(np.exp(x))


def _fit_biexp(gn, ck, single):
    """Two exponentials ``a g exp(-x/g) + a' g' exp(-x/g')`` (for coefficients that change sign)."""
    a1, d1 = single
    d1 = float(np.clip(d1, 5e-3, 0.5))         # a degenerate single fit (decay -> 0) must not seed overflows
    weight = 1.0 / (np.abs(ck) + 1e-3 * np.abs(ck).max())

    def model(x):
        return x[0] * math.exp(x[1]) * np.exp(-gn / math.exp(x[1])) + x[2] * math.exp(x[3]) * np.exp(-gn / math.exp(x[3]))
    best = None
    for d2 in (0.5 * d1, 1.5 * d1, 3.0 * d1):
        x0 = [a1, math.log(d1), -0.1 * a1 * math.exp((gn.min()) * (1 / d2 - 1 / d1)) * d1 / d2, math.log(d2)]
        r = least_squares(lambda x: (model(x) - ck) * weight, x0, method="lm", max_nfev=4000)
        if best is None or r.cost < best.cost:
            best = r
    x = best.x
    return float(x[0]), float(math.exp(x[1])), float(x[2]), float(math.exp(x[3]))


def _fit_decay(gn, ck):
    """``a g0 exp(-g/g0)`` to ``ck``: start from a log-linear fit of the larger values."""
    good = np.abs(ck) > 1e-3 * np.abs(ck).max()
    sign = np.sign(ck[np.argmax(np.abs(ck))]) or 1.0
    if good.sum() >= 2 and np.all(np.sign(ck[good]) == sign):
        slope, icpt = np.polyfit(gn[good], np.log(np.abs(ck[good])), 1)
        g0 = -1.0 / slope if slope < 0 else 0.02
    else:
        g0, icpt = 0.02, math.log(abs(ck).max() + 1e-300)
    g0 = float(np.clip(g0, 1e-3, 0.5))
    a0 = sign * math.exp(icpt) / g0

    weight = 1.0 / (np.abs(ck) + 1e-3 * np.abs(ck).max())   # relative accuracy over the range

    def res(x):
        a, lg = x
        g = math.exp(lg)
        return (a * g * np.exp(-gn / g) - ck) * weight
    x = least_squares(res, [a0, math.log(g0)], method="lm").x
    return float(x[0]), float(math.exp(x[1]))


def fit_multishell(data: Any, shells: int, gn_range: tuple[float, float] = (0.29, 0.6),
                   a_cc: float = 0.1397, source: str | None = None, decay_law: str = "exponential",
                   psi1_range: tuple[float, float] | None = None) -> MultiShellFit:
    """Fit ``shells`` shells to energy data (a scan dataset, archive path or point list).

    ``decay_law``: ``"exponential"`` (Eq. (e:psi2) per shell), ``"biexponential"``
    (two exponentials per shell, for coefficients that change sign or are not exponential,
    e.g. the Gaussian normal dependence of the Lebedeva potential) or ``"auto"`` (two exponentials for the shells
    whose coefficient changes sign within ``gn_range``, as KC's second shell near 0.345 nm; one for the others). ``gn_range`` [nm]: the gaps of the
    corrugation fit and its errors; ``psi1_range`` [nm]: those of the registry average's Eq. (e:psi1) fit
    (default ``gn_range``; wider where the corrugation's tail is cutoff noise but the average is not, as for
    LJ inside AIREBO, cut at 3 sigma without smoothing).
    """
    if decay_law not in ("exponential", "biexponential", "auto"):
        raise CalibrationError(f"decay_law must be 'exponential', 'biexponential' or 'auto', got {decay_law!r}")
    if not isinstance(shells, int) or shells < 1:
        raise CalibrationError(f"shells must be a positive integer, got {shells!r}")
    d = energy_data(data, source)
    gns, coeffs, resid, rank_ok = _project(d.gaps, d.energy, shells, a_cc, gn_range)
    notes = []
    if not rank_ok:
        notes.append(f"the registry sample cannot separate {shells} shells (rank-deficient projection)")
    if psi1_range is None:
        p01, g01 = _fit_psi1(gns, coeffs[:, 0])
    else:
        gn1, c1, _, _ = _project(d.gaps, d.energy, 1, a_cc, psi1_range)     # the average needs no shells
        p01, g01 = _fit_psi1(gn1, c1[:, 0])
    terms = []
    for k in range(1, shells + 1):
        single = _fit_decay(gns, coeffs[:, k])
        changes_sign = bool(np.any(coeffs[:, k] > 0) and np.any(coeffs[:, k] < 0))
        if decay_law == "biexponential" or (decay_law == "auto" and changes_sign):
            terms.append(dict(zip(("amplitude", "decay", "amplitude2", "decay2"), _fit_biexp(gns, coeffs[:, k], single))))
        else:
            terms.append(dict(zip(("amplitude", "decay"), single)))
    params = MultiShellParameters(p01=p01, g01=g01, shells=terms, a_cc=a_cc)
    # corrugation errors of the fitted law on all points in range
    law = MultiShellLaw(params, below_limit="ignore")
    sel = (d.gaps[:, 0] >= gn_range[0] - 1e-12) & (d.gaps[:, 0] <= gn_range[1] + 1e-12)
    g = d.gaps[sel]
    fit = law.evaluate(g, 0).energy
    mean_fit = law.psi1(g[:, 0])[0]
    key = np.round(g[:, 0], 10)
    err, rel = [], []
    for gv in np.unique(key):
        m = key == gv
        data_corr = d.energy[sel][m] - d.energy[sel][m].mean()
        fit_corr = fit[m] - mean_fit[m]
        e = fit_corr - data_corr
        err.append(e)
        if 0.30 - 1e-9 <= gv <= 0.40 + 1e-9:  # where the corrugation matters (0.29 nm is the limit)
            rel.append(np.abs(e).max() / max(np.abs(data_corr).max(), 1e-300))
    err = np.concatenate(err)
    return MultiShellFit(shells, params, gns, coeffs, float(np.sqrt(np.mean(err**2))), float(max(rel, default=np.nan)),
                         float(np.sqrt(np.mean(resid**2))), d.source, d.sha256, rank_ok, notes)


def shell_study(data: Any, max_shells: int = 6, **kwargs: Any) -> list[MultiShellFit]:
    """Fits with 1..max_shells shells (the fit error per shell count)."""
    return [fit_multishell(data, k, **kwargs) for k in range(1, max_shells + 1)]
