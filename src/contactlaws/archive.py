"""Result archives: labeled xarray datasets written atomically to netCDF4.

The schema (documented in ``docs/archive-schema.md``) is shared by every fidelity
(closed form, rigid quadrature, shell FE, atomistic), so that results can be
compared by variable name:

* every data variable and coordinate carries ``units`` and ``long_name``;
* the dataset attributes carry provenance: ``schema`` and ``schema_version``,
  ``producer`` (package and version), ``created`` (UTC, ISO 8601), ``fidelity``,
  and, where a contact law was used, ``law``, ``parameter_set``,
  ``parameters`` (JSON of the values with units), ``variants``.

Lists are variables on their own dimension (:func:`with_list`, read back by :func:`list_of`); only nested
provenance (mappings such as the parameters or the scene) is stored as JSON text in attributes
(``attrs_json`` reads it back).
"""
from __future__ import annotations

import contextlib
import contextvars
import datetime as _dt
import json
import os
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from ._version import package_version  # noqa: F401  (re-exported: archive.package_version)

SCHEMA = "graphene-contact-results"
#: 1.1: lists (simplifications, warnings, run_warnings, radii, residuals, cells, ...) are variables, not JSON text
SCHEMA_VERSION = "1.1"

#: Standard variable names and their units, shared by all producers.
STANDARD_VARIABLES: dict[str, tuple[str, str]] = {
    # name: (units, long_name)
    "u": ("nm", "axial displacement of the inner tube relative to the outer tube"),
    "phi": ("rad", "rotation of the inner tube relative to the outer tube about +e1"),
    "pullout_force": ("nN", "axial interlayer force resisting pull-out, P = dPi/du"),
    "twisting_moment": ("nN nm", "axial interlayer moment resisting twist, M = dPi/dphi"),
    "s": ("nm", "sliding distance along the path"),
    "sliding_traction": ("nN/nm^2", "tangential traction along the sliding direction"),
    "interaction_energy": ("nN nm", "total interlayer energy Pi"),
    "energy": ("nN/nm", "interlayer energy per reference area Psi"),
    "traction": ("nN/nm^2", "traction t = -dPsi/dg"),
    "tangent": ("nN/nm^3", "tangent dt/dg"),
    "g_n": ("nm", "normal gap"),
    "g_a": ("nm", "tangential gap along the armchair direction"),
    "g_z": ("nm", "tangential gap along the zigzag direction"),
    "pressure": ("nN/nm^2", "contact pressure p"),
    "t1": ("nN/nm^2", "axial contact traction t^1"),
    "t2": ("nN/nm^2", "circumferential contact traction t^2"),
    "wall_time": ("s", "wall-clock time"),
}


class ArchiveError(ValueError):
    """A dataset does not follow the archive schema."""


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat()


def provenance(fidelity: str, law: Any | None = None, **extra: Any) -> dict[str, Any]:
    """Provenance attributes for a result dataset.

    ``law`` is a :class:`contactlaws.ContactLaw` (its name, parameter set,
    parameter values and variants are recorded). ``extra`` values that are not
    strings or numbers are stored as JSON.
    """
    attrs: dict[str, Any] = {
        "schema": SCHEMA,
        "schema_version": SCHEMA_VERSION,
        "producer": f"graphene-contact {package_version()}",
        "created": _now(),
        "fidelity": fidelity,
    }
    if law is not None:
        attrs.update(law.provenance())
    for key, value in extra.items():
        attrs[key] = _attr_value(value)
    return attrs


def _attr_value(value: Any) -> Any:
    if isinstance(value, (str, int, float, np.integer, np.floating)) and not isinstance(value, bool):
        return value
    if isinstance(value, bool):
        return int(value)
    return json.dumps(value, default=_json_default, sort_keys=True)


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.integer, np.floating)):
        return obj.item()
    if hasattr(obj, "model_dump"):
        return obj.model_dump(mode="json")
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"cannot store {type(obj).__name__} in archive attributes")


def attrs_json(ds: xr.Dataset, key: str) -> Any:
    """Read back an attribute that was stored as JSON text."""
    return json.loads(ds.attrs[key])


def with_list(ds: xr.Dataset, name: str, values: Any, *, dim: str, long_name: str,
              units: str = "1", by: str | None = None) -> xr.Dataset:
    """``ds`` with a list stored as the variable ``name`` on its own dimension ``dim`` (not as JSON text).

    Text lists become text variables (written as fixed-length characters); numbers become float
    variables with ``units``. With ``by`` (a dimension of ``ds``), ``values`` maps each label of
    ``by`` to its list and the variable is ``(by, dim)``, shorter lists padded with ``""`` or NaN."""
    if by is None:
        rows, labels = [list(values)], None
    else:
        labels = [str(x) for x in ds[by].values]
        rows = [list(values.get(label, ())) for label in labels]
    text = any(isinstance(x, str) for row in rows for x in row) or not any(rows)
    width = max((len(row) for row in rows), default=0)
    pad = "" if text else np.nan
    table = np.array([row + [pad] * (width - len(row)) for row in rows],
                     dtype=str if text else float).reshape(len(rows), width)
    attrs = {"long_name": long_name, "units": units if not text else "1"}
    data = (((by, dim), table) if by is not None else ((dim,), table[0]))
    out = ds.drop_vars(name, errors="ignore")
    out.attrs = {k: v for k, v in ds.attrs.items() if k != name}
    return out.assign({name: (*data, attrs)})


