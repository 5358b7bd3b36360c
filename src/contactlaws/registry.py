"""The law registry: plugins found through entry points, collected through pluggy.

Failures are isolated per plugin: a plugin that raises (or calls ``sys.exit``) on
import, a duplicate name, a hook implementation that matches no hook (a typo), or a
law that does not satisfy the interface is recorded as a :class:`PluginProblem`
naming the plugin, and the rest of the registry keeps working.
:func:`contactlaws.plugin_problems` lists them.

Names are owned deterministically: the project's own plugin distributions
(:data:`BUILTIN_DISTRIBUTIONS`) register first, then every other distribution in
order of (distribution, entry point) name; the first registration of a name wins
and a later one is refused and reported against the newcomer, unless its spec
says ``override=True`` (opt-in), which replaces the earlier one and is reported
as an override.
"""
from __future__ import annotations

import importlib.metadata as md
import inspect
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pluggy

from . import hookspecs
from .interface import ContactLaw, LawEvaluation
from .parameters import (LawParameters, ParameterError, ParameterSetSpec, load_parameter_file,
                         validate_parameters)


class RegistryError(LookupError):
    """A requested law, parameter set or variant is unknown or broken."""


class LawInterfaceError(TypeError):
    """A registered law does not satisfy the :class:`ContactLaw` interface."""


@dataclass(frozen=True)
class LawSpec:
    """A law driver (functional form) as registered by a plugin.

    ``factory(parameters, **options)`` returns a :class:`ContactLaw`;
    ``parameter_model`` validates its parameters; ``default_parameter_set``
    names the set used when the caller gives none.
    """

    name: str
    factory: Callable[..., ContactLaw]
    parameter_model: type[LawParameters]
    description: str = ""
    default_parameter_set: str | None = None
    plugin: str = field(default="", compare=False)
    override: bool = field(default=False, compare=False)   #: replace a law of the same name (opt-in)


@dataclass(frozen=True)
class VariantSpec:
    """A variant: ``wrap(law, **options)`` returns a modified :class:`ContactLaw`."""

    name: str
    wrap: Callable[..., ContactLaw]
    description: str = ""
    plugin: str = field(default="", compare=False)
    override: bool = field(default=False, compare=False)   #: replace a variant of the same name (opt-in)


@dataclass(frozen=True)
class MaterialSpec:
    """A shell material as registered by a plugin: ``model`` (a class, or ``"module:Class"`` imported on first
    use, so that a law plugin need not import an engine) and named ``parameter_sets`` (field -> value)."""

    name: str
    model: Any
    parameter_sets: dict[str, dict[str, float]] = field(default_factory=dict)
    description: str = ""
    plugin: str = field(default="", compare=False)
    #: keys of the sets that describe the rolled wall's geometry (e.g. :data:`contactlaws.nanotube.ROLLING_KEYS`),
    #: read by the scene builders and not passed to ``model``
    geometry_keys: tuple[str, ...] = ()


#: distributions of this project's own plugins: they register first, so their names cannot be taken
BUILTIN_DISTRIBUTIONS = ("contactlaws-paper", "contactlaws-multishell", "contactlaws-reference")


@dataclass(frozen=True)
class PluginProblem:
    plugin: str
    what: str
    error: str

    def __str__(self) -> str:
        return f"plugin {self.plugin!r}: {self.what}: {self.error}"


@dataclass
class PluginInfo:
    name: str
    distribution: str
    module: str
    laws: list[str] = field(default_factory=list)
    parameter_sets: list[str] = field(default_factory=list)
    variants: list[str] = field(default_factory=list)


