"""Which law, parameter set and shell material model a given atomistic potential: the answer plugins register
(hook ``contactlaws_recommendations``) for the potentials they calibrated against, and :func:`recommend` looks up.

A recommendation names registered things only (a law, one of its sets, variants, a material and one of its
sets), so it can be checked against the registry (:func:`check_recommendation`) and used as it stands,
e.g. ``contactlaws.get_law(r.law, r.parameter_set, variants=r.variants)``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class Recommendation:
    """For the atomistic ``potential`` (e.g. ``"LJ-AIREBO"``: REBO walls, AIREBO's LJ between them): the law,
    parameter set and variants of the interlayer contact, and the shell material and its set of the walls;
    ``source`` says what they were calibrated on, ``accuracy`` what was measured with them."""

    potential: str
    law: str
    parameter_set: str
    material: str
    material_set: str
    variants: tuple[str, ...] = ("curvature",)
    source: str = ""
    accuracy: str = ""
    plugin: str = field(default="", compare=False)

    def to_dict(self) -> dict[str, Any]:
        return {"potential": self.potential, "law": self.law, "parameter_set": self.parameter_set,
                "variants": list(self.variants), "material": self.material, "material_set": self.material_set,
                "source": self.source, "accuracy": self.accuracy, "plugin": self.plugin}


def check_recommendation(rec: Recommendation, registry: Any) -> list[str]:
    """What a recommendation names that the registry does not have ([] when everything exists)."""
    problems = []
    if rec.law not in registry.laws:
        problems.append(f"law {rec.law!r} is not registered")
    elif (rec.law, rec.parameter_set) not in registry.parameter_sets:
        problems.append(f"law {rec.law!r} has no parameter set {rec.parameter_set!r}")
    problems += [f"variant {v!r} is not registered" for v in rec.variants if v not in registry.variants]
    spec = registry.materials.get(rec.material)
    if spec is None:
        problems.append(f"material {rec.material!r} is not registered")
    elif rec.material_set not in spec.parameter_sets:
        problems.append(f"material {rec.material!r} has no set {rec.material_set!r}")
    return problems


def register(registry: Any, rec: Any, plugin: str) -> str | None:
    """Add ``rec`` to ``registry.recommendations``, or the reason it is refused: not a :class:`Recommendation`, a
    second one for the same potential, or one naming what the registry does not have."""
    from dataclasses import replace

    if not isinstance(rec, Recommendation):
        return f"expected a Recommendation, got {type(rec).__name__}"
    if rec.potential in registry.recommendations:
        return f"already registered by plugin {registry.recommendations[rec.potential].plugin!r}; this one is ignored"
    if problems := check_recommendation(rec, registry):
        return "; ".join(problems)
    registry.recommendations[rec.potential] = replace(rec, plugin=plugin)
    return None


def recommend(potential: str, registry: Any | None = None) -> Recommendation:
    """The registered recommendation for ``potential``; a :class:`LookupError` lists the potentials that have one."""
    if registry is None:
        import contactlaws

        registry = contactlaws.registry()
    if potential not in registry.recommendations:
        known = ", ".join(sorted(registry.recommendations)) or "none (install contactlaws-reference)"
        raise LookupError(f"no recommendation for the atomistic potential {potential!r}; registered: {known}")
    return registry.recommendations[potential]
