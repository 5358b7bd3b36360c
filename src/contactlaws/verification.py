"""Verification kit: checks every contact law must pass.

``verify_law(law)`` runs a battery of numerical checks on any
:class:`contactlaws.ContactLaw` and returns a :class:`VerificationReport`
(``.passed``, ``.checks``, ``.to_dict()``, ``.to_json()``, readable ``str``).
``verify_registered()`` runs it over every registered law x parameter set x
variant combination. Plugin authors call it in their own tests::

    from contactlaws.verification import verify_law
    report = verify_law(get_law("mylaw"))
    assert report.passed, str(report)

Checks (all vectorized; errors are maxima over the sampled points)::

    ``traction_fd``    t == -grad Psi. ``tangent_fd``: C == grad t.
        Central differences with one Richardson step (4th order,
        ``D = (4 D(h/2) - D(h)) / 3``); steps ``h_n = 1e-4 max(g_n, 0.3 nm)/0.3``
        along g_n and ``h_t = 1e-4 nm`` along g_a, g_z. The shortest length
        scales of the paper law are g02 = 0.019 nm and l_z/(2 pi) = 0.039 nm, so
        the truncation error is ~(h/L)^4 < 1e-9; rounding is ~eps abs(Psi) / h
        ~ 1e-12 of the traction. Error per point = max-norm of (FD - analytic)
        over max-norm of analytic (+1e-8 of the sample maximum, a floor for
        points where the traction vanishes). Default tolerance ``rtol = 1e-6``:
        a correct law sits ~1e-9, a relative slip of 1e-3 in any entry that is
        at least 1 % of the largest one at near-equilibrium gaps gives >= 1e-5.
    ``tangent_symmetry``  ``|C - C^T| / |C| <= 1e-12`` (the tangent is a Hessian).
    ``order_consistency`` energy identical at orders 0/1/2, traction at 1/2
        (rtol 1e-13: same numbers, up to SIMD rounding).
    ``batch_shapes``  gaps of shape (3,), (n, 3), (a, b, 3) give outputs of
        shapes (), (3,), (3, 3) appended to the batch, equal to the flat batch.
    ``float64``  all outputs are float64 arrays.
    ``periodicity``  (if ``lattice_periods``) invariance under (l_a, 0), (0, l_z)
        and, for ``symmetry == "hexagonal"``, (l_a/2, l_z/2); tolerance
        ``sym_rtol = 1e-10``. With per-point stretches (``stretch_a``,
        ``stretch_z``, Remark r:strain) the periods are lambda * l.
    ``hexagonal_symmetry`` (if ``symmetry == "hexagonal"``) tangential inversion,
        mirrors g_a -> -g_a and g_z -> -g_z, rotations by +-60 deg about AA in
        the physical (g_a, g_z) plane, AB at (a_cc, 0) equivalent to BA at
        (2 a_cc, 0), a_cc = l_a / 3 (with l_z = sqrt(3) a_cc); the energy is
        invariant, the traction transforms as a vector (t_n unchanged, t_t -> R
        t_t) and the tangent as ``Q C Q^T``, Q = diag(1, R).
        Stretches, if required, are sampled isotropic here (lambda_a = lambda_z).
    ``decay``  ``|Psi|`` and ``|t|`` at g_n = 100 nm below 1e-6 of their maxima for
        g_n in [0.3, 0.4] nm.
    ``finite_range``  finite energy, traction, tangent and no floating-point
        warning (overflow, invalid) over g_n in ``gap_range`` (log grid, its
        ends included) x tangential gaps up to +-``tangential_range``; the
        ConservativeRangeWarning below ``conservative_gap_min`` is suppressed.

Per-point fields in ``law.required_fields`` are sampled uniformly from the
ranges in :data:`contactlaws.FIELDS`; normal gaps mostly in the conservative
range 0.29-1 nm (70 % in 0.29-0.45 nm, where the corrugation is largest).
"""
from __future__ import annotations

import copy
import json
import math
import warnings
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from .checks import (DECAY_RATIO, RTOL_FD, RTOL_IDENTICAL, RTOL_SYMMETRY, RTOL_TANGENT_SYMMETRY,  # noqa: F401
                     CheckResult, _check_batch, _check_decay, _check_finite, _check_float64, _check_hexagonal,
                     _check_orders, _check_periodicity, _check_tangent_fd, _check_tangent_symmetry,
                     _check_traction_fd, _guard, _Sampler)
