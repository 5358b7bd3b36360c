"""The numerical checks of the verification kit (:mod:`contactlaws.verification` describes each), their
tolerances, and the sampling of gaps and per-point fields they run on."""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from .interface import FIELDS, ConservativeRangeWarning, ContactLaw, LawEvaluation

#: Finite-difference steps [nm] (see module docstring).
FD_STEP_NORMAL = 1.0e-4
FD_STEP_TANGENTIAL = 1.0e-4
#: Default tolerances (relative, dimensionless).
RTOL_FD = 1.0e-6
RTOL_SYMMETRY = 1.0e-10
RTOL_TANGENT_SYMMETRY = 1.0e-12
RTOL_IDENTICAL = 1.0e-13
DECAY_RATIO = 1.0e-6


@dataclass(frozen=True)
class CheckResult:
    """One check: ``error`` (max over points, relative) against ``tolerance``."""

    name: str
    passed: bool
    error: float
    tolerance: float
    detail: str = ""


# --------------------------------------------------------------------------
# sampling and helpers
# --------------------------------------------------------------------------
class _Sampler:
    def __init__(self, law: ContactLaw, rng: np.random.Generator, n: int) -> None:
        self.law, self.rng, self.n = law, rng, n
        self.periods = law.lattice_periods
        self.unknown = [f for f in law.required_fields if f not in FIELDS]

    def gaps(self, n: int | None = None, tmax: float | None = None) -> np.ndarray:
        n = self.n if n is None else n
        r = self.rng
        k = int(round(0.7 * n))
        gn = np.concatenate([r.uniform(0.29, 0.45, k), r.uniform(0.45, 1.0, n - k)])
        if tmax is None:
            tmax = 2.0 * max(self.periods) if self.periods is not None else 1.0
        gt = r.uniform(-tmax, tmax, (n, 2))
        return np.column_stack([gn, gt])

    def fields(self, n: int, isotropic: bool = False) -> dict[str, np.ndarray]:
        out = {}
        for f in self.law.required_fields:
            lo, hi = FIELDS[f][2]
            out[f] = self.rng.uniform(lo, hi, n)
        if isotropic and "stretch_a" in out and "stretch_z" in out:
            out["stretch_z"] = out["stretch_a"].copy()
        return out


def _periods(law: ContactLaw, fields: dict[str, np.ndarray], n: int) -> tuple[np.ndarray, np.ndarray]:
    """Per-point lattice periods [nm]: ``lambda * l`` where stretches are per-point fields."""
    la, lz = law.lattice_periods
    sa = fields.get("stretch_a", np.ones(n))
    sz = fields.get("stretch_z", np.ones(n))
    return la * np.broadcast_to(sa, (n,)), lz * np.broadcast_to(sz, (n,))


def _pointwise_err(a: np.ndarray, b: np.ndarray, nbatch: int, floor: float = 1e-12) -> tuple[float, int]:
    """max over points of ||a - b||_inf / (||b||_inf + floor * max ||b||); returns (err, index)."""
    a = np.asarray(a, float).reshape(a.shape[:nbatch] + (-1,))
    b = np.asarray(b, float).reshape(b.shape[:nbatch] + (-1,))
    if a.shape != b.shape:
        return math.inf, -1
    num = np.max(np.abs(a - b), axis=-1)
    den = np.max(np.abs(b), axis=-1)
    den = den + floor * (den.max() if den.size else 0.0) + 1e-300
    e = num / den
    if not np.all(np.isfinite(e)):
        return math.inf, int(np.argmax(~np.isfinite(e)))
    i = int(np.argmax(e))
    return float(e[i]), i


def _where(g: np.ndarray, i: int) -> str:
    if i < 0 or i >= len(g):
        return ""
    return "worst at g = (" + ", ".join(f"{x:.5g}" for x in g[i]) + ") nm"


def _eval(law: ContactLaw, g: np.ndarray, order: int, fields: dict[str, np.ndarray]) -> LawEvaluation:
    return law.evaluate(g, order, **fields)


def _fd(law: ContactLaw, g: np.ndarray, fields: dict, order_in: int) -> np.ndarray:
    """Richardson-extrapolated central differences of energy (order_in 0) or traction (1).

    Returns d(quantity)/dg_j stacked along a last axis j (shape (n, 3) or (n, 3, 3)).
    """
    steps = np.array([FD_STEP_NORMAL, FD_STEP_TANGENTIAL, FD_STEP_TANGENTIAL])
    n = len(g)
    cols = []
    for j in range(3):
        h = np.full(n, steps[j])
        if j == 0:
            h = h * np.maximum(g[:, 0], 0.3) / 0.3

        def central(hh):
            e = np.zeros((n, 3))
            e[:, j] = hh
            plus = _eval(law, g + e, order_in, fields)
            minus = _eval(law, g - e, order_in, fields)
            q = (lambda ev: ev.energy) if order_in == 0 else (lambda ev: ev.traction)
            d = q(plus) - q(minus)
            return d / (2.0 * hh.reshape((n,) + (1,) * (d.ndim - 1)))

        cols.append((4.0 * central(h / 2.0) - central(h)) / 3.0)
    return np.stack(cols, axis=-1)


