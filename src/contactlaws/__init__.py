"""contactlaws: interlayer contact laws for graphene sheets and nanotubes.

One interface for many laws (``get_law(...).evaluate(gap, order)``), laws and
their parameter sets registered by plugins through the ``contactlaws.plugins``
entry-point group, contact kinematics on cylinders, rigid-tube results and
result archives. Specification: Mokhalingam, Gupta & Sauer, Phys. Rev. B 109,
035435 (2024); equation labels such as (Psif) refer to that paper.
"""
from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from . import forms
from .hookspecs import ENTRY_POINT_GROUP, hookimpl
from .interface import (CONSERVATIVE_GAP_MIN, FIELDS, ConservativeRangeWarning, ContactLaw, GapError,
                        LawEvaluation, LawOutputError, OrderError, reduce_periodic)
from .parameters import (Finite, HexagonalLatticeParameters, LawParameters, ParameterError, ParameterSetSpec, PositiveFinite,
                         load_parameter_file, package_parameter_sets, quantity)
from .recommend import Recommendation, recommend
from .registry import (LawInterfaceError, LawSpec, MaterialSpec, PluginProblem, Registry, RegistryError,
                       VariantSpec)

from ._version import package_version as _package_version

__version__ = _package_version()  #: the installed graphene-contact distribution's version

__all__ = [
    "__version__", "available_laws", "available_parameter_sets", "available_variants", "get_law", "registry",
    "reset_registry", "register_parameter_set", "plugin_problems", "describe", "recommend", "Recommendation",
    "ContactLaw", "LawEvaluation", "LawParameters", "HexagonalLatticeParameters", "LawSpec", "VariantSpec", "MaterialSpec", "ParameterSetSpec",
    "Registry", "RegistryError", "LawInterfaceError", "ParameterError", "GapError", "OrderError", "LawOutputError",
    "ConservativeRangeWarning", "PluginProblem", "FIELDS", "CONSERVATIVE_GAP_MIN", "ENTRY_POINT_GROUP",
    "hookimpl", "quantity", "forms", "PositiveFinite", "Finite", "reduce_periodic", "load_parameter_file",
    "package_parameter_sets",
]

_REGISTRY: Registry | None = None


def registry() -> Registry:
    """The process-wide registry, built from the installed plugins on first use."""
    global _REGISTRY
    if _REGISTRY is None:
        _REGISTRY = Registry()
    return _REGISTRY


def reset_registry(new: Registry | None = None) -> Registry:
    """Rebuild (or replace) the process-wide registry, e.g. after installing a plugin."""
    global _REGISTRY
    _REGISTRY = new if new is not None else Registry()
    return _REGISTRY


def available_laws() -> list[str]:
    """Names of all registered laws."""
    return sorted(registry().laws)


def available_parameter_sets(law: str | None = None) -> list[str]:
    """Names of registered parameter sets (``law:name`` when ``law`` is None)."""
    keys = registry().parameter_sets
    if law is None:
        return sorted(f"{l}:{n}" for (l, n) in keys)
    registry().law_spec(law)
    return sorted(n for (l, n) in keys if l == law)


def available_variants() -> list[str]:
    """Names of registered variants (e.g. ``curvature``, ``strain``)."""
    return sorted(registry().variants)


def plugin_problems() -> list[PluginProblem]:
    """Problems met while loading plugins (each names its plugin)."""
    return list(registry().problems)


def get_law(name: str, parameters: Any = None, variants: Iterable[str] | str = (), **options: Any) -> ContactLaw:
    """Build a registered law.

    Parameters
    ----------
    name
        A law name from :func:`available_laws`.
    parameters
        A registered set name (e.g. ``"LJ"``), a path to a TOML/JSON parameter
        file, a mapping of values, or a parameter model instance. Default: the
        law's default set.
    variants
        Registered variant names applied in order, e.g. ``("curvature",)``.
    options
        ``below_limit`` ("warn", "error", "ignore") for gaps below the
        conservative limit, and driver-specific options.
    """
    return registry().build(name, parameters, variants, **options)


def register_parameter_set(law: str, name: str, values: Any, source: str, description: str = "") -> None:
    """Register a user parameter set in code (validated now; errors name the field)."""
    spec = ParameterSetSpec(law=law, name=name, values=dict(values), source=source, description=description)
    registry().add_parameter_set(spec, plugin="user", strict=True)


def describe() -> dict[str, Any]:
    """Everything registered, as plain data (for the CLI and for programs)."""
    reg = registry()
    return {
        "laws": {n: {"description": s.description, "plugin": s.plugin,
                     "default_parameter_set": s.default_parameter_set} for n, s in sorted(reg.laws.items())},
        "parameter_sets": {f"{l}:{n}": {"source": s.source, "plugin": s.plugin, "values": s.values,
                                        "description": s.description}
                           for (l, n), s in sorted(reg.parameter_sets.items())},
        "variants": {n: {"description": s.description, "plugin": s.plugin} for n, s in sorted(reg.variants.items())},
        "plugins": {n: {"distribution": p.distribution, "module": p.module, "laws": p.laws,
                        "parameter_sets": p.parameter_sets, "variants": p.variants}
                    for n, p in sorted(reg.plugins.items())},
        "problems": [str(p) for p in reg.problems],
    }

from . import _moved  # noqa: E402  (after the public names: the aliases of the moved modules)

_moved.install()


def __getattr__(name: str):
    """``from contactlaws import fidelity`` (and the other moved modules): the new module, with a warning."""
    new = _moved.new_name(f"{__name__}.{name}")
    if new is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib

    _moved.warn(f"{__name__}.{name}", new)
    module = importlib.import_module(new)
    globals()[name] = module                     # warned once
    return module
