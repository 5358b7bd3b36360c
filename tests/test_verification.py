"""The verification kit: passes on every registered law, fails (naming the check) on broken ones."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

import contactlaws
from contactlaws import LawEvaluation
from contactlaws.verification import CheckResult, verify_law, verify_registered
from contactlaws_paper.law import MGS2024Law


@pytest.fixture(scope="module")
def suite():
    return verify_registered()


def test_every_registered_combination_passes(suite):
    assert suite.passed, str(suite)
    labels = {r.label for r in suite.reports}
    # every paper set with no variant, each variant alone and both together
    for s in ("LJ", "KC", "Lebedeva"):
        for v in ("-", "curvature", "strain", "curvature+strain"):
            assert f"mgs2024:{s} [{v}]" in labels
    expected = {"traction_fd", "tangent_fd", "tangent_symmetry", "order_consistency", "batch_shapes",
                "float64", "periodicity", "hexagonal_symmetry", "decay", "finite_range"}
    for r in suite.reports:            # other installed plugins' laws are verified too
        names = {c.name for c in r.checks}
        if r.law == "mgs2024":
            assert names == expected
        assert {"traction_fd", "tangent_fd", "finite_range"} <= names


def test_report_formats(suite):
    r = next(r for r in suite.reports if r.law == "mgs2024")
    d = json.loads(r.to_json())
    assert d["passed"] is True and d["law"] == "mgs2024"
    assert all(set(c) == {"name", "passed", "error", "tolerance", "detail"} for c in d["checks"])
    text = str(r)
    assert "PASSED" in text and "traction_fd" in text and "tolerance" in text
    assert "mgs2024" in str(suite)
    assert json.loads(suite.to_json())["passed"] is True
    assert isinstance(r.check("decay"), CheckResult)
    with pytest.raises(KeyError, match="decay"):
        r.check("nonexistent")


def test_fd_errors_far_below_tolerance(suite):
    # a correct law must pass robustly, not by a hair
    for r in suite.reports:
        for name in ("traction_fd", "tangent_fd"):
            c = r.check(name)
            assert c.error < 1e-3 * c.tolerance, (r.label, c)


def _base():
    return contactlaws.get_law("mgs2024", "LJ")


class WrongTangentEntry(MGS2024Law):
    """C_aa off by a relative 1e-3 (a typical transcription slip)."""

    def _evaluate(self, gap, order, fields):
        ev = super()._evaluate(gap, order, fields)
        if order == 2:
            ev.tangent[..., 1, 1] *= 1.001
        return ev


class TractionSlip(MGS2024Law):
    """Traction 0.1 % too large (e.g. a wrong unit factor); tangent consistent with it."""

    def _evaluate(self, gap, order, fields):
        ev = super()._evaluate(gap, order, fields)
        return LawEvaluation(order, ev.energy,
                             None if order < 1 else ev.traction * 1.001,
                             None if order < 2 else ev.tangent * 1.001)


class NotPeriodic(MGS2024Law):
    """Consistent derivatives but an extra term linear in g_a: not periodic."""

    def _evaluate(self, gap, order, fields):
        ev = super()._evaluate(gap, order, fields)
        c = 1e-6  # [nN/nm^2]
        e = ev.energy + c * gap[..., 1]
        t = None if order < 1 else ev.traction.copy()
        if t is not None:
            t[..., 1] -= c
        return LawEvaluation(order, e, t, None if order < 2 else ev.tangent)


class NonSymmetricTangent(MGS2024Law):
    """Tangent with C_na replaced by C_an + 1e-3 |C_an| only on one side."""

    def _evaluate(self, gap, order, fields):
        ev = super()._evaluate(gap, order, fields)
        if order == 2:
            ev.tangent[..., 0, 1] *= 1.001
        return ev


class WrongMirror(MGS2024Law):
    """Periodic and consistent, but breaks the g_z -> -g_z mirror (adds sin terms)."""

    def _evaluate(self, gap, order, fields):
        ev = super()._evaluate(gap, order, fields)
        la, lz = self.lattice_periods
        k = 2 * math.pi / lz
        c = 1e-5  # [nN/nm]
        e = ev.energy + c * np.sin(k * gap[..., 2])
        t = None if order < 1 else ev.traction.copy()
        if t is not None:
            t[..., 2] -= c * k * np.cos(k * gap[..., 2])
        C = None if order < 2 else ev.tangent.copy()
        if C is not None:
            C[..., 2, 2] += c * k * k * np.sin(k * gap[..., 2])
        return LawEvaluation(order, e, t, C)


class OrderDependent(MGS2024Law):
    """Energy differs between order 0 and order 2."""

    def _evaluate(self, gap, order, fields):
        ev = super()._evaluate(gap, order, fields)
        if order == 0:
            return LawEvaluation(0, ev.energy * (1 + 1e-9))
        return ev


class Float32(MGS2024Law):
    def _evaluate(self, gap, order, fields):
        ev = super()._evaluate(gap, order, fields)
        return LawEvaluation(order, ev.energy.astype(np.float32), ev._traction, ev._tangent)


class NoDecay(MGS2024Law):
    """An energy offset that does not vanish at large gaps."""

    def _evaluate(self, gap, order, fields):
        ev = super()._evaluate(gap, order, fields)
        return LawEvaluation(order, ev.energy + 1e-3, ev._traction, ev._tangent)


class OverflowAtSmallGap(MGS2024Law):
    """Infinite energy near the lower end of the documented range."""

    def _evaluate(self, gap, order, fields):
        ev = super()._evaluate(gap, order, fields)
        bad = np.where(gap[..., 0] < 0.21, np.inf, 0.0)
        return LawEvaluation(order, ev.energy + bad, ev._traction, ev._tangent)


def _make(cls):
    return cls(_base().parameters)


@pytest.mark.parametrize("cls, check", [
    (WrongTangentEntry, "tangent_fd"),
    (TractionSlip, "traction_fd"),
    (NotPeriodic, "periodicity"),
    (NonSymmetricTangent, "tangent_symmetry"),
    (WrongMirror, "hexagonal_symmetry"),
    (OrderDependent, "order_consistency"),
    (Float32, "float64"),
    (NoDecay, "decay"),
    (OverflowAtSmallGap, "finite_range"),
])
def test_broken_law_fails_naming_the_check(cls, check):
    report = verify_law(_make(cls))
    assert not report.passed
    assert check in report.failed, str(report)
    assert "FAIL" in str(report) and check in str(report)
    assert json.loads(report.to_json())["passed"] is False


def test_wrong_tangent_entry_leaves_the_other_derivative_checks_green():
    report = verify_law(_make(WrongTangentEntry))
    assert "tangent_fd" in report.failed
    # a wrong C_aa also breaks the 60-degree rotation covariance of the tangent
    assert set(report.failed) <= {"tangent_fd", "hexagonal_symmetry"}, str(report)


def test_the_unbroken_subclass_passes():
    assert verify_law(_make(MGS2024Law)).passed


def test_law_that_raises_fails_instead_of_crashing():
    class Raises(MGS2024Law):
        def _evaluate(self, gap, order, fields):
            if order == 2:
                raise RuntimeError("tangent not implemented")
            return super()._evaluate(gap, order, fields)

    report = verify_law(_make(Raises))
    c = report.check("tangent_fd")
    assert not c.passed and "tangent not implemented" in c.detail


def test_kit_works_on_a_law_that_errors_below_the_limit():
    law = contactlaws.get_law("mgs2024", "LJ", below_limit="error")
    assert verify_law(law).passed
    assert law.below_limit == "error"  # the kit does not change the caller's law


def test_kit_suppresses_range_warning(recwarn):
    verify_law(_base())
    assert not [w for w in recwarn if issubclass(w.category, contactlaws.ConservativeRangeWarning)]


def test_argument_errors():
    with pytest.raises(TypeError, match="ContactLaw"):
        verify_law(object())
    with pytest.raises(ValueError, match="n_points"):
        verify_law(_base(), n_points=2)
    with pytest.raises(contactlaws.RegistryError, match="unknown law"):
        verify_registered(["nope"])


def test_seed_reproducible():
    a = verify_law(_base(), seed=3).to_dict()
    b = verify_law(_base(), seed=3).to_dict()
    assert a == b


@pytest.mark.parametrize("pset", ["LJ", "KC"])
@pytest.mark.parametrize("i, j", [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)])
def test_any_symmetric_tangent_slip_of_1e3_fails(pset, i, j):
    class Slip(MGS2024Law):
        def _evaluate(self, gap, order, fields):
            ev = super()._evaluate(gap, order, fields)
            if order == 2:
                ev.tangent[..., i, j] *= 1.001
                if i != j:
                    ev.tangent[..., j, i] *= 1.001
            return ev

    report = verify_law(Slip(contactlaws.get_law("mgs2024", pset).parameters))
    c = report.check("tangent_fd")
    assert not c.passed and c.error > 10 * c.tolerance, str(report)
    assert report.check("traction_fd").passed and report.check("tangent_symmetry").passed


def test_kit_quiets_wrapped_laws_that_call_the_public_evaluate():
    """A third-party wrapper that calls base.evaluate() (which checks the limit again)."""
    from contactlaws_paper.variants import _Wrapped

    class Doubler(_Wrapped):
        def _evaluate(self, gap, order, fields):
            return self.base.evaluate(gap, order).scaled(2.0)

    base = contactlaws.get_law("mgs2024", "LJ", below_limit="error")
    law = Doubler(base)
    report = verify_law(law)
    assert report.passed, str(report)
    assert law.below_limit == "error" and law.base.below_limit == "error"
