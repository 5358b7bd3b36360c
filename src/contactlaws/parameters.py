"""Parameter sets: pydantic models with units, validated on construction.

A law's parameter model subclasses :class:`LawParameters`; each field states its
unit in ``json_schema_extra={"units": ...}``. Named sets (e.g. the paper's
``LJ``, ``KC``, ``Lebedeva``) are registered by plugins as
:class:`ParameterSetSpec`; users add their own in code
(:func:`contactlaws.register_parameter_set`) or from a TOML/JSON file
(:func:`load_parameter_file`).
"""
from __future__ import annotations

import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError

#: A finite, strictly positive float (lengths, stiffnesses, amplitudes).
PositiveFinite = Annotated[float, Field(gt=0.0, allow_inf_nan=False)]
#: Any finite float.
Finite = Annotated[float, Field(allow_inf_nan=False)]


def quantity(units: str, description: str, **kwargs: Any) -> Any:
    """A model field with a unit and a description."""
    return Field(description=f"{description} [{units}]", json_schema_extra={"units": units}, **kwargs)


class LawParameters(BaseModel):
    """Base of every law's parameter model (frozen, unknown keys rejected)."""

    model_config = ConfigDict(frozen=True, extra="forbid")


class HexagonalLatticeParameters(LawParameters):
    """Base of parameter models of laws on the graphene lattice: ``a_cc`` and the periods."""

    a_cc: PositiveFinite = quantity("nm", "C-C bond length", default=0.1397)

    @property
    def l_a(self) -> float:
        """Armchair lattice period ``3 a_cc`` [nm] (Table potential_param)."""
        return 3.0 * self.a_cc

    @property
    def l_z(self) -> float:
        """Zigzag lattice period ``sqrt(3) a_cc`` [nm] (Table potential_param)."""
        return 3.0 ** 0.5 * self.a_cc


class ParameterError(ValueError):
    """A parameter set failed validation; the message names the field."""


@dataclass(frozen=True)
class ParameterSetSpec:
    """A named parameter set for a law, as registered by a plugin.

    ``values`` are validated against the law's parameter model when the set
    is registered; ``source`` is the citation (paper, table, scan file).
    """

    law: str
    name: str
    values: dict[str, Any]
    source: str
    description: str = ""
    plugin: str = field(default="", compare=False)
    override: bool = field(default=False, compare=False)   #: replace a set of the same law and name (opt-in)


def describe_validation_error(exc: ValidationError, with_input: bool = True) -> str:
    """``field.path: message (got ...)`` for every error, joined by semicolons."""
    lines = []
    for err in exc.errors():
        loc = ".".join(str(p) for p in err["loc"]) or "(root)"
        lines.append(f"{loc}: {err['msg']}" + (f" (got {err.get('input')!r})" if with_input else ""))
    return "; ".join(lines)


def validate_parameters(model: type[LawParameters], values: Any, *, where: str) -> LawParameters:
    """Validate ``values`` against ``model``; a clear :class:`ParameterError` names the field."""
    if isinstance(values, model):
        return values
    if isinstance(values, BaseModel):
        values = values.model_dump()
    try:
        return model.model_validate(values)
    except ValidationError as exc:
        raise ParameterError(f"invalid parameters for {where}: {describe_validation_error(exc)}") from None


def load_parameter_file(path: str | Path) -> ParameterSetSpec:
    """Read a parameter set from TOML or JSON.

    The file has top-level keys ``law``, ``name``, ``source`` (and optional
    ``description``) and a table ``values``::

        law = "mgs2024"
        name = "my-fit"
        source = "my DFT scan, 2026"
        [values]
        p01 = 5.8
        g01 = 0.338
        p02 = 4.0e6
        g02 = 0.019
    """
    path = Path(path)
    if not path.is_file():
        raise ParameterError(f"parameter file {str(path)!r} does not exist")
    text = path.read_text()
    try:
        data = json.loads(text) if path.suffix == ".json" else tomllib.loads(text)
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ParameterError(f"cannot parse parameter file {str(path)!r}: {exc}") from None
    missing = [k for k in ("law", "name", "values") if k not in data]
    if missing:
        raise ParameterError(f"parameter file {str(path)!r} lacks key(s) {missing}")
    if not isinstance(data["values"], dict):
        raise ParameterError(f"parameter file {str(path)!r}: 'values' must be a table")
    return ParameterSetSpec(law=str(data["law"]), name=str(data["name"]), values=dict(data["values"]),
                            source=str(data.get("source", str(path))),
                            description=str(data.get("description", "")), plugin=f"file:{path}")


def package_parameter_sets(package: str, folder: str = "parameter_sets") -> list[ParameterSetSpec]:
    """Every ``*.toml`` parameter file in the folder ``folder`` of the installed ``package`` (a plugin's sets,
    for its ``contactlaws_parameter_sets`` hook), in file-name order."""
    from importlib import resources

    out = []
    entries = sorted((resources.files(package) / folder).iterdir(), key=lambda e: e.name)
    for entry in entries:
        if entry.name.endswith(".toml"):
            with resources.as_file(entry) as path:
                out.append(load_parameter_file(path))
    return out