def _result(name: str, err: float, tol: float, detail: str = "") -> CheckResult:
    return CheckResult(name, bool(math.isfinite(err) and err <= tol), float(err), float(tol), detail)


def _guard(name: str, tol: float, fn) -> CheckResult:
    """Run a check; an exception becomes a failed check naming it."""
    try:
        return fn()
    except Exception as exc:  # a check that cannot run has failed
        return CheckResult(name, False, math.inf, tol, f"raised {type(exc).__name__}: {exc}")


def _rot(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


# --------------------------------------------------------------------------
# the checks
# --------------------------------------------------------------------------
def _check_traction_fd(law, S, rtol):
    g = S.gaps()
    f = S.fields(len(g))
    ev = _eval(law, g, 1, f)
    err, i = _pointwise_err(-_fd(law, g, f, 0), ev.traction, 1, floor=1e-8)
    return _result("traction_fd", err, rtol, "t vs -dPsi/dg, Richardson central differences; " + _where(g, i))


def _check_tangent_fd(law, S, rtol):
    g = S.gaps()
    f = S.fields(len(g))
    ev = _eval(law, g, 2, f)
    err, i = _pointwise_err(_fd(law, g, f, 1), ev.tangent, 1, floor=1e-8)
    return _result("tangent_fd", err, rtol, "C vs dt/dg, Richardson central differences; " + _where(g, i))


def _check_tangent_symmetry(law, S, tol):
    g = S.gaps()
    C = _eval(law, g, 2, S.fields(len(g))).tangent
    err, i = _pointwise_err(C, np.swapaxes(C, -1, -2), 1)
    return _result("tangent_symmetry", err, tol, "|C - C^T| / |C|; " + _where(g, i))


def _check_orders(law, S, tol):
    g = S.gaps()
    f = S.fields(len(g))
    e0, e1, e2 = (_eval(law, g, k, f) for k in (0, 1, 2))
    errs = [_pointwise_err(e0.energy, e2.energy, 1)[0], _pointwise_err(e1.energy, e2.energy, 1)[0],
            _pointwise_err(e1.traction, e2.traction, 1)[0]]
    return _result("order_consistency", max(errs), tol,
                   "energy at orders 0/1/2, traction at 1/2 "
                   f"(errors {', '.join(f'{x:.1e}' for x in errs)})")


def _check_batch(law, S, tol):
    n = 6
    g = S.gaps(n)
    f = S.fields(n)
    ref = _eval(law, g, 2, f)
    problems = []
    errs = [0.0]
    # scalar gap
    for k in range(2):
        ev = _eval(law, g[k], 2, {key: v[k] for key, v in f.items()})
        for attr, shape in (("energy", ()), ("traction", (3,)), ("tangent", (3, 3))):
            arr = np.asarray(getattr(ev, attr))
            if arr.shape != shape:
                problems.append(f"{attr} of a scalar gap has shape {arr.shape}, expected {shape}")
            else:
                errs.append(_pointwise_err(arr[None], getattr(ref, attr)[k][None], 1)[0])
    # (a, b, 3)
    g3 = g.reshape(2, 3, 3)
    ev = _eval(law, g3, 2, {key: v.reshape(2, 3) for key, v in f.items()})
    for attr, shape in (("energy", (2, 3)), ("traction", (2, 3, 3)), ("tangent", (2, 3, 3, 3))):
        arr = np.asarray(getattr(ev, attr))
        if arr.shape != shape:
            problems.append(f"{attr} of a (2, 3, 3) gap has shape {arr.shape}, expected {shape}")
        else:
            errs.append(_pointwise_err(arr.reshape((n,) + shape[2:]), getattr(ref, attr), 1)[0])
    for attr, shape in (("energy", (n,)), ("traction", (n, 3)), ("tangent", (n, 3, 3))):
        if np.shape(getattr(ref, attr)) != shape:
            problems.append(f"{attr} of a ({n}, 3) gap has shape {np.shape(getattr(ref, attr))}, expected {shape}")
    err = math.inf if problems else max(errs)
    return _result("batch_shapes", err, tol, "; ".join(problems) or "shapes (3,), (n,3), (a,b,3) agree")


def _check_float64(law, S, tol):
    g = S.gaps(4)
    ev = _eval(law, g, 2, S.fields(4))
    bad = [f"{a} is {type(x).__name__} {getattr(x, 'dtype', '')}" for a in ("energy", "traction", "tangent")
           for x in [getattr(ev, a)] if not (isinstance(x, np.ndarray) and x.dtype == np.float64)]
    return CheckResult("float64", not bad, 0.0 if not bad else math.inf, 0.0, "; ".join(bad) or "all float64 arrays")


def _compare(law, g, f, g2, f2, Q=None):
    """Errors (energy, traction, tangent) between evaluation at g2 and the transformed one at g."""
    a, b = _eval(law, g, 2, f), _eval(law, g2, 2, f2)
    ta, Ca = a.traction, a.tangent
    if Q is not None:
        ta = np.einsum("ij,...j->...i", Q, ta)
        Ca = np.einsum("ij,...jk,lk->...il", Q, Ca, Q)
    out = [_pointwise_err(b.energy, a.energy, 1), _pointwise_err(b.traction, ta, 1),
           _pointwise_err(b.tangent, Ca, 1)]
    return max(e for e, _ in out), max(out, key=lambda x: x[0])[1]


def _check_periodicity(law, S, tol):
    n = S.n
    g = S.gaps(n)
    f = S.fields(n)
    la, lz = _periods(law, f, n)
    shifts = {"(l_a, 0)": (la, 0 * la), "(0, l_z)": (0 * lz, lz), "(-l_a, 2 l_z)": (-la, 2 * lz)}
    if law.symmetry == "hexagonal":
        shifts["(l_a/2, l_z/2)"] = (la / 2, lz / 2)
    worst, parts = 0.0, []
    for name, (da, dz) in shifts.items():
        g2 = g.copy()
        g2[:, 1] += da
        g2[:, 2] += dz
        e, _ = _compare(law, g, f, g2, f)
        parts.append(f"{name}: {e:.1e}")
        worst = max(worst, e)
    return _result("periodicity", worst, tol, "translations " + ", ".join(parts))


def _check_hexagonal(law, S, tol):
    n = S.n
    g = S.gaps(n)
    f = S.fields(n, isotropic=True)
    la, lz = law.lattice_periods
    problems = []
    if abs(lz - la / math.sqrt(3.0)) > 1e-12 * la:
        problems.append(f"periods l_a = {la}, l_z = {lz} are not (3, sqrt 3) a_cc")
    acc = la / 3.0 * f.get("stretch_a", np.ones(n))
    ops = {"inversion": -np.eye(2), "mirror g_a": np.diag([-1.0, 1.0]), "mirror g_z": np.diag([1.0, -1.0]),
           "rotation +60": _rot(math.pi / 3), "rotation -60": _rot(-math.pi / 3),
           "rotation 120": _rot(2 * math.pi / 3)}
    worst, parts = 0.0, []
    for name, R in ops.items():
        Q = np.eye(3)
        Q[1:, 1:] = R
        g2 = g.copy()
        g2[:, 1:] = g[:, 1:] @ R.T
        e, _ = _compare(law, g, f, g2, f, Q)
        parts.append(f"{name}: {e:.1e}")
        worst = max(worst, e)
    # AB at (a_cc, 0) and BA at (2 a_cc, 0) are related by inversion modulo l_a
    gab = np.column_stack([g[:, 0], acc, 0 * acc])
    gba = np.column_stack([g[:, 0], 2 * acc, 0 * acc])
    e, _ = _compare(law, gab, f, gba, f, np.diag([1.0, -1.0, -1.0]))
    parts.append(f"AB~BA: {e:.1e}")
    worst = max(worst, e)
    err = math.inf if problems else worst
    return _result("hexagonal_symmetry", err, tol, "; ".join(problems + parts))


def _check_decay(law, S, tol):
    n = 16
    f = S.fields(n)
    gt = S.gaps(n)[:, 1:]
    near = _eval(law, np.column_stack([np.linspace(0.3, 0.4, n), gt]), 1, f)
    far = _eval(law, np.column_stack([np.full(n, 100.0), gt]), 1, f)
    re = np.max(np.abs(far.energy)) / (np.max(np.abs(near.energy)) + 1e-300)
    rt = np.max(np.abs(far.traction)) / (np.max(np.abs(near.traction)) + 1e-300)
    return _result("decay", max(re, rt), tol,
                   f"|Psi(100 nm)|/max|Psi(0.3-0.4 nm)| = {re:.1e}, |t(100 nm)|/max|t| = {rt:.1e}")


def _check_finite(law, S, tol):
    lo, hi = law.gap_range
    gn = np.geomspace(lo, hi, 41)
    T = law.tangential_range
    gt = np.array([[0.0, 0.0], [T, T], [-T, T], [T, -T], [-T, -T], [T, 0.0], [0.0, -T]])
    gt = np.vstack([gt, S.rng.uniform(-T, T, (9, 2))])
    g = np.concatenate([np.column_stack([np.full(len(gt), x), gt]) for x in gn])
    f = S.fields(len(g))
    with warnings.catch_warnings(record=True) as caught, np.errstate(over="warn", invalid="warn",
                                                                     divide="warn", under="ignore"):
        warnings.simplefilter("always")
        warnings.simplefilter("ignore", ConservativeRangeWarning)
        ev = _eval(law, g, 2, f)
    fp = sorted({str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)})
    bad = [a for a in ("energy", "traction", "tangent") if not np.all(np.isfinite(getattr(ev, a)))]
    problems = [f"{a} not finite" for a in bad] + [f"floating-point warning: {m}" for m in fp]
    return CheckResult("finite_range", not problems, 0.0 if not problems else math.inf, 0.0,
                       "; ".join(problems) or f"g_n in [{lo}, {hi}] nm x |g_t| <= {T:g} nm, "
                                               f"{len(g)} points")
