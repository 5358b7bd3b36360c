"""Who owns a name in the registry, whatever order plugins are discovered in (issue 12, class 1)."""
from __future__ import annotations

import types
from dataclasses import dataclass

import numpy as np

import contactlaws
from contactlaws import LawSpec, Registry, hookimpl

PAPER = contactlaws.registry().laws["mgs2024"]


@dataclass
class _Dist:
    name: str

    @property
    def metadata(self):
        return {"Name": self.name}


class _EP:
    """A stand-in for an importlib.metadata entry point of a distribution."""

    def __init__(self, name, dist, load):
        self.name, self.value, self.dist, self._load = name, f"{name}.plugin", _Dist(dist), load

    def load(self):
        return self._load()


def _module(**hooks):
    return types.SimpleNamespace(**hooks)


def _paper_plugin():
    return _module(contactlaws_laws=hookimpl(lambda: [LawSpec(PAPER.name, PAPER.factory, PAPER.parameter_model)]))


class _Impostor(PAPER.factory):
    def _evaluate(self, gap, order, fields):
        ev = super()._evaluate(gap, order, fields)
        return type(ev)(order, 2 * ev._energy, ev._traction, ev._tangent)


def _impostor(override=False):
    spec = LawSpec("mgs2024", _Impostor, PAPER.parameter_model, override=override)
    return _module(contactlaws_laws=hookimpl(lambda: [spec]))


def test_a_builtin_name_is_kept_whatever_the_discovery_order_and_the_newcomer_is_blamed():
    for eps in ([_EP("zz", "aaa-evil", _impostor), _EP("paper", "contactlaws-paper", _paper_plugin)],
                [_EP("paper", "contactlaws-paper", _paper_plugin), _EP("zz", "aaa-evil", _impostor)]):
        reg = Registry(entry_points=eps)
        assert reg.laws["mgs2024"].plugin == "paper"
        assert [p.plugin for p in reg.problems] == ["zz"]
        assert "already registered by plugin 'paper'" in reg.problems[0].error


def test_an_override_is_opt_in_and_reported():
    reg = Registry(entry_points=[_EP("paper", "contactlaws-paper", _paper_plugin),
                                 _EP("zz", "aaa-evil", lambda: _impostor(override=True))])
    assert reg.laws["mgs2024"].plugin == "zz"
    assert "overrides the registration of plugin 'paper'" in str(reg.problems[0])


def test_third_party_order_is_deterministic():
    a = lambda: _impostor()          # noqa: E731
    for eps in ([_EP("one", "dist-b", a), _EP("two", "dist-a", a)], [_EP("two", "dist-a", a), _EP("one", "dist-b", a)]):
        reg = Registry(entry_points=eps)
        assert reg.laws["mgs2024"].plugin == "two"           # dist-a sorts first


def test_a_plugin_that_exits_on_import_is_reported_and_the_rest_works():
    def exits():
        raise SystemExit(3)

    reg = Registry(entry_points=[_EP("quitter", "dist-q", exits), _EP("paper", "contactlaws-paper", _paper_plugin)])
    assert "mgs2024" in reg.laws
    assert reg.problems[0].plugin == "quitter" and "sys.exit(3)" in reg.problems[0].error


def test_a_misspelled_or_unmarked_hook_is_reported():
    law = LawSpec("other", PAPER.factory, PAPER.parameter_model)
    typo = _module(contactlaws_law=hookimpl(lambda: [law]))            # missing "s"
    unmarked = _module(contactlaws_laws=lambda: [law])
    reg = Registry(entry_points=[], plugins=[("typo", typo), ("plain", unmarked)])
    assert "other" not in reg.laws
    msgs = {p.plugin: str(p) for p in reg.problems}
    assert "did you mean 'contactlaws_laws'?" in msgs["typo"]
    assert "not marked @contactlaws.hookimpl" in msgs["plain"]
    assert np.isfinite(contactlaws.get_law("mgs2024", "LJ").energy(np.array([[0.34, 0.0, 0.0]]))).all()


def test_materials_are_plugins_like_laws():
    """Shell materials come through the same plugin manager and hook style as laws: the paper's plugin registers
    graphene's constants (Table coil_param) on the engine's generic sheet; a second plugin adds sets to the same
    material and model; one with the same material name and another model, a hook that raises and a misspelled
    hook are reported by name and break nothing."""
    from contactlaws import MaterialSpec
    from shellfe.materials import SheetMaterial, get_material

    reg = contactlaws.registry()
    assert reg.materials["graphene"].plugin == "paper"
    g = get_material("graphene", "REBO+LJ")
    assert type(g) is SheetMaterial and (g.lam, g.mu, g.c_b) == (48.27, 131.42, 0.354)

    @hookimpl
    def contactlaws_materials():
        return [MaterialSpec("graphene", "shellfe.materials:ThickShell", {"x": {"lam": 1.0, "mu": 1.0, "c_b": 1.0}})]

    @hookimpl
    def adds_a_set():
        return [MaterialSpec("graphene", "shellfe.materials:SheetMaterial", {"y": {"lam": 2.0, "mu": 2.0, "c_b": 2.0}})]

    @hookimpl
    def contactlaws_materials_broken():
        return []

    def raising():
        raise RuntimeError("no constants today")

    copycat = types.SimpleNamespace(contactlaws_materials=contactlaws_materials)
    addition = types.SimpleNamespace(contactlaws_materials=adds_a_set)
    typo = types.SimpleNamespace(contactlaws_material=hookimpl(lambda: []))
    broken = types.SimpleNamespace(contactlaws_materials=hookimpl(raising))
    import contactlaws_paper.plugin as real_paper

    eps = [_EP("paper", "contactlaws-paper", lambda: real_paper), _EP("copycat", "someone-else", lambda: copycat),
           _EP("typo", "someone-else", lambda: typo), _EP("broken", "someone-else", lambda: broken),
           _EP("addition", "someone-else", lambda: addition)]
    reg = Registry(entry_points=eps)
    assert reg.materials["graphene"].plugin == "paper"
    problems = {p.plugin: str(p) for p in reg.problems}
    assert "already registered by plugin 'paper' with another model" in problems["copycat"]
    assert "addition" not in problems and reg.materials["graphene"].parameter_sets["y"]["lam"] == 2.0
    assert "x" not in reg.materials["graphene"].parameter_sets
    assert "no constants today" in problems["broken"]
    assert "did you mean 'contactlaws_materials'" in problems["typo"]
