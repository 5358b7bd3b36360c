"""Plugin discovery and failure isolation of the registry; the example plugin lj104."""
from __future__ import annotations

import math
import types

import numpy as np
import pytest

import contactlaws
from contactlaws import (ContactLaw, LawEvaluation, LawInterfaceError, LawParameters, LawSpec,
                         ParameterSetSpec, PositiveFinite, Registry, RegistryError, hookimpl, quantity)
from contactlaws.verification import verify_law, verify_registered

# ---------------------------------------------------------------- lj104 example


def test_lj104_discovered_through_entry_points(lj104_installed):
    reg = Registry()
    assert not reg.problems, reg.problems
    assert {"mgs2024", "lj104"} <= set(reg.laws)
    info = reg.plugins["lj104"]
    assert info.distribution == "contactlaws-lj104"
    assert info.module == "contactlaws_lj104.plugin"
    assert info.laws == ["lj104"] and info.parameter_sets == ["lj104:LJ-carbon"]
    assert reg.laws["lj104"].plugin == "lj104"


def test_lj104_not_visible_without_install():
    assert "lj104" not in Registry().laws


def test_lj104_carbon_numbers(lj104_installed):
    """Independent derivation of the LJ-carbon values (units nN, nm)."""
    law = Registry().build("lj104")
    P = law.parameters
    eV = 1.602176634e-19                       # J
    eps = 2.8437e-3 * eV * 1e9 * 1e9           # J -> nN nm
    assert eps == pytest.approx(4.5561e-4, rel=1e-4)
    assert P.epsilon == pytest.approx(eps, rel=1e-12)
    area_per_atom = 3 * math.sqrt(3) / 4 * 0.1397**2   # nm^2
    assert P.rho == pytest.approx(1 / area_per_atom, rel=1e-12)
    assert P.rho == pytest.approx(39.444, rel=1e-4)
    assert P.sigma == 0.34
    # minimum -(6/5) pi rho^2 eps sigma^2 at g_n = sigma, zero pressure there
    ev = law.evaluate([0.34, 0.0, 0.0], 2)
    assert float(ev.energy) == pytest.approx(-1.2 * math.pi * P.rho**2 * eps * 0.34**2, rel=1e-12)
    assert float(ev.energy) == pytest.approx(-0.30893, rel=1e-4)
    assert abs(ev.traction[0]) < 1e-12
    assert ev.tangent[0, 0] < 0                # stable: p decreases with the gap
    # Psi(g) from the formula at other gaps, no tangential dependence
    g = np.array([[0.3, 0.0, 0.0], [0.5, 0.1, -7.0], [2.0, 1e4, 3.0]])
    x = 0.34 / g[:, 0]
    ref = 2 * math.pi * P.rho**2 * eps * 0.34**2 * (0.4 * x**10 - x**4)
    np.testing.assert_allclose(law.evaluate(g, 0).energy, ref, rtol=1e-12)
    t = law.evaluate(g, 2)
    assert np.all(t.traction[:, 1:] == 0) and np.all(t.tangent[:, 1:, :] == 0)


def test_lj104_passes_the_kit_and_works_everywhere(lj104_installed):
    reg = Registry()
    assert verify_law(reg.build("lj104")).passed
    suite = verify_registered(["lj104"], registry=reg)
    assert suite.passed, str(suite)
    labels = {r.label for r in suite.reports}
    assert labels == {"lj104:LJ-carbon [-]", "lj104:LJ-carbon [curvature]"}
    # the strain variant needs lattice periods: skipped with the reason
    assert any("strain" in c and "lattice periods" in why for c, why in suite.skipped)
    old = contactlaws.registry()
    try:
        contactlaws.reset_registry()            # e.g. after `pip install`
        assert "lj104" in contactlaws.available_laws()
        assert contactlaws.available_parameter_sets("lj104") == ["LJ-carbon"]
        law = contactlaws.get_law("lj104", variants="curvature")
        e = law.evaluate([0.34, 0, 0], 0, mean_curvature=0.1, gaussian_curvature=0.0, reference_gap=0.34)
        assert float(e.energy) == pytest.approx((1 - 0.1 * 0.34) * -0.308925, rel=1e-5)
        with pytest.raises(TypeError, match="lattice periods"):
            contactlaws.get_law("lj104", variants="strain")
    finally:
        contactlaws.reset_registry(old)


# ---------------------------------------------------------------- helpers

class _Params(LawParameters):
    k: PositiveFinite = quantity("nN/nm^3", "stiffness", default=1.0)