class Registry:
    """Laws, parameter sets and variants from all plugins.

    ``entry_points`` overrides discovery (default: the installed distributions'
    ``contactlaws.plugins`` group); ``plugins`` are extra ``(name, module)``
    pairs registered directly (e.g. in tests or notebooks).
    """

    def __init__(self, entry_points: Iterable[md.EntryPoint] | None = None,
                 plugins: Iterable[tuple[str, Any]] = ()) -> None:
        self.pm = pluggy.PluginManager(hookspecs.PROJECT)
        self.pm.add_hookspecs(hookspecs)
        self.laws: dict[str, LawSpec] = {}
        self.parameter_sets: dict[tuple[str, str], ParameterSetSpec] = {}
        self.variants: dict[str, VariantSpec] = {}
        self.materials: dict[str, MaterialSpec] = {}
        self.recommendations: dict[str, Any] = {}          #: potential -> contactlaws.recommend.Recommendation
        self.plugins: dict[str, PluginInfo] = {}
        self.problems: list[PluginProblem] = []
        if entry_points is None:
            entry_points = md.entry_points(group=hookspecs.ENTRY_POINT_GROUP)
        loaded: list[tuple[str, Any, str]] = []

        def dist_of(ep) -> str:
            dist = getattr(ep, "dist", None)
            return dist.metadata["Name"] if dist is not None else ""

        order = sorted(entry_points, key=lambda ep: (dist_of(ep) not in BUILTIN_DISTRIBUTIONS, dist_of(ep), ep.name))
        for ep in order:
            try:
                module = ep.load()
            except (Exception, SystemExit) as exc:  # a broken plugin must not break the registry
                what = (f"called sys.exit({exc.code!r}) on import" if isinstance(exc, SystemExit)
                        else f"{type(exc).__name__}: {exc}")
                self.problems.append(PluginProblem(ep.name, f"import of {ep.value!r} failed", what))
                continue
            loaded.append((ep.name, module, dist_of(ep)))
        loaded += [(name, module, "") for name, module in plugins]
        registered = [(name, module, info) for name, module, dist in loaded
                      if (info := self._register_plugin(name, module, dist)) is not None]
        # laws of all plugins first, then variants and parameter sets, so that a plugin may add
        # sets for another plugin's law whatever order the distributions are discovered in
        for hook in ("contactlaws_laws", "contactlaws_variants", "contactlaws_parameter_sets", "contactlaws_materials",
                     "contactlaws_recommendations"):
            for name, module, info in registered:
                self._collect(name, module, info, hooks=(hook,))

    # -- registration -------------------------------------------------------
    def _register_plugin(self, name: str, module: Any, dist: str) -> PluginInfo | None:
        if name in self.plugins:
            self.problems.append(PluginProblem(name, "registration", "a plugin of this name is already registered"))
            return None
        try:
            self.pm.register(module, name=name)
        except Exception as exc:
            self.problems.append(PluginProblem(name, "registration", f"{type(exc).__name__}: {exc}"))
            return None
        info = PluginInfo(name, dist, getattr(module, "__name__", repr(module)))
        self.plugins[name] = info
        self._check_hook_names(name, module)
        return info

    def _check_hook_names(self, plugin: str, module: Any) -> None:
        """A ``@hookimpl`` or a ``contactlaws_*`` function that matches no hook registers nothing: report it."""
        import difflib

        specs = [n for n in dir(hookspecs) if n.startswith("contactlaws_")]
        marker = f"{hookspecs.PROJECT}_impl"
        for attr in dir(module):
            if attr in specs or attr.startswith("__"):
                continue
            obj = getattr(module, attr, None)
            if callable(obj) and (hasattr(obj, marker) or attr.startswith("contactlaws_")):
                near = difflib.get_close_matches(attr, specs, n=1)
                hint = f"; did you mean {near[0]!r}?" if near else f"; the hooks are {specs}"
                self.problems.append(PluginProblem(plugin, f"hook implementation {attr!r}",
                                                   f"matches no contactlaws hook and registers nothing{hint}"))
        for attr in specs:
            obj = getattr(module, attr, None)
            if callable(obj) and not hasattr(obj, marker):
                self.problems.append(PluginProblem(plugin, f"hook {attr!r}", "is not marked @contactlaws.hookimpl "
                                                   "and registers nothing"))

    def _call(self, plugin: str, module: Any, hook: str) -> list:
        """The plugin's implementation of ``hook``, called through the plugin manager."""
        impls = [i for i in getattr(self.pm.hook, hook).get_hookimpls() if i.plugin_name == plugin]
        if not impls:
            return []
        try:
            items = impls[0].function()
        except Exception as exc:
            self.problems.append(PluginProblem(plugin, f"hook {hook}() raised", f"{type(exc).__name__}: {exc}"))
            return []
        if items is None:
            return []
        if not isinstance(items, (list, tuple)):
            self.problems.append(PluginProblem(plugin, f"hook {hook}()", f"must return a list, got {type(items).__name__}"))
            return []
        return list(items)

    def _collect(self, plugin: str, module: Any, info: PluginInfo,
                 hooks: tuple[str, ...] = ("contactlaws_laws", "contactlaws_variants",
                                           "contactlaws_parameter_sets")) -> None:
        if "contactlaws_laws" in hooks:
            for spec in self._call(plugin, module, "contactlaws_laws"):
                self.add_law(spec, plugin=plugin, info=info)
        if "contactlaws_variants" in hooks:
            for spec in self._call(plugin, module, "contactlaws_variants"):
                self.add_variant(spec, plugin=plugin, info=info)
        if "contactlaws_parameter_sets" in hooks:
            for spec in self._call(plugin, module, "contactlaws_parameter_sets"):
                self.add_parameter_set(spec, plugin=plugin, info=info)
        if "contactlaws_materials" in hooks:
            for spec in self._call(plugin, module, "contactlaws_materials"):
                self.add_material(spec, plugin=plugin)
        if "contactlaws_recommendations" in hooks:
            for rec in self._call(plugin, module, "contactlaws_recommendations"):
                self.add_recommendation(rec, plugin=plugin)

    def add_recommendation(self, rec: Any, *, plugin: str = "user") -> None:
        """Register what to use for an atomistic potential (:func:`contactlaws.recommend.register`)."""
        from .recommend import register

        if (why := register(self, rec, plugin)) is not None:
            self.problems.append(PluginProblem(plugin, f"recommendation for {getattr(rec, 'potential', rec)!r}", why))

    def add_material(self, spec: MaterialSpec, *, plugin: str = "user") -> None:
        """Register a shell material. A second one of the same name and model adds its parameter sets (a set name
        taken already is reported); one of the same name and another model is reported and ignored."""
        if not isinstance(spec, MaterialSpec) or not isinstance(spec.name, str) or not spec.name:
            self.problems.append(PluginProblem(plugin, "material", f"expected a MaterialSpec with a name, got "
                                               f"{spec!r}"))
            return
        if spec.name in self.materials:
            old = self.materials[spec.name]
            taken = sorted(set(spec.parameter_sets) & set(old.parameter_sets))
            if spec.model != old.model or taken:
                why = f"its sets {taken} are taken" if spec.model == old.model else f"another model ({old.model!r})"
                self.problems.append(PluginProblem(plugin, f"material {spec.name!r}", f"already registered by plugin "
                                                   f"{old.plugin!r} with {why}; this one is ignored"))
            else:
                old.parameter_sets.update(spec.parameter_sets)
                self.materials[spec.name] = replace(old, geometry_keys=tuple(dict.fromkeys(
                    old.geometry_keys + tuple(spec.geometry_keys))))
            return
        self.materials[spec.name] = replace(spec, plugin=plugin, parameter_sets=dict(spec.parameter_sets))

    def add_law(self, spec: LawSpec, *, plugin: str = "user", info: PluginInfo | None = None,
                strict: bool = False) -> None:
        """Register a law driver; problems are recorded (or raised if ``strict``)."""
        try:
            if not isinstance(spec, LawSpec):
                raise LawInterfaceError(f"expected a LawSpec, got {type(spec).__name__}")
            check_law_spec(spec)
            if spec.name in self.laws:
                other = self.laws[spec.name].plugin
                if not spec.override:
                    raise RegistryError(f"law {spec.name!r} is already registered by plugin {other!r} (set "
                                        "override=True in the LawSpec to replace it on purpose)")
                self._override(plugin, f"law {spec.name!r}", other)
        except (LawInterfaceError, RegistryError) as exc:
            self._problem(plugin, f"law {getattr(spec, 'name', spec)!r}", exc, strict)
            return
        self.laws[spec.name] = _with_plugin(spec, plugin)
        if info is not None:
            info.laws.append(spec.name)

    def add_variant(self, spec: VariantSpec, *, plugin: str = "user", info: PluginInfo | None = None,
                    strict: bool = False) -> None:
        try:
            if not isinstance(spec, VariantSpec) or not callable(spec.wrap):
                raise LawInterfaceError(f"expected a VariantSpec with a callable wrap, got {spec!r}")
            if spec.name in self.variants:
                if not spec.override:
                    raise RegistryError(f"variant {spec.name!r} is already registered by plugin "
                                        f"{self.variants[spec.name].plugin!r} (set override=True in the VariantSpec "
                                        "to replace it on purpose)")
                self._override(plugin, f"variant {spec.name!r}", self.variants[spec.name].plugin)
        except (LawInterfaceError, RegistryError) as exc:
            self._problem(plugin, f"variant {getattr(spec, 'name', spec)!r}", exc, strict)
            return
        self.variants[spec.name] = _with_plugin(spec, plugin)
        if info is not None:
            info.variants.append(spec.name)

    def add_parameter_set(self, spec: ParameterSetSpec, *, plugin: str = "user",
                          info: PluginInfo | None = None, strict: bool = False) -> None:
        """Register a named parameter set; its values are validated now."""
        try:
            if not isinstance(spec, ParameterSetSpec):
                raise LawInterfaceError(f"expected a ParameterSetSpec, got {type(spec).__name__}")
            if spec.law not in self.laws:
                raise RegistryError(f"parameter set {spec.name!r} is for unknown law {spec.law!r}")
            validate_parameters(self.laws[spec.law].parameter_model, spec.values,
                                where=f"parameter set {spec.name!r} of law {spec.law!r}")
            key = (spec.law, spec.name)
            if key in self.parameter_sets:
                if not getattr(spec, "override", False):
                    raise RegistryError(f"parameter set {spec.name!r} of law {spec.law!r} is already "
                                        f"registered by plugin {self.parameter_sets[key].plugin!r} (set "
                                        "override=True in the ParameterSetSpec to replace it on purpose)")
                self._override(plugin, f"parameter set {spec.name!r} of law {spec.law!r}",
                               self.parameter_sets[key].plugin)
        except (LawInterfaceError, RegistryError, ParameterError) as exc:
            self._problem(plugin, f"parameter set {getattr(spec, 'name', spec)!r}", exc, strict)
            return
        self.parameter_sets[key] = _with_plugin(spec, spec.plugin or plugin)
        if info is not None:
            info.parameter_sets.append(f"{spec.law}:{spec.name}")

    def _override(self, plugin: str, what: str, other: str) -> None:
        self.problems.append(PluginProblem(plugin, what, f"overrides the registration of plugin {other!r} "
                                                         "(opt-in: override=True)"))

    def _problem(self, plugin: str, what: str, exc: Exception, strict: bool) -> None:
        if strict:
            raise exc
        self.problems.append(PluginProblem(plugin, what, str(exc)))

    # -- lookup ---------------------------------------------------------------
    def law_spec(self, name: str) -> LawSpec:
        try:
            return self.laws[name]
        except KeyError:
            known = ", ".join(sorted(self.laws)) or "none (is the plugin package installed? see README)"
            raise RegistryError(f"unknown law {name!r}; registered laws: {known}") from None

    def parameter_set(self, law: str, name: str) -> ParameterSetSpec:
        try:
            return self.parameter_sets[(law, name)]
        except KeyError:
            known = ", ".join(sorted(n for (l, n) in self.parameter_sets if l == law)) or "none"
            raise RegistryError(f"unknown parameter set {name!r} for law {law!r}; known: {known}") from None

    def build(self, name: str, parameters: Any = None, variants: Iterable[str] | str = (),
              **options: Any) -> ContactLaw:
        """Instantiate a law (see :func:`contactlaws.get_law`)."""
        spec = self.law_spec(name)
        set_name: str | None
        if parameters is None:
            if spec.default_parameter_set is None:
                raise RegistryError(f"law {name!r} has no default parameter set; pass parameters=")
            parameters = spec.default_parameter_set
        if isinstance(parameters, str) and (name, parameters) not in self.parameter_sets \
                and parameters.endswith((".toml", ".json")):
            file_spec = load_parameter_file(parameters)
            if file_spec.law != name:
                raise ParameterError(f"parameter file {parameters!r} is for law {file_spec.law!r}, not {name!r}")
            set_name, values = file_spec.name, file_spec.values
            known = self.parameter_sets.get((name, file_spec.name))
            if known is not None:
                same = (validate_parameters(spec.parameter_model, known.values, where="") ==
                        validate_parameters(spec.parameter_model, values, where=f"parameter file {parameters!r}"))
                if not same:       # never recorded as the registered set whose name it borrows
                    set_name = f"{file_spec.name} (file {parameters}; not the registered set of that name)"
        elif isinstance(parameters, str):
            pset = self.parameter_set(name, parameters)
            set_name, values = pset.name, pset.values
        else:
            set_name, values = None, parameters
        model = validate_parameters(spec.parameter_model, values, where=f"law {name!r}")
        variant_names = (variants,) if isinstance(variants, str) else tuple(variants)
        twice = sorted({v for v in variant_names if variant_names.count(v) > 1})
        if twice:
            raise RegistryError(f"variant(s) {twice} listed more than once: each variant is applied once")
        variant_specs = []
        for v in variant_names:
            if v not in self.variants:
                known = ", ".join(sorted(self.variants)) or "none"
                raise RegistryError(f"unknown variant {v!r}; registered variants: {known}")
            variant_specs.append(self.variants[v])
        below = options.pop("below_limit", "warn")
        try:
            law = spec.factory(model, below_limit=below, **options)
        except TypeError as exc:
            raise RegistryError(f"law {name!r} (plugin {spec.plugin!r}) rejected options {sorted(options)}: {exc}") from None
        _stamp(law, spec, set_name)
        for vspec in variant_specs:
            law = vspec.wrap(law)
            law.variants = law.variants + (vspec.name,)
        check_law_instance(law, plugin=spec.plugin)
        return law


