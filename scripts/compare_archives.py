"""Compare two directories of result archives numerically (the main job before and after a change).

    python scripts/compare_archives.py OLD_DIR NEW_DIR

For each archive in both: every numeric variable present in both (same dimensions) is compared
(max |new - old| in the variable's units, NaN where equal NaN); lists are compared through
``archive.list_of``, so a list kept as JSON text by schema 1.0 equals the same list as a variable.
Variables and lists found on one side only are named. Exit 1 when any numeric difference exceeds
``--atol`` (default 1e-12) or anything is missing.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from contactlaws import archive

LISTS = ("simplifications", "warnings", "run_warnings", "relaxed_radii", "relaxation_residuals")
#: measurements of the run itself (time, memory): reported, never a difference of the results
MEASUREMENTS = ("wall_time", "peak_memory", "time_assembly", "time_solve")


def _lists(ds, name: str) -> dict[str, list]:
    """A list per fidelity label (comparison archives) or under "" (one run); schema 1.0 kept JSON text."""
    import json

    if name in ds.variables and "fidelity" in ds[name].dims:
        labels = [str(f) for f in ds["fidelity"].values]
        if ds[name].dtype.kind in "OUS" and ds[name].ndim == 1:          # schema 1.0: JSON text per fidelity
            return {f: json.loads(str(v)) for f, v in zip(labels, ds[name].values)}
        return {f: archive.list_of(ds, name, fidelity=f) for f in labels}
    return {"": archive.list_of(ds, name)}


def compare(old: Path, new: Path, atol: float) -> tuple[str, bool]:
    a, b = archive.read(old, check=False), archive.read(new, check=False)
    lines, ok, exact = [], True, True
    for name in sorted(set(a.variables) | set(b.variables)):
        if name in LISTS:
            continue
        if name not in a.variables or name not in b.variables:
            lines.append(f"  {name}: only in {'new' if name in b.variables else 'old'}")
            ok = False
            continue
        x, y = a[name], b[name]
        if x.dtype.kind not in "fiu" or y.dtype.kind not in "fiu":
            if not np.array_equal(x.values.astype(str), y.values.astype(str)):
                lines.append(f"  {name}: text differs")
                ok = False
            continue
        if x.dims != y.dims or x.shape != y.shape:
            lines.append(f"  {name}: dims {x.dims}{x.shape} -> {y.dims}{y.shape}")
            ok = False
            continue
        d = np.abs(y.values.astype(float) - x.values.astype(float))
        d = d[~(np.isnan(x.values.astype(float)) & np.isnan(y.values.astype(float)))]
        worst = float(np.nanmax(d)) if d.size else 0.0
        if worst > 0:
            exact &= name in MEASUREMENTS
            lines.append(f"  {name}: max |diff| {worst:.3g} {x.attrs.get('units', '')}")
        if name not in MEASUREMENTS:
            ok &= worst <= atol
        elif worst > 0:
            lines[-1] += " (a measurement of the run, not compared)"
    for name in LISTS:
        la, lb = _lists(a, name), _lists(b, name)
        for key in sorted(set(la) | set(lb)):
            x, y = la.get(key, []), lb.get(key, [])
            same = (len(x) == len(y) and np.allclose(x, y, rtol=0, atol=atol)) if name.startswith("relax") else x == y
            if not same:
                lines.append(f"  list {name}{f' ({key})' if key else ''}: {x} -> {y}")
                ok = False
    head = f"{new.name}: " + ("bit-identical results" if exact and ok else "results equal within atol" if ok
                             else "DIFFERS")
    return "\n".join([head, *lines]), ok


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--atol", type=float, default=1e-12, help="largest accepted numeric difference")
    args = ap.parse_args(argv)
    names = sorted({p.name for p in args.old.glob("*.nc")} | {p.name for p in args.new.glob("*.nc")})
    all_ok = True
    for n in names:
        if not (args.old / n).exists() or not (args.new / n).exists():
            print(f"{n}: only in {'new' if (args.new / n).exists() else 'old'}")
            all_ok = False
            continue
        text, ok = compare(args.old / n, args.new / n, args.atol)
        print(text)
        all_ok &= ok
    return 0 if all_ok else 1


if __name__ == "__main__":
    sys.exit(main())