class _Quadratic(ContactLaw):
    """Psi = k/2 (g_n - 0.34)^2 (a test law)."""

    conservative_gap_min = None

    def _evaluate(self, gap, order, fields):
        k = self.parameters.k
        d = gap[..., 0] - 0.34
        t = np.zeros(gap.shape)
        t[..., 0] = -k * d
        C = np.zeros(gap.shape + (3,))
        C[..., 0, 0] = -k
        return LawEvaluation(order, 0.5 * k * d * d, t if order else None, C if order == 2 else None)


def _plugin(*laws, sets=()):
    m = types.SimpleNamespace()
    m.contactlaws_laws = hookimpl(lambda: list(laws))
    if sets:
        m.contactlaws_parameter_sets = hookimpl(lambda: list(sets))
    return m


def _spec(name, factory=_Quadratic, **kw):
    return LawSpec(name=name, factory=factory, parameter_model=_Params, **kw)


# ---------------------------------------------------------------- duplicates

def test_duplicate_law_names_name_both_plugins():
    reg = Registry(entry_points=[], plugins=[("alpha", _plugin(_spec("twin"), _spec("a_only"))),
                                             ("beta", _plugin(_spec("twin"), _spec("b_only")))])
    assert sorted(reg.laws) == ["a_only", "b_only", "twin"]
    assert reg.laws["twin"].plugin == "alpha"
    (p,) = reg.problems
    assert p.plugin == "beta" and "'twin'" in str(p) and "'alpha'" in str(p)
    for name in ("twin", "a_only", "b_only"):
        assert float(reg.build(name, {"k": 2.0}).energy([0.44, 0, 0])) == pytest.approx(0.01)


def test_duplicate_of_an_installed_law_through_entry_points(fake_dist):
    code = ("from contactlaws import hookimpl\n"
            "from contactlaws_paper.plugin import contactlaws_laws as _laws\n"
            "@hookimpl\ndef contactlaws_laws():\n    return _laws()\n")
    fake_dist("copycat-laws", {"copycat": "copycat_plugin"}, files={"copycat_plugin.py": code})
    reg = Registry()
    (p,) = [p for p in reg.problems if "'mgs2024'" in str(p)]
    # the first distribution found on sys.path wins; the problem names both plugins
    winner = reg.laws["mgs2024"].plugin
    assert {winner, p.plugin} == {"paper", "copycat"}
    assert f"already registered by plugin {winner!r}" in str(p) and f"plugin {p.plugin!r}" in str(p)
    assert reg.build("mgs2024", "LJ").energy([0.34, 0, 0]).shape == ()


def test_duplicate_parameter_set_and_variant():
    ps = ParameterSetSpec(law="q", name="soft", values={"k": 1.0}, source="test")
    reg = Registry(entry_points=[], plugins=[("one", _plugin(_spec("q"), sets=[ps])),
                                             ("two", _plugin(sets=[ps]))])
    (p,) = reg.problems
    assert p.plugin == "two" and "'soft'" in str(p) and "'one'" in str(p)


# ---------------------------------------------------------------- broken plugins

def test_plugin_raising_on_import_is_isolated(fake_dist):
    fake_dist("broken-laws", {"broken": "broken_plugin"},
              files={"broken_plugin.py": "raise RuntimeError('cannot find my data file')\n"})
    reg = Registry()
    (p,) = [p for p in reg.problems if p.plugin == "broken"]
    assert "broken_plugin" in p.what and "RuntimeError: cannot find my data file" in p.error
    assert "plugin 'broken'" in str(p)
    assert "mgs2024" in reg.laws and verify_law(reg.build("mgs2024", "KC"), n_points=16).passed


def test_plugin_with_missing_module(fake_dist):
    fake_dist("ghost-laws", {"ghost": "no_such_module_xyz.plugin"})
    reg = Registry()
    (p,) = [p for p in reg.problems if p.plugin == "ghost"]
    assert "ModuleNotFoundError" in p.error
    assert "mgs2024" in reg.laws


def test_hook_that_raises_or_returns_garbage():
    def boom():
        raise ValueError("hook exploded")

    bad = types.SimpleNamespace(contactlaws_laws=hookimpl(boom))
    junk = types.SimpleNamespace(contactlaws_laws=hookimpl(lambda: "not a list"))
    reg = Registry(entry_points=[], plugins=[("bad", bad), ("junk", junk), ("good", _plugin(_spec("ok")))])
    msgs = {p.plugin: str(p) for p in reg.problems}
    assert "hook exploded" in msgs["bad"] and "must return a list" in msgs["junk"]
    assert list(reg.laws) == ["ok"]


# ---------------------------------------------------------------- interface violations

def test_abstract_law_is_rejected():
    class Abstract(ContactLaw):
        pass

    reg = Registry(entry_points=[], plugins=[("abs", _plugin(_spec("abstract", Abstract), _spec("fine")))])
    (p,) = reg.problems
    assert p.plugin == "abs" and "_evaluate" in p.error and "does not implement" in p.error
    assert list(reg.laws) == ["fine"]


