"""One validation of every law's inputs and outputs in the base class (issue 12, class 6): a variant listed
twice, a per-point field the law does not use, and a non-finite output are refused with a message that
names them, whatever law (built-in or plugin) is evaluated."""
from __future__ import annotations

import numpy as np
import pytest

import contactlaws
from contactlaws import LawEvaluation, LawOutputError, RegistryError

GAP = np.array([[0.34, 0.01, 0.02], [0.36, 0.05, -0.03], [0.6, 0.0, 0.1]])


def test_a_variant_listed_twice_is_refused():
    with pytest.raises(RegistryError, match=r"\['curvature'\] listed more than once"):
        contactlaws.get_law("mgs2024", "LJ", variants=("curvature", "curvature"))
    assert contactlaws.get_law("mgs2024", "LJ", variants=("curvature",)).variants == ("curvature",)


def test_unused_and_misspelled_fields_are_refused():
    plain = contactlaws.get_law("mgs2024", "LJ")
    with pytest.raises(TypeError, match=r"does not use per-point field\(s\) \['mean_curvature'\]"):
        plain.evaluate(GAP, 1, mean_curvature=0.1)
    curved = contactlaws.get_law("mgs2024", "LJ", variants=("curvature",))
    fields = {"mean_curvature": 0.1, "gaussian_curvature": 0.0, "reference_gap": 0.34}
    curved.evaluate(GAP, 1, **fields)
    with pytest.raises(TypeError, match=r"\['mean_curvatur'\].*a typo"):
        curved.evaluate(GAP, 1, mean_curvatur=0.1, **fields)


def _nan_law(what: str, above: float = 0.5):
    law = contactlaws.get_law("mgs2024", "LJ")
    inner = law._evaluate

    def broken(g, order, fields):
        ev = inner(g, order, fields)
        arr = {"energy": ev._energy, "traction": ev._traction, "tangent": ev._tangent}[what].copy()
        arr[g[..., 0] > above] = np.nan                    # the law breaks down at large gaps
        parts = {"energy": ev._energy, "traction": ev._traction, "tangent": ev._tangent, what: arr}
        return LawEvaluation(order, parts["energy"], parts["traction"], parts["tangent"])

    law._evaluate = broken
    return law


@pytest.mark.parametrize("what,order", [("energy", 0), ("traction", 1), ("tangent", 2)])
def test_a_non_finite_law_output_is_refused_naming_the_gap(what, order):
    law = _nan_law(what)
    with pytest.raises(LawOutputError, match=rf"non-finite {what} at gap \[0.6, 0.0, 0.1\] nm \(point \(2,\)\)"):
        law.evaluate(GAP, order)
    law.evaluate(GAP[:2], order)                            # finite where the law is sound


def test_a_non_finite_law_fails_a_rigid_scan_instead_of_writing_nan():
    from contactlaws.nanotube import Nanotube, TubePair
    from contactlaws.rigid import RigidTubes, scan

    law = _nan_law("energy", above=0.3)
    pair = TubePair(Nanotube(26, 0), Nanotube(35, 0))
    model = RigidTubes(pair, law, 2.13)
    with pytest.raises(LawOutputError):
        scan(model, np.array([0.0]), np.array([0.0]), method="quadrature")


def test_fields_outside_their_physical_domain_are_refused():
    from contactlaws import GapError

    curved = contactlaws.get_law("mgs2024", "LJ", variants=("curvature",))
    with pytest.raises(GapError, match=r"field 'reference_gap' must be > 0 nm, got min -0.34"):
        curved.evaluate(GAP, 1, mean_curvature=0.1, gaussian_curvature=0.0, reference_gap=-0.34)


def test_tangential_gaps_beyond_the_documented_range_warn():
    from contactlaws.interface import TangentialRangeWarning

    law = contactlaws.get_law("mgs2024", "LJ")
    far = GAP.copy()
    far[:, 1] = 2 * law.tangential_range
    with pytest.warns(TangentialRangeWarning, match="beyond the 10000 nm"):
        law.evaluate(far, 0)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", TangentialRangeWarning)
        law.evaluate(GAP, 0)                                   # inside: silent