def _with_plugin(spec: Any, plugin: str) -> Any:
    return replace(spec, plugin=plugin)


def _stamp(law: ContactLaw, spec: LawSpec, set_name: str | None) -> None:
    if not isinstance(law, ContactLaw):
        raise LawInterfaceError(f"law {spec.name!r} of plugin {spec.plugin!r}: factory returned "
                                f"{type(law).__name__}, not a ContactLaw")
    law.name = spec.name
    law.parameter_set = set_name
    law.plugin = spec.plugin


def check_law_spec(spec: LawSpec) -> None:
    """Static checks of a law spec; raises :class:`LawInterfaceError`."""
    if not isinstance(spec.name, str) or not spec.name or any(c.isspace() for c in spec.name):
        raise LawInterfaceError(f"law name must be a non-empty string without spaces, got {spec.name!r}")
    if not callable(spec.factory):
        raise LawInterfaceError(f"law {spec.name!r}: factory is not callable")
    if inspect.isclass(spec.factory) and not issubclass(spec.factory, ContactLaw):
        raise LawInterfaceError(f"law {spec.name!r}: {spec.factory.__name__} does not subclass contactlaws.ContactLaw")
    if inspect.isclass(spec.factory) and inspect.isabstract(spec.factory):
        missing = ", ".join(sorted(spec.factory.__abstractmethods__))
        raise LawInterfaceError(f"law {spec.name!r}: {spec.factory.__name__} does not implement {missing}")
    if not (inspect.isclass(spec.parameter_model) and issubclass(spec.parameter_model, LawParameters)):
        raise LawInterfaceError(f"law {spec.name!r}: parameter_model must subclass contactlaws.LawParameters")


