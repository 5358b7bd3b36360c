"""Studies: sweeps over scenes and fidelities, in process or on dask.distributed.

Each (scene, fidelity) task writes its curve to ``<out>/<scene>__<fidelity>.nc``
as soon as it finishes (atomically), with ``task_key``: a hash of everything that
determines its result (the scene with all its defaults, the fidelity, the law's
parameter values and variants, and the package version). A rerun skips a task
only when its file exists *with the same key*; a changed scene, law or parameter
set is run again (status "rerun"). A failed task writes
``<scene>__<fidelity>.error.json`` with its error and does not stop the others (a
rerun tries it again). :func:`combine` gathers everything into one dataset over
``(scene, fidelity)``. :func:`load_study` reads a study file (TOML) strictly:
unknown keys, a string where a list belongs and an empty fidelity list are errors.

With ``scheduler`` (an address such as ``tcp://host:8786``, or a
``distributed.Client``) the tasks run on a dask.distributed cluster (extra
``[dask]``); results come back to this process, which writes the files.
"""
from __future__ import annotations

import json
import math
import traceback
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from contactlaws import archive
from .scene import Scene


@dataclass(frozen=True)
class TaskOutcome:
    scene: str
    fidelity: str
    status: str          # "done", "rerun" (its file was stale), "skipped" (already on disk) or "failed"
    path: Path
    error: str = ""


#: separates scene and fidelity in file names, so neither may contain it
SEPARATOR = "__"

STUDY_KEYS = {"scenes", "fidelities"}


def task_key(scene: Scene, fidelity: str) -> str:
    """Hash (hex) of everything that determines a task's result: the scene as run (defaults included), the
    fidelity, the law's parameter values and variants as the registry resolves them, the package version."""
    import hashlib

    try:
        law = scene.law_instance().provenance()
    except Exception as exc:                       # an unresolvable law: the task itself will report it
        law = {"error": f"{type(exc).__name__}: {exc}"}
    blob = json.dumps({"scene": json.loads(scene.model_dump_json()), "fidelity": fidelity, "law": law,
                       "version": archive.package_version()}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:32]


def _stored_key(path: Path) -> str | None:
    try:
        return str(archive.read(path).attrs.get("task_key", "")) or None
    except Exception:                              # unreadable or foreign: rerun the task
        return None


def _check_names(scenes: Sequence[Scene], fidelities: Sequence[str]) -> None:
    if isinstance(fidelities, str):
        raise ValueError(f"fidelities must be a list of names, got the string {fidelities!r}")
    if not fidelities:
        raise ValueError("fidelities is empty: a study needs at least one fidelity")
    for what, name in [("scene", s.name) for s in scenes] + [("fidelity", f) for f in fidelities]:
        if not name or SEPARATOR in name or any(c in name for c in "/\\"):
            raise ValueError(f"{what} name {name!r} names the study's files: it must be non-empty and may not "
                             f"contain {SEPARATOR!r}, '/' or '\\'")


def load_study(path: str | Path) -> tuple[list[Scene], list[str]]:
    """Scenes and fidelities of a study file (TOML: ``fidelities = [...]`` and ``[[scenes]]`` tables)."""
    import tomllib

    path = Path(path)
    data = tomllib.loads(path.read_text())
    unknown = sorted(set(data) - STUDY_KEYS)
    if unknown:
        raise ValueError(f"study file {str(path)!r}: unknown key(s) {unknown}; a study has {sorted(STUDY_KEYS)}")
    raw = data.get("scenes", [])
    if not isinstance(raw, list) or not raw or not all(isinstance(s, dict) for s in raw):
        raise ValueError(f"study file {str(path)!r} needs one or more [[scenes]] tables")
    fids = data.get("fidelities", ["analytical", "rigid"])
    if not isinstance(fids, list) or not all(isinstance(f, str) for f in fids):
        raise ValueError(f"study file {str(path)!r}: fidelities must be a list of names, got {fids!r}")
    scenes = [Scene.from_dict(s) for s in raw]
    _check_names(scenes, fids)
    return scenes, fids


def _paths(out: Path, scene: Scene, fidelity: str) -> tuple[Path, Path]:
    stem = f"{scene.name}{SEPARATOR}{fidelity}"
    return out / f"{stem}.nc", out / f"{stem}.error.json"


def _task(scene_json: str, fidelity: str) -> tuple[str, Any]:
    """Runs on a worker: returns ("ok", dataset) or ("error", message)."""
    from . import fidelity as fid

    try:
        return "ok", fid.run(Scene.model_validate_json(scene_json), fidelity)
    except Exception as exc:  # recorded, never raised: one failure must not stop the study
        return "error", f"{type(exc).__name__}: {exc}\n{traceback.format_exc(limit=3)}"


def _write_error(path: Path, scene: Scene, fidelity: str, message: str) -> None:
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps({"scene": scene.name, "fidelity": fidelity, "error": message}, indent=2))
    tmp.replace(path)