def list_of(ds: xr.Dataset, name: str, **sel: Any) -> list[Any]:
    """The list ``name`` of a result: its variable (see :func:`with_list`; ``sel`` picks one row, e.g.
    ``fidelity="rigid"``), without the padding; archives of schema 1.0 before lists were variables kept
    it as JSON text in an attribute, which is read too. Missing: ``[]``."""
    if name in ds.variables:
        values = ds[name].sel(sel).values.ravel().tolist() if sel else ds[name].values.ravel().tolist()
        return [v for v in values if not (v == "" or (isinstance(v, float) and np.isnan(v)))]
    if name in ds.attrs:
        value = ds.attrs[name]
        return list(json.loads(value) if isinstance(value, str) else np.atleast_1d(value).tolist())
    return []


def annotate(ds: xr.Dataset, units: Mapping[str, str] | None = None,
             long_names: Mapping[str, str] | None = None) -> xr.Dataset:
    """Fill in ``units``/``long_name`` from the standard table or the given maps."""
    units = dict(units or {})
    long_names = dict(long_names or {})
    for name in list(ds.data_vars) + list(ds.coords):
        var = ds[name]
        std = STANDARD_VARIABLES.get(str(name))
        if "units" not in var.attrs:
            if name in units:
                var.attrs["units"] = units[name]
            elif std:
                var.attrs["units"] = std[0]
        if "long_name" not in var.attrs:
            if name in long_names:
                var.attrs["long_name"] = long_names[name]
            elif std:
                var.attrs["long_name"] = std[1]
    return ds


def validate(ds: xr.Dataset) -> None:
    """Raise :class:`ArchiveError` naming every variable that breaks the schema."""
    problems = []
    for name in list(ds.data_vars) + list(ds.coords):
        attrs = ds[name].attrs
        for key in ("units", "long_name"):
            if key not in attrs:
                problems.append(f"variable {name!r} has no {key!r} attribute")
    for key in ("schema", "schema_version", "producer", "created", "fidelity"):
        if key not in ds.attrs:
            problems.append(f"dataset has no {key!r} attribute (use contactlaws.archive.provenance)")
    if problems:
        raise ArchiveError("; ".join(problems))


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _temporaries(path: Path) -> list[Path]:
    return sorted(path.parent.glob(f".{path.name}.*.tmp"))


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:            # another user's live process
        return True
    return True


_RECORD: contextvars.ContextVar[list[str] | None] = contextvars.ContextVar("run_warnings", default=None)


@contextlib.contextmanager
def recording_warnings():
    """Record every warning shown inside the block (it is still shown), so that :func:`write` stores the
    run's warnings in every archive it writes there (attribute ``run_warnings``, JSON list). The command
    lines run each command inside it."""
    seen: list[str] = []
    token = _RECORD.set(seen)
    original = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        seen.append(f"{category.__name__}: {message}")
        original(message, category, filename, lineno, file, line)

    warnings.showwarning = show
    try:
        yield seen
    finally:
        warnings.showwarning = original
        _RECORD.reset(token)


def check_target(path: str | os.PathLike[str]) -> Path:
    """Check before a run that an archive can be written to ``path`` (creating its directory); raises
    :class:`ArchiveError` naming the path and the reason, so that a long run does not end unable to save."""
    path = Path(path)
    if path.is_dir():
        raise ArchiveError(f"output {str(path)!r} is a directory, not a file name")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ArchiveError(f"output {str(path)!r}: cannot create its directory: {exc.strerror or exc}") from None
    if not os.access(path.parent, os.W_OK | os.X_OK):
        raise ArchiveError(f"output {str(path)!r}: directory {str(path.parent)!r} is not writable")
    if path.exists() and not os.access(path, os.W_OK):
        raise ArchiveError(f"output {str(path)!r} exists and is not writable")
    return path


#: the CF conventions version the archives follow, its global attributes, and the paper every archive cites
CONVENTIONS = "CF-1.8"
CF_GLOBAL_ATTRIBUTES = ("Conventions", "title", "source", "history", "references")
REFERENCES = ("Mokhalingam, Gupta & Sauer, A continuum contact model for friction between graphene sheets that "
              "accounts for surface anisotropy and curvature, Phys. Rev. B 109, 035435 (2024), "
              "doi:10.1103/PhysRevB.109.035435")