def check_law_instance(law: ContactLaw, plugin: str | None = None) -> None:
    """Smoke-test the interface on a small batch: shapes, dtypes, finiteness."""
    from .interface import FIELDS

    who = f"law {law.name!r} (plugin {plugin or law.plugin!r})"
    gap = np.array([[0.34, 0.01, 0.02], [0.36, 0.05, -0.03]])
    fields = {}
    for f in law.required_fields:
        if f not in FIELDS:
            raise LawInterfaceError(f"{who} requires unknown field {f!r}; known: {sorted(FIELDS)}")
        fields[f] = np.full(2, sum(FIELDS[f][2]) / 2)
    try:
        ev = law.evaluate(gap, 2, **fields)
    except Exception as exc:
        raise LawInterfaceError(f"{who}: evaluate() raised {type(exc).__name__}: {exc}") from exc
    if not isinstance(ev, LawEvaluation):
        raise LawInterfaceError(f"{who}: evaluate() must return a LawEvaluation, got {type(ev).__name__}")
    for attr, shape in (("energy", (2,)), ("traction", (2, 3)), ("tangent", (2, 3, 3))):
        arr = getattr(ev, attr)
        if not isinstance(arr, np.ndarray) or arr.shape != shape or arr.dtype != np.float64:
            raise LawInterfaceError(f"{who}: {attr} must be a float64 array of shape {shape}, got "
                                    f"{getattr(arr, 'dtype', type(arr))} {getattr(arr, 'shape', '')}")
        if not np.all(np.isfinite(arr)):
            raise LawInterfaceError(f"{who}: {attr} is not finite at a nominal gap")