def run_study(scenes: Sequence[Scene], fidelities: Sequence[str], out: str | Path, *,
              scheduler: Any = None, progress: bool = True) -> list[TaskOutcome]:
    """Run every scene at every fidelity; see the module docstring."""
    out = Path(out)
    _check_names(scenes, fidelities)
    out.mkdir(parents=True, exist_ok=True)
    names = [s.name for s in scenes]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise ValueError(f"scene names must be unique within a study (they name the files): {dup}")
    todo, outcomes, keys, stale = [], [], {}, set()
    for scene in scenes:
        for f in fidelities:
            nc, err = _paths(out, scene, f)
            keys[(scene.name, f)] = key = task_key(scene, f)
            if nc.exists() and _stored_key(nc) == key:
                outcomes.append(TaskOutcome(scene.name, f, "skipped", nc))
            else:
                if nc.exists():
                    stale.add((scene.name, f))
                todo.append((scene, f))

    def record(scene: Scene, f: str, kind: str, payload: Any) -> None:
        nc, err = _paths(out, scene, f)
        if kind == "ok":
            payload.attrs["task_key"] = keys[(scene.name, f)]
            archive.write(payload, nc)
            if err.exists():
                err.unlink()
            outcomes.append(TaskOutcome(scene.name, f, "rerun" if (scene.name, f) in stale else "done", nc))
        else:
            _write_error(err, scene, f, payload)
            outcomes.append(TaskOutcome(scene.name, f, "failed", err, payload.splitlines()[0]))

    bar = None
    if progress and todo:
        try:
            from tqdm import tqdm

            bar = tqdm(total=len(todo), desc="study", unit="task")
        except ImportError:
            pass
    if scheduler is None:
        for scene, f in todo:
            kind, payload = _task(scene.model_dump_json(), f)
            record(scene, f, kind, payload)
            if bar is not None:
                bar.update()
    else:
        try:
            from distributed import Client, as_completed
        except ImportError:
            raise ImportError("a scheduler needs dask.distributed: pip install 'graphene-contact[dask]'") from None
        client = scheduler if isinstance(scheduler, Client) else Client(scheduler)
        try:
            futures = {client.submit(_task, s.model_dump_json(), f, pure=False): (s, f) for s, f in todo}
            for fut in as_completed(futures):
                scene, f = futures[fut]
                try:
                    kind, payload = fut.result()
                except Exception as exc:  # worker lost etc.
                    kind, payload = "error", f"{type(exc).__name__}: {exc}"
                record(scene, f, kind, payload)
                if bar is not None:
                    bar.update()
        finally:
            if client is not scheduler:
                client.close()
    if bar is not None:
        bar.close()
    return outcomes


def combine(out: str | Path, scenes: Iterable[Scene] | None = None,
            fidelities: Iterable[str] | None = None) -> xr.Dataset:
    """All results of a study as one dataset over ``(scene, fidelity)``.

    Curves of different length are summarized by ``amplitude`` (max - min: [nN] for pull-out, [nN nm] for
    twisting; a study with both has ``pullout_amplitude`` and ``twisting_amplitude`` instead),
    ``wall_time`` [s], ``peak_memory`` [MiB], ``size`` and ``status``
    ("ok", "failed: ...", or "missing").
    """
    out = Path(out)
    files = sorted(out.glob("*__*.nc"))
    errors = sorted(out.glob("*__*.error.json"))
    found: dict[tuple[str, str], Any] = {}
    for p in files:
        s, f = p.stem.split(SEPARATOR, 1)
        found[(s, f)] = p
    for p in errors:
        s, f = p.name[: -len(".error.json")].split(SEPARATOR, 1)
        found.setdefault((s, f), p)
    scene_names = [s.name for s in scenes] if scenes is not None else sorted({k[0] for k in found})
    fids = list(fidelities) if fidelities is not None else sorted({k[1] for k in found})
    shape = (len(scene_names), len(fids))
    amp, wall, mem, size = (np.full(shape, math.nan) for _ in range(4))
    kinds = np.full(shape, "", dtype=object)
    status = np.full(shape, "missing", dtype=object)
    for i, s in enumerate(scene_names):
        for j, f in enumerate(fids):
            p = found.get((s, f))
            if p is None:
                continue
            if p.suffix == ".nc":
                ds = archive.read(p)
                var = "pullout_force" if "pullout_force" in ds else "twisting_moment"
                y = ds[var].values
                amp[i, j] = float(np.nanmax(y) - np.nanmin(y))
                kinds[i, j] = var
                wall[i, j] = float(ds.attrs.get("wall_time_s", math.nan))
                mem[i, j] = float(ds.attrs.get("peak_memory_mib", math.nan))
                size[i, j] = float(ds.attrs.get("size", math.nan))
                status[i, j] = "ok"
            else:
                status[i, j] = "failed: " + json.loads(p.read_text())["error"].splitlines()[0]
    ds = xr.Dataset(
        {"wall_time": (("scene", "fidelity"), wall, {"units": "s", "long_name": "wall-clock time"}),
         "peak_memory": (("scene", "fidelity"), mem, {"units": "1048576 byte", "long_name": "peak memory [MiB]"}),
         "size": (("scene", "fidelity"), size, {"units": "1", "long_name": "model size"}),
         "status": (("scene", "fidelity"), status.astype(str), {"units": "1", "long_name": "ok, failed or missing"})},
        coords={"scene": ("scene", np.array(scene_names).astype(str), {"units": "1", "long_name": "scene name"}),
                "fidelity": ("fidelity", np.array(fids).astype(str), {"units": "1", "long_name": "model fidelity"})})
    units = {"pullout_force": "nN", "twisting_moment": "nN nm"}
    present = sorted({k for k in kinds.ravel() if k})
    if len(present) <= 1:
        ds["amplitude"] = (("scene", "fidelity"), amp)
        ds["amplitude"].attrs.update(units=units[present[0]] if present else "nN", long_name="max - min of the curve")
    else:                                   # one unit per variable: each mode its own amplitude
        for k in present:
            name = "pullout_amplitude" if k == "pullout_force" else "twisting_amplitude"
            ds[name] = (("scene", "fidelity"), np.where(kinds == k, amp, math.nan))
            ds[name].attrs.update(units=units[k], long_name=f"max - min of the {k.replace('_', ' ')} curve")
    ds.attrs.update(archive.provenance("study", None, directory=str(out)))
    return ds