from .interface import ConservativeRangeWarning, ContactLaw

__all__ = ["CheckResult", "VerificationReport", "VerificationSuite", "verify_law", "verify_registered"]

@dataclass
class VerificationReport:
    """Result of :func:`verify_law` for one law (name, set, variants)."""

    law: str
    parameter_set: str | None
    variants: tuple[str, ...]
    plugin: str | None
    seed: int
    n_points: int
    checks: list[CheckResult] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return bool(self.checks) and all(c.passed for c in self.checks)

    @property
    def failed(self) -> list[str]:
        """Names of the failed checks."""
        return [c.name for c in self.checks if not c.passed]

    @property
    def label(self) -> str:
        var = "+".join(self.variants) if self.variants else "-"
        return f"{self.law}:{self.parameter_set or 'custom'} [{var}]"

    def check(self, name: str) -> CheckResult:
        for c in self.checks:
            if c.name == name:
                return c
        raise KeyError(f"no check {name!r}; checks: {[c.name for c in self.checks]}")

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["variants"] = list(self.variants)
        d["passed"] = self.passed
        d["checks"] = [{k: (_num(v) if k in ("error", "tolerance") else v) for k, v in asdict(c).items()}
                       for c in self.checks]
        return d

    def to_json(self, **kwargs: Any) -> str:
        return json.dumps(self.to_dict(), **kwargs)

    def assert_passed(self) -> None:
        """Raise AssertionError with the report table if any check failed."""
        if not self.passed:
            raise AssertionError(f"verification failed ({', '.join(self.failed)}):\n{self}")

    def __str__(self) -> str:
        head = f"verification of {self.label} (plugin {self.plugin!r}, seed {self.seed}, " \
               f"{self.n_points} points): {'PASSED' if self.passed else 'FAILED'}"
        rows = [f"  {'check':<20} {'result':<6} {'error':>10} {'tolerance':>10}  detail"]
        for c in self.checks:
            err = "-" if not math.isfinite(c.error) else f"{c.error:.2e}"
            rows.append(f"  {c.name:<20} {'ok' if c.passed else 'FAIL':<6} {err:>10} "
                        f"{c.tolerance:>10.1e}  {c.detail}")
        return "\n".join([head] + rows)