def cf_conventions(ds: xr.Dataset) -> tuple[xr.Dataset, dict[str, dict[str, Any]]]:
    """A shallow copy of ``ds`` with the CF-1.8 global attributes (``Conventions``, ``title``, ``source``,
    ``history`` with the producing command line, ``references``) and the encoding that writes it by CF's rules:
    text as fixed-length character arrays without ``units``, no fill value on coordinates. The
    schema's own attributes stay as they are."""
    import shlex
    import sys

    out = ds.copy(deep=False)
    out.attrs = dict(ds.attrs)
    fidelity = out.attrs.get("fidelity", "")
    subject = out.attrs.get("scene") if isinstance(out.attrs.get("scene"), str) and len(
        str(out.attrs.get("scene"))) < 80 else out.attrs.get("tube_pair", "")
    out.attrs.setdefault("Conventions", CONVENTIONS)
    out.attrs.setdefault("title", f"graphene-contact {fidelity} result" + (f": {subject}" if subject else ""))
    out.attrs.setdefault("source", f"{out.attrs.get('producer', 'graphene-contact ' + package_version())}"
                                   + (f", fidelity {fidelity}" if fidelity else ""))
    out.attrs.setdefault("references", REFERENCES)
    command = shlex.join([os.path.basename(sys.argv[0] or "python"), *sys.argv[1:]])
    line = f"{_now()} written by {command}"
    out.attrs["history"] = f"{out.attrs['history']}\n{line}" if out.attrs.get("history") else line
    encoding: dict[str, dict[str, Any]] = {}
    for name in list(out.variables):
        var = out[name]
        if var.dtype.kind in "OUS":
            var.attrs = {k: v for k, v in var.attrs.items() if k != "units"}      # text has no unit
            encoding[str(name)] = {"dtype": "S1"}                                 # fixed-length characters
        elif name in out.coords:
            encoding[str(name)] = {"_FillValue": None}
    return out, encoding


def write(ds: xr.Dataset, path: str | os.PathLike[str]) -> Path:
    """Validate and write ``ds`` to netCDF4 atomically.

    The data go to a hidden temporary file ``.<name>.<pid>.tmp`` in the target directory first, which
    is renamed over ``path`` only after a complete write; a failed write leaves no partial file and
    an existing file at ``path`` untouched. Inside :func:`recording_warnings` the warnings shown so far
    are stored as ``run_warnings``. The file gets the permissions the umask gives a new file
    (as ``open`` would), not the temporary's 0600. Temporaries left by a killed writer (their process
    gone) are removed by the next write to the same path.
    """
    validate(ds)
    path = check_target(path)
    recorded = _RECORD.get()
    if recorded:
        ds = ds.copy(deep=False)
        ds.attrs = dict(ds.attrs)
        ds = with_list(ds, "run_warnings", list(dict.fromkeys(list_of(ds, "run_warnings") + recorded)),
                       dim="run_warning", long_name="warnings shown during the command that wrote this file")
    for old in _temporaries(path):                     # left by a writer that was killed
        pid = old.name[len(path.name) + 2:-len(".tmp")]
        if pid.isdigit() and int(pid) != os.getpid() and not _pid_alive(int(pid)):
            old.unlink(missing_ok=True)
    ds, encoding = cf_conventions(ds)
    tmp = path.parent / f".{path.name}.{os.getpid()}.tmp"
    try:
        ds.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=encoding)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def read(path: str | os.PathLike[str], *, check: bool = True) -> xr.Dataset:
    """Read an archive fully into memory (the file is closed afterwards).

    ``check`` (default): refuse a netCDF file that is not an archive of this schema, or one written by
    a later major schema version than this package reads (:class:`ArchiveError`); ``check=False``
    reads any netCDF file."""
    with xr.open_dataset(path, engine="netcdf4") as ds:
        out = ds.load()
    for name in list(out.variables):                   # text read back from character arrays: str, not object
        v = out[name]
        if v.dtype == object and v.size and all(isinstance(x, str) for x in v.values.ravel()):
            text = (v.dims, v.values.astype(str), v.attrs)
            out = out.assign_coords({name: text}) if name in out.coords else out.assign({name: text})
    if check:
        schema = out.attrs.get("schema")
        if schema != SCHEMA:
            raise ArchiveError(f"{str(path)!r} is not a {SCHEMA} archive (schema attribute {schema!r}); "
                               "read it with check=False or xarray.open_dataset")
        major = str(out.attrs.get("schema_version", "")).split(".")[0]
        if not major.isdigit() or int(major) > int(SCHEMA_VERSION.split(".")[0]):
            raise ArchiveError(f"{str(path)!r} has schema version {out.attrs.get('schema_version')!r}; this "
                               f"package reads {SCHEMA_VERSION} (upgrade graphene-contact to read it)")
    return out