def test_not_a_contact_law_is_rejected():
    class Impostor:
        def __init__(self, parameters, **kw):
            pass

    reg = Registry(entry_points=[], plugins=[("imp", _plugin(_spec("impostor", Impostor)))])
    (p,) = reg.problems
    assert "does not subclass contactlaws.ContactLaw" in p.error
    # a factory *function* returning a non-law is caught when the law is built
    reg = Registry(entry_points=[], plugins=[("fn", _plugin(_spec("fnlaw", lambda params, **kw: object())))])
    assert not reg.problems
    with pytest.raises(LawInterfaceError, match="not a ContactLaw"):
        reg.build("fnlaw", {"k": 1.0})
    # not even a LawSpec
    reg = Registry(entry_points=[], plugins=[("raw", _plugin("just a string"))])
    assert "expected a LawSpec" in reg.problems[0].error


def test_wrong_return_shapes_are_rejected_on_build():
    class WrongShape(_Quadratic):
        def _evaluate(self, gap, order, fields):
            ev = super()._evaluate(gap, order, fields)
            return LawEvaluation(order, ev.energy[..., None], ev._traction, ev._tangent)

    class NotAnEvaluation(_Quadratic):
        def _evaluate(self, gap, order, fields):
            return super()._evaluate(gap, order, fields).energy

    reg = Registry(entry_points=[], plugins=[("shapes", _plugin(_spec("wrong", WrongShape),
                                                                _spec("noeval", NotAnEvaluation),
                                                                _spec("right")))])
    with pytest.raises(LawInterfaceError, match=r"plugin 'shapes'.*energy must be a float64 array of shape \(2,\)"):
        reg.build("wrong", {"k": 1.0})
    with pytest.raises(LawInterfaceError, match="must return a LawEvaluation"):
        reg.build("noeval", {"k": 1.0})
    assert reg.build("right", {"k": 1.0}).evaluate([0.3, 0, 0]).tangent.shape == (3, 3)


def test_law_with_unknown_field_rejected_on_build():
    class NeedsTemperature(_Quadratic):
        required_fields = ("temperature",)

    reg = Registry(entry_points=[], plugins=[("t", _plugin(_spec("hot", NeedsTemperature)))])
    with pytest.raises(LawInterfaceError, match="unknown field 'temperature'"):
        reg.build("hot", {"k": 1.0})


# ---------------------------------------------------------------- lookups

def test_unknown_names_list_what_is_known():
    reg = Registry()
    with pytest.raises(RegistryError, match=r"unknown law 'mgs2042'; registered laws: .*mgs2024"):
        reg.build("mgs2042")
    with pytest.raises(RegistryError, match=r"unknown parameter set 'LJJ' for law 'mgs2024'; known: KC, (.+, )?LJ, (.+, )?Lebedeva"):
        reg.build("mgs2024", "LJJ")
    with pytest.raises(RegistryError, match=r"unknown variant 'curved'; registered variants: curvature, strain"):
        reg.build("mgs2024", "LJ", variants=("curved",))
    with pytest.raises(RegistryError, match="unknown law"):
        contactlaws.available_parameter_sets("nope")
    empty = Registry(entry_points=[])
    with pytest.raises(RegistryError, match="none"):
        empty.build("mgs2024")


def test_bad_options_are_named():
    with pytest.raises(RegistryError, match=r"rejected options \['colour'\]"):
        contactlaws.get_law("mgs2024", "LJ", colour="red")
    with pytest.raises(ValueError, match="below_limit"):
        contactlaws.get_law("mgs2024", "LJ", below_limit="maybe")


def test_describe_lists_everything():
    d = contactlaws.describe()
    assert d["laws"]["mgs2024"]["plugin"] == "paper"
    assert set(d["parameter_sets"]) >= {"mgs2024:LJ", "mgs2024:KC", "mgs2024:Lebedeva"}
    assert d["plugins"]["paper"]["distribution"] == "contactlaws-paper"


def test_parameter_sets_for_another_plugins_law_do_not_depend_on_load_order():
    """A distribution that only adds a parameter set (e.g. a user's DFT fit) for a law of another
    plugin must work whichever of the two importlib.metadata happens to list first."""
    ps = ParameterSetSpec(law="q", name="dft-fit", values={"k": 3.0}, source="my DFT scan")
    for order in ([("sets", _plugin(sets=[ps])), ("laws", _plugin(_spec("q")))],
                  [("laws", _plugin(_spec("q"))), ("sets", _plugin(sets=[ps]))]):
        reg = Registry(entry_points=[], plugins=order)
        assert not reg.problems, reg.problems
        assert reg.parameter_sets[("q", "dft-fit")].plugin == "sets"
        assert reg.build("q", "dft-fit").parameters.k == 3.0
