"""The plugin contract (pluggy hook specifications).

A plugin is a module (or object) with functions marked ``@contactlaws.hookimpl``
and named after these specifications; it is found through the entry-point
group :data:`ENTRY_POINT_GROUP` of an installed distribution::

    [project.entry-points."contactlaws.plugins"]
    mylaw = "mypackage.plugin"

Every hook returns a list of specs; the registry records which plugin
registered what, so errors name the plugin. Built-in laws use exactly this path.
"""
from __future__ import annotations

import pluggy

PROJECT = "contactlaws"
ENTRY_POINT_GROUP = "contactlaws.plugins"

hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


@hookspec
def contactlaws_laws() -> list:
    """Return a list of :class:`contactlaws.LawSpec`: the law drivers (functional forms)."""


@hookspec
def contactlaws_parameter_sets() -> list:
    """Return a list of :class:`contactlaws.ParameterSetSpec`: named parameter sets for laws."""


@hookspec
def contactlaws_variants() -> list:
    """Return a list of :class:`contactlaws.VariantSpec`: wrappers that modify any law."""


@hookspec
def contactlaws_recommendations() -> list:
    """Return a list of :class:`contactlaws.recommend.Recommendation`: for an atomistic potential, the law, set,
    variants and shell material calibrated to it (names of registered things)."""


@hookspec
def contactlaws_materials() -> list:
    """Return a list of :class:`contactlaws.MaterialSpec`: shell materials (a model class and named parameter
    sets) for the engines, e.g. a sheet's membrane and bending constants."""