def _num(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass
class VerificationSuite:
    """Result of :func:`verify_registered`: one report per combination, plus skipped ones."""

    reports: list[VerificationReport] = field(default_factory=list)
    skipped: list[tuple[str, str]] = field(default_factory=list)
    errors: list[tuple[str, str]] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return bool(self.reports) and not self.errors and all(r.passed for r in self.reports)

    def to_dict(self) -> dict[str, Any]:
        return {"passed": self.passed, "reports": [r.to_dict() for r in self.reports],
                "skipped": [{"combination": c, "reason": r} for c, r in self.skipped],
                "errors": [{"combination": c, "error": e} for c, e in self.errors]}

    def to_json(self, **kwargs: Any) -> str:
        return json.dumps(self.to_dict(), **kwargs)

    def __str__(self) -> str:
        lines = [f"{'combination':<40} result  failed checks"]
        for r in self.reports:
            lines.append(f"{r.label:<40} {'ok' if r.passed else 'FAIL':<6}  {', '.join(r.failed)}")
        for c, e in self.errors:
            lines.append(f"{c:<40} ERROR   {e}")
        for c, why in self.skipped:
            lines.append(f"{c:<40} skip    {why}")
        return "\n".join(lines)


# --------------------------------------------------------------------------
# public entry points
# --------------------------------------------------------------------------
def verify_law(law: ContactLaw, *, seed: int = 0, n_points: int = 200, rtol: float = RTOL_FD,
               sym_rtol: float = RTOL_SYMMETRY) -> VerificationReport:
    """Run the verification kit on ``law`` (see the module docstring for the checks).

    Parameters
    ----------
    law
        Any :class:`contactlaws.ContactLaw` (registered or not).
    seed
        Seed of the random sample of gaps and per-point fields.
    n_points
        Points per check (at least 8).
    rtol
        Tolerance of the finite-difference checks (relative, see module docstring).
    sym_rtol
        Tolerance of the periodicity and symmetry checks (relative).
    """
    if not isinstance(law, ContactLaw):
        raise TypeError(f"verify_law needs a contactlaws.ContactLaw, got {type(law).__name__}")
    if n_points < 8:
        raise ValueError(f"n_points must be >= 8, got {n_points}")
    quiet = _quiet_copy(law)  # the kit samples the whole documented range; no warnings or errors there
    report = VerificationReport(law.name, law.parameter_set, tuple(law.variants), law.plugin, seed, n_points)
    S = _Sampler(quiet, np.random.default_rng(seed), n_points)
    if S.unknown:
        report.checks.append(CheckResult("fields", False, math.inf, 0.0,
                                         f"required fields {S.unknown} are not in contactlaws.FIELDS"))
        return report
    plan = [("traction_fd", rtol, _check_traction_fd), ("tangent_fd", rtol, _check_tangent_fd),
            ("tangent_symmetry", RTOL_TANGENT_SYMMETRY, _check_tangent_symmetry),
            ("order_consistency", RTOL_IDENTICAL, _check_orders),
            ("batch_shapes", RTOL_IDENTICAL, _check_batch), ("float64", 0.0, _check_float64)]
    if law.lattice_periods is not None:
        plan.append(("periodicity", sym_rtol, _check_periodicity))
    if law.symmetry == "hexagonal":
        if law.lattice_periods is None:
            report.checks.append(CheckResult("hexagonal_symmetry", False, math.inf, sym_rtol,
                                             "symmetry is 'hexagonal' but lattice_periods is None"))
        else:
            plan.append(("hexagonal_symmetry", sym_rtol, _check_hexagonal))
    plan += [("decay", DECAY_RATIO, _check_decay), ("finite_range", 0.0, _check_finite)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConservativeRangeWarning)
        for name, tol, fn in plan:
            report.checks.append(_guard(name, tol, lambda fn=fn, tol=tol: fn(quiet, S, tol)))
    return report


def _quiet_copy(law: ContactLaw) -> ContactLaw:
    """Shallow copy with ``below_limit = "ignore"``, also on wrapped base laws (``.base``)."""
    quiet = copy.copy(law)
    quiet.below_limit = "ignore"
    base = getattr(law, "base", None)
    if isinstance(base, ContactLaw):
        quiet.base = _quiet_copy(base)
    return quiet


def _variant_combinations(variants: list[str]) -> list[tuple[str, ...]]:
    combos: list[tuple[str, ...]] = [()] + [(v,) for v in variants]
    if len(variants) > 1:
        combos.append(tuple(variants))
    return combos


def verify_registered(names: Iterable[str] | None = None, *, registry: Any = None, seed: int = 0,
                      n_points: int = 200, rtol: float = RTOL_FD) -> VerificationSuite:
    """Run :func:`verify_law` over registered laws x parameter sets x variants.

    ``names`` restricts the laws (default: all); ``registry`` defaults to the
    process-wide one. Variants are tried with no variant, each alone and all
    together; a variant that does not apply to a law (its wrapper raises
    ``TypeError``, e.g. ``strain`` on a law without lattice periods) is
    listed in ``.skipped`` with the reason; any other build error is in
    ``.errors`` (and fails the suite).
    """
    if registry is None:
        from . import registry as _reg

        registry = _reg()
    laws = sorted(registry.laws) if names is None else list(names)
    suite = VerificationSuite()
    combos = _variant_combinations(sorted(registry.variants))
    for name in laws:
        registry.law_spec(name)  # clear RegistryError for unknown names
        sets = sorted(s for (l, s) in registry.parameter_sets if l == name) or [None]
        for pset in sets:
            for var in combos:
                label = f"{name}:{pset or 'default'} [{'+'.join(var) or '-'}]"
                try:
                    law = registry.build(name, pset, var, below_limit="ignore")
                except TypeError as exc:
                    suite.skipped.append((label, f"{type(exc).__name__}: {exc}"))
                    continue
                except Exception as exc:
                    suite.errors.append((label, f"{type(exc).__name__}: {exc}"))
                    continue
                suite.reports.append(verify_law(law, seed=seed, n_points=n_points, rtol=rtol))
    return suite
