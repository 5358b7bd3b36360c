"""The measured speed-accuracy trade: Cases 1-3 at every fidelity and several meshes.

    python benchmarks/bench_ladder.py                      # Cases 1-3, pull-out, all fidelities
    python benchmarks/bench_ladder.py --twist              # ... and twisting (moment amplitude)
    python benchmarks/bench_ladder.py --quick              # a few minutes: coarse meshes, rigid MD only
    python benchmarks/bench_ladder.py --from-results       # reprint the table from benchmarks/results/ladder
    options: [--cases 1 2 3] [--modes pullout twist] [--meshes 4x16 8x32 16x64] [--fe-both-meshes ...]
             [--steps 8] [--no-md] [--no-md-statics] [--md-cells 3:1 2t:14] [--resume]
             [--results DIR] [--figure docs/figures/pareto_cases.png] [--markdown]

Models per case and mode: ``analytical``, ``rigid``, ``fe NAxNC`` (one per mesh), ``fe-both NAxNC``
(both walls deformable; recorded as "unavailable: <reason>" while the fidelity raises
FidelityUnavailable, and run as soon as it works), ``md rigid`` (LAMMPS, rigid ideal tubes) and
``md statics`` (LAMMPS molecular statics, flexible walls, the reference).

Printed per case and mode: the amplitude (peak-to-peak, max - min over the path, as the paper
defines it) [nN or nN nm], its relative difference to the md statics amplitude, the correlation
of the curve with the md statics curve (+1 in phase, -1 in antiphase; "-" for a flat curve), the curve error
max |y - y_ref| over the path against the md statics and against the finest FE that ran, wall
time [s], peak memory [MiB] and model size. Memory: two measurements, the table shows the larger: the
peak resident set of the process during the run above the resident set before it ("rss":
``/proc/self/status`` VmHWM, reset per run through ``/proc/self/clear_refs``; counts LAMMPS and
all native memory, but misses memory that an earlier run left reserved in the allocator) and the
tracemalloc peak ("tm": Python + NumPy allocations only).

Every run is written as it finishes to ``<results>/case<c>-<mode>--<model>.json`` (the curve,
the cost, the status, the atomistic diagnostics), so ``--from-results`` regenerates the table and
the figure without running anything and ``--resume`` skips models that already ran successfully
(an unavailable or failed model is tried again: ``fe-both`` is picked up once it works).

Load path: one force period. For the achiral Cases 1 and 2 the interlayer energy of the
double-walled tube has half the common axial period T (and, in twisting, half the rotational
period), so the path is T/2 (resp. half the rotational period) with ``--steps`` steps; Case 3
(chiral) uses the full period. ``--full-period`` uses the full period everywhere.

Atomistic boxes: axially periodic, the paper's length unless ``--md-cells`` says otherwise
(``CASE:CELLS`` for pull-out, ``CASEt:CELLS`` for twisting); a shorter box is scaled to the
paper's length by the number of periods (exact for rigid tubes, approximate for flexible ones),
and the table says so. The md statics of Case 3 runs by default in one periodic cell on a short
path of its own (:data:`MD_STATICS_DEFAULTS`: 8 steps of 0.025 nm; steps of T/8 = 0.47 nm would
tear the walls at the prescribed ring); errors against it are then not computed.
"""
from __future__ import annotations

import argparse
import json
import math
import re
import sys
import time
import tracemalloc
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from contactlaws import archive

HERE = Path(__file__).resolve().parent
DEFAULT_RESULTS = HERE / "results" / "ladder"
# fraction of the period that is one period of the load (see the module docstring)
FORCE_PERIOD_FRACTION = {1: 0.5, 2: 0.5, 3: 1.0}
PAPER_MD_PEAK_TO_PEAK = {("pullout", 1): 4.091, ("pullout", 2): 0.132, ("pullout", 3): 9.65e-4,
                         ("twist", 1): 1.71e-4, ("twist", 2): 6.64e-3, ("twist", 3): 1.31e-3}
MD_FTOL = {"pullout": 1e-4, "twist": 1e-5}   # eV/A; twisting moments are tiny: tighter minimization
# md statics of Case 3: one axial period is 3.725 nm, so 8 steps over it would move the prescribed
# ring 0.47 nm per step against its neighbours (3x the bond length: the walls tear, the CG does not
# finish). The force is at the noise floor anyway: one periodic cell (scaled x3), 8 steps of
# 0.025 nm (as Case 1's), a tighter ftol for a lower noise floor.
MD_STATICS_DEFAULTS = {("pullout", 3): dict(cells=1, stop=0.2, ftol=1e-5),
                       ("twist", 3): dict(cells=1, stop=0.05, ftol=1e-5)}
MODE_UNITS = {"pullout": "nN", "twist": "nN nm"}
MODE_OUTPUT = {"pullout": "pullout_force", "twist": "twisting_moment"}
MODE_VARIABLE = {"pullout": "u", "twist": "phi"}


# -- model list ---------------------------------------------------------------------------
def parse_mesh(text: str) -> tuple[int, int]:
    m = re.fullmatch(r"\s*(\d+)\s*x\s*(\d+)\s*", text)
    if not m:
        raise argparse.ArgumentTypeError(f"mesh must be NAXIALxNCIRC, e.g. 8x32; got {text!r}")
    return int(m.group(1)), int(m.group(2))


def parse_cells(items: list[str]) -> dict[tuple[str, int], int]:
    """``["3:1", "2t:14"]`` -> ``{("pullout", 3): 1, ("twist", 2): 14}``."""
    out = {}
    for it in items:
        m = re.fullmatch(r"([123])(t?):(\d+)", it.strip())
        if not m:
            raise argparse.ArgumentTypeError(f"--md-cells takes CASE:CELLS or CASEt:CELLS (twist), got {it!r}")
        out[("twist" if m.group(2) else "pullout", int(m.group(1)))] = int(m.group(3))
    return out


def models(meshes: list[tuple[int, int]], fe_both_meshes: list[tuple[int, int]], md: bool = True,
           md_statics: bool = True) -> dict[str, tuple[str, dict[str, Any]]]:
    """``label -> (fidelity, scene changes)``, cheapest first."""
    out: dict[str, tuple[str, dict[str, Any]]] = {"analytical": ("analytical", {}), "rigid": ("rigid", {})}
    for n_ax, n_c in meshes:
        out[f"fe {n_ax}x{n_c}"] = ("fe", {"fe": {"n_axial": n_ax, "n_circ": n_c}})
    for n_ax, n_c in fe_both_meshes:
        # both walls deformable on an axially periodic cell (infinitely long tubes, like the periodic
        # md box; scaled to the paper's length): n_ax elements along the cell
        out[f"fe-both {n_ax}x{n_c}"] = ("fe-both", {"fe": {"n_axial": n_ax, "n_circ": n_c, "periodic": True}})
    if md:
        out["md rigid"] = ("atomistic", {"atomistic": {"relax": False}})
        if md_statics:
            out["md statics"] = ("atomistic", {"atomistic": {"relax": True}})
    return out


def scene_for(case: int, mode: str, steps: int, full_period: bool = False):
    from cntstudies.scene import Scene

    base = Scene.paper_case(case, mode)
    pair = base.tubes.pair
    period = pair.axial_period if mode == "pullout" else pair.torque_period
    frac = 1.0 if full_period else FORCE_PERIOD_FRACTION[case]
    return Scene.paper_case(case, mode, loading={"steps": steps, "stop": frac * period})


def md_changes(scene, label: str, changes: dict[str, Any], cells: int | None, mode: str,
               case: int | None = None) -> tuple[dict, float, int]:
    """Scene changes of an atomistic model: box length, minimizer settings, path
    (:data:`MD_STATICS_DEFAULTS`); the scale to the paper's length and the number of cells."""
    pair = scene.tubes.pair
    paper_cells = max(1, round(scene.tubes.resolved_length / pair.axial_period))
    ch = json.loads(json.dumps(changes))
    if label == "md statics":
        dflt = MD_STATICS_DEFAULTS.get((mode, case), {})
        ch["atomistic"]["options"] = {"intralayer": "airebo", "ftol": dflt.get("ftol", MD_FTOL[mode]),
                                      "max_iter": 2000, "loading": "ring", "box": "scene"}   # its records' load
        if "stop" in dflt:
            ch["loading"] = {"stop": dflt["stop"]}
        cells = cells if cells is not None else dflt.get("cells")
    if cells is None or label != "md statics":
        return ch, 1.0, paper_cells
    ch["tubes"] = {"length": cells * pair.axial_period, "unit_cells": None}
    return ch, paper_cells / cells, cells


# -- memory ----------------------------------------------------------------------------------
def _vm(key: str) -> float:
    try:
        for line in open("/proc/self/status"):
            if line.startswith(key + ":"):
                return float(line.split()[1]) / 1024.0
    except OSError:
        pass
    return math.nan


def _reset_peak_rss() -> bool:
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
        return True
    except OSError:
        return False


def atomistic_diagnostics(ds, mode: str, scale: float) -> dict[str, Any]:
    """Noise-floor estimates of a LAMMPS curve (already scaled to the paper length by ``scale``)."""
    out: dict[str, Any] = {}
    load = MODE_OUTPUT[mode]
    y = np.asarray(ds[load].values, float) * scale
    for key in ("atoms", "relaxed_mean_gap_nm", "wall_time_relax_s", "ftol_eV_per_A", "method"):
        if key in ds.attrs:
            v = ds.attrs[key]
            out[key] = v.item() if hasattr(v, "item") else v
    if "cells" in ds:                            # per wall, inner first
        out["cells"] = [int(c) for c in ds["cells"].values]
    if "reaction" in ds:
        out["max_abs_reaction_minus_load"] = float(np.max(np.abs(ds.reaction.values * scale - y)))
    if "load_from_energy" in ds:
        lfe = np.asarray(ds.load_from_energy.values, float) * scale
        out["load_from_energy"] = lfe.tolist()
        out["amplitude_from_energy"] = float(np.nanmax(lfe) - np.nanmin(lfe))
    if "min_iterations" in ds:
        out["cg_iterations"] = np.asarray(ds.min_iterations.values).astype(int).tolist()
    other = "twisting_moment" if mode == "pullout" else "pullout_force"
    if other in ds:
        out[f"max_abs_{other}"] = float(np.max(np.abs(ds[other].values * scale)))
    out["path_end_minus_start"] = float(y[-1] - y[0])
    out["mean_over_path"] = float(np.mean(y[:-1])) if y.size > 1 else float(y[0])
    return out


# -- one run ---------------------------------------------------------------------------------
def run_model(scene, label: str, fidelity_name: str, changes: dict[str, Any], case: int, mode: str,
              scale: float = 1.0, cells: int | None = None) -> dict[str, Any]:
    """Run one model and return its record (never raises for a model that cannot run)."""
    from cntstudies import fidelity

    sc = scene.with_changes(**changes) if changes else scene
    var, out = scene.loading.variable, scene.loading.output
    values = scene.path_values()
    rec: dict[str, Any] = dict(case=case, mode=mode, model=label, fidelity=fidelity_name, changes=changes,
                               variable=var, output=out, units=scene.output_units, values=values.tolist(),
                               scale_to_paper_length=scale, cells=cells)
    try:  # warm-up outside the measurement: plugin discovery, first-use imports
        sc.law_instance()
        import xarray as xr

        xr.Dataset({"x": ("a", [0.0])}, coords={"a": [0.0]})
    except Exception:  # a failing law is the run's business (reported there)
        pass
    base_rss = _vm("VmRSS")
    rss_ok = _reset_peak_rss()
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = fidelity.run(sc, fidelity_name)
    except fidelity.FidelityUnavailable as exc:
        rec.update(status=f"unavailable: {exc}", wall_time_s=time.perf_counter() - t0)
        return rec
    except Exception as exc:  # noqa: BLE001  (recorded: the benchmark goes on with the other models)
        rec.update(status=f"failed: {type(exc).__name__}: {exc}", wall_time_s=time.perf_counter() - t0)
        return rec
    y = np.asarray(ds[out].values, float)
    if ds.sizes[var] != values.size or not np.allclose(ds[var].values, values):
        y = np.interp(values, ds[var].values, y)
    rec.update(status="ok", curve=(y * scale).tolist(), wall_time_s=float(ds.attrs["wall_time_s"]),
               tracemalloc_peak_mib=float(ds.attrs.get("peak_memory_mib", math.nan)),
               rss_peak_mib=(_vm("VmHWM") - base_rss) if rss_ok else math.nan,
               size=int(ds.attrs.get("size", -1)), size_kind=str(ds.attrs.get("size_kind", "")),
               simplifications=archive.list_of(ds, "simplifications"), warnings=archive.list_of(ds, "warnings"))
    if "interaction_energy" in ds:
        rec["energy"] = (np.asarray(ds.interaction_energy.values, float) * scale).tolist()
    if fidelity_name == "atomistic":             # the runner keeps the reference's diagnostics in its result
        rec["diagnostics"] = atomistic_diagnostics(ds, mode, scale)
    return rec


def record_path(results: Path, case: int, mode: str, label: str) -> Path:
    return results / f"case{case}-{mode}--{label.replace(' ', '_')}.json"


def write_record(results: Path, rec: dict[str, Any]) -> Path:
    results.mkdir(parents=True, exist_ok=True)
    path = record_path(results, rec["case"], rec["mode"], rec["model"])
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(rec, indent=1, default=float, allow_nan=True) + "\n")
    tmp.replace(path)
    return path


def load_records(results: Path) -> list[dict[str, Any]]:
    return [json.loads(p.read_text()) for p in sorted(results.glob("case*-*--*.json"))]


# -- the table -------------------------------------------------------------------------------
def _amp(y) -> float:
    y = np.asarray(y, float)
    return float(np.nanmax(y) - np.nanmin(y)) if y.size and np.any(np.isfinite(y)) else math.nan


def _order(label: str) -> tuple[int, int]:
    kinds = ["analytical", "rigid", "fe", "fe-both", "md rigid", "md statics"]
    kind = label if label in kinds else label.split()[0]
    size = 0
    m = re.search(r"(\d+)x(\d+)", label)
    if m:
        size = int(m.group(1)) * int(m.group(2))
    return kinds.index(kind) if kind in kinds else len(kinds), size


def summarize(records: list[dict[str, Any]]) -> dict[tuple[int, str], dict[str, Any]]:
    """Per (case, mode): rows with amplitude and errors against md statics and the finest FE."""
    groups: dict[tuple[int, str], list[dict[str, Any]]] = {}
    for r in records:
        groups.setdefault((int(r["case"]), r["mode"]), []).append(r)
    out = {}
    for key, recs in sorted(groups.items()):
        recs = sorted(recs, key=lambda r: _order(r["model"]))
        ok = {r["model"]: r for r in recs if r["status"] == "ok"}
        md = ok.get("md statics")
        fes = [r for r in ok.values() if r["fidelity"] == "fe"]
        finest = max(fes, key=lambda r: r.get("size", 0)) if fes else None

        def same_path(r, ref):
            return (ref is not None and r["status"] == "ok" and len(ref["values"]) == len(r["values"])
                    and np.allclose(ref["values"], r["values"]))

        def err(r, ref):
            if not same_path(r, ref):
                return math.nan
            return float(np.max(np.abs(np.asarray(r["curve"]) - np.asarray(ref["curve"]))))

        def corr(r, ref):
            if not same_path(r, ref):
                return math.nan
            a, b = np.asarray(r["curve"]) - np.mean(r["curve"]), np.asarray(ref["curve"]) - np.mean(ref["curve"])
            na, nb = np.linalg.norm(a), np.linalg.norm(b)
            return float(a @ b / (na * nb)) if na > 1e-12 * max(1.0, nb) and nb > 0 else math.nan

        rows = []
        for r in recs:
            amp = _amp(r["curve"]) if r["status"] == "ok" else math.nan
            amp_md = _amp(md["curve"]) if md else math.nan
            rows.append(dict(model=r["model"], status=r["status"], amplitude=amp,
                             amp_rel_md=(amp - amp_md) / amp_md if same_path(r, md) and amp_md > 0 else math.nan,
                             err_md=err(r, md), err_fe=err(r, finest), corr_md=corr(r, md), wall_time_s=r.get("wall_time_s", math.nan),
                             rss_peak_mib=r.get("rss_peak_mib", math.nan),
                             tracemalloc_peak_mib=r.get("tracemalloc_peak_mib", math.nan),
                             size=r.get("size", -1), size_kind=r.get("size_kind", ""),
                             scale=r.get("scale_to_paper_length", 1.0), cells=r.get("cells"),
                             diagnostics=r.get("diagnostics", {}), n_values=len(r["values"]),
                             own_path=bool(r["status"] == "ok" and md is not None and r is md
                                           and any(not same_path(o, md) for o in recs if o["status"] == "ok")),
                             stop=r["values"][-1] if r["values"] else math.nan))
        out[key] = dict(rows=rows, finest_fe=finest["model"] if finest else None,
                        md_amplitude=_amp(md["curve"]) if md else math.nan,
                        reference="md statics" if md else None, units=recs[0]["units"])
    return out


def _size(row) -> str:
    kind = {"Fourier terms": "terms", "quadrature points": "points", "degrees of freedom": "dofs"}.get(
        row["size_kind"], row["size_kind"])
    return f"{row['size']} {kind}" if row["size"] >= 0 else "-"


def _f(v: float, fmt: str = ".4g") -> str:
    return "-" if v is None or not np.isfinite(v) else format(v, fmt)


def memory_text(row) -> str:
    """The larger of the two measurements, marked rss (resident-set increase, sees LAMMPS) or tm
    (tracemalloc peak; the resident set can miss memory that an earlier run left reserved)."""
    rss, tm = row["rss_peak_mib"], row["tracemalloc_peak_mib"]
    rss = rss if rss is not None and np.isfinite(rss) else -1.0
    tm = tm if tm is not None and np.isfinite(tm) else -1.0
    if max(rss, tm) < 0:
        return "-"
    return f"{rss:.0f} rss" if rss >= tm else f"{tm:.3g} tm"


def _note(row) -> str:
    notes = []
    if row["status"] != "ok":
        return row["status"][:160]
    if row["scale"] != 1.0:
        notes.append(f"{row['cells']} cells, x{row['scale']:.3g} to paper length")
    if row.get("own_path"):
        notes.append(f"own path: {row['n_values'] - 1} steps to {row['stop']:.4g}")
    d = row["diagnostics"]
    if "max_abs_reaction_minus_load" in d:
        notes.append(f"noise: |reaction-load| <= {d['max_abs_reaction_minus_load']:.1e}, "
                     f"|y(end)-y(0)| = {abs(d['path_end_minus_start']):.1e}")
    return "; ".join(notes)


def format_tables(summary, markdown: bool = False) -> str:
    lines = []
    for (case, mode), s in summary.items():
        u = s["units"]
        first = max((r for r in s["rows"] if not r.get("own_path")), key=lambda r: r["n_values"], default=s["rows"][0])
        head = (f"Case {case}, {mode}: {first['n_values'] - 1} steps to {first['stop']:.5g} "
                f"{'nm' if mode == 'pullout' else 'rad'}; amplitude = max - min (peak-to-peak) [{u}]; "
                f"reference md statics: {'yes' if s['reference'] else 'not run'}; finest FE: {s['finest_fe']}; "
                f"paper MD {PAPER_MD_PEAK_TO_PEAK[(mode, case)]:.4g} {u}")
        cols = ["model", f"amplitude [{u}]", "vs MD amplitude", "corr. MD", f"err vs MD [{u}]",
                f"err vs finest FE [{u}]",
                "time [s]", "memory [MiB]", "size", "note"]
        rows = []
        for r in s["rows"]:
            mem = memory_text(r)
            ok = r["status"] == "ok"
            rows.append([r["model"], _f(r["amplitude"]), _f(r["amp_rel_md"] * 100, "+.1f") + (" %" if np.isfinite(r["amp_rel_md"]) else ""),
                         _f(r["corr_md"], "+.2f"), _f(r["err_md"], ".3g"), _f(r["err_fe"], ".3g"),
                         _f(r["wall_time_s"], ".3g") if ok else "-", mem if ok else "-", _size(r) if ok else "-",
                         _note(r)])
        if markdown:
            lines += [f"\n**{head}**\n", "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
            lines += ["| " + " | ".join(c.replace("|", "/") for c in row) + " |" for row in rows]
        else:
            w = [max(len(c), *(len(row[i]) for row in rows)) for i, c in enumerate(cols[:-1])]
            lines += ["", head, "  " + "  ".join(c.ljust(w[i]) for i, c in enumerate(cols[:-1])) + "  note"]
            lines += ["  " + "  ".join(row[i].ljust(w[i]) for i in range(len(w))) + "  " + row[-1] for row in rows]
    return "\n".join(lines)


# -- the figure ------------------------------------------------------------------------------
def _family(model: str) -> tuple[str, int]:
    """The rung of a model label ("fe-both 8x32" -> ("fe-both", 256)) and its mesh size (0: no mesh)."""
    name, _, mesh = model.partition(" ")
    if name == "md":
        return model, 0
    m = re.fullmatch(r"(\d+)x(\d+)", mesh)
    return name, (int(m.group(1)) * int(m.group(2)) if m else 0)


def pareto_figure(summary, path: str | Path) -> Path:
    """Error versus wall time, one colour per rung, one marker per case, larger markers for finer meshes (no
    text labels to collide): against the md statics relative to its amplitude (pull-out; left), and against the
    finest FE in absolute terms, pull-out [nN] (middle) and twist [nN nm] (right) apart, as their units differ."""
    from matplotlib.lines import Line2D

    from cntstudies import plots

    plt = plots._plt()
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.4))
    rungs = ["analytical", "rigid", "md rigid", "fe", "fe-both", "md statics"]
    colors = {r: f"C{i}" for i, r in enumerate(rungs)}
    markers = {1: "o", 2: "s", 3: "^"}
    panels = ((axes[0], "err_md", "pullout", "against the md statics (flexible walls), pull-out",
               "max |y - y_MD| / (max - min of y_MD)"),
              (axes[1], "err_fe", "pullout", "against the finest FE, pull-out", "max |P - P_FE| [nN]"),
              (axes[2], "err_fe", "twist", "against the finest FE, twist", "max |M - M_FE| [nN nm]"))
    for ax, key, mode, title, ylabel in panels:
        for (case, m), s in summary.items():
            if m != mode:
                continue
            div = s["md_amplitude"] if key == "err_md" else 1.0
            for r in s["rows"]:
                if not (r["status"] == "ok" and np.isfinite(r[key]) and r[key] > 0 and np.isfinite(r["wall_time_s"])):
                    continue
                fam, size = _family(r["model"])
                ax.loglog(r["wall_time_s"], r[key] / div, markers[case], color=colors.get(fam, "k"), alpha=0.85,
                          ms=5 + 1.2 * np.log2(max(size, 1)) ** 0.8, mec="k", mew=0.4)
        ax.set(xlabel="wall time [s] (2 shared cores: upper bounds)", title=title, ylabel=ylabel)
        ax.title.set_fontsize(9)
        ax.grid(True, which="major", alpha=0.3)
    handles = [Line2D([], [], ls="none", marker="o", color=colors[r], mec="k", mew=0.4, label=r) for r in rungs]
    handles += [Line2D([], [], ls="none", marker=mk, color="0.6", mec="k", mew=0.4, label=f"case {c}")
                for c, mk in markers.items()]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8, frameon=False)
    fig.suptitle("error versus cost of the fidelity ladder, Cases 1-3 (larger markers: finer FE meshes; zero errors, "
                 "i.e. the reference itself, not shown)", fontsize=9)
    fig.tight_layout(rect=(0, 0.07, 1, 0.97))
    return plots.save(fig, path, dpi=90)


# -- main --------------------------------------------------------------------------------------
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--cases", type=int, nargs="+", default=[1, 2, 3], choices=[1, 2, 3])
    ap.add_argument("--modes", nargs="+", default=None, choices=["pullout", "twist"])
    ap.add_argument("--twist", action="store_true", help="also twisting (same as --modes pullout twist)")
    ap.add_argument("--meshes", nargs="+", type=parse_mesh, default=None, help="FE meshes NAXIALxNCIRC")
    ap.add_argument("--fe-both-meshes", nargs="*", type=parse_mesh, default=None,
                    help="meshes of fe-both (default: the FE meshes but the finest)")
    ap.add_argument("--steps", type=int, default=None, help="load steps over the path (default 8, quick 4)")
    ap.add_argument("--full-period", action="store_true", help="path over the full period in every case")
    ap.add_argument("--no-md", action="store_true", help="no LAMMPS models")
    ap.add_argument("--no-md-statics", action="store_true", help="rigid LAMMPS scan only (the expensive one out)")
    ap.add_argument("--md-cells", nargs="*", default=[], help="box of the md statics: CASE:CELLS, CASEt:CELLS")
    ap.add_argument("--quick", action="store_true",
                    help="a few minutes: steps 4, meshes 4x16 8x32, no md statics")
    ap.add_argument("--results", default=str(DEFAULT_RESULTS), help="directory of the per-run records")
    ap.add_argument("--resume", action="store_true",
                    help="skip models with a successful record in --results (unavailable or failed ones run again)")
    ap.add_argument("--from-results", action="store_true", help="no runs: print the table from --results")
    ap.add_argument("--only", nargs="*", default=None, help="run only these model labels (e.g. 'md statics')")
    ap.add_argument("--figure", default=None, help="write the Pareto figure (PNG)")
    ap.add_argument("--markdown", action="store_true", help="tables as markdown")
    args = ap.parse_args(argv)
    modes = args.modes or (["pullout", "twist"] if args.twist else ["pullout"])
    if args.quick:
        steps = args.steps or 4
        meshes = args.meshes or [(4, 16), (8, 32)]
        md_statics = False
        results = Path(args.results) if args.results != str(DEFAULT_RESULTS) else DEFAULT_RESULTS.parent / "ladder-quick"
    else:
        steps = args.steps or 8
        meshes = args.meshes or [(4, 16), (8, 32), (16, 64)]
        md_statics = not args.no_md_statics
        results = Path(args.results)
    # fe-both costs about 8x the fe at the same mesh: by default all FE meshes but the finest
    fe_both = (meshes[:-1] or meshes) if args.fe_both_meshes is None else args.fe_both_meshes
    cells = parse_cells(args.md_cells)
    if not args.from_results:
        spec = models(meshes, fe_both, md=not args.no_md, md_statics=md_statics)
        for case in args.cases:
            for mode in modes:
                scene = scene_for(case, mode, steps, args.full_period)
                for label, (fid, changes) in spec.items():
                    if args.only is not None and label not in args.only:
                        continue
                    path = record_path(results, case, mode, label)
                    if args.resume and path.exists() and json.loads(path.read_text())["status"] == "ok":
                        print(f"case {case} {mode} {label}: kept {path.name}", flush=True)
                        continue
                    scale, n_cells = 1.0, None
                    if fid == "atomistic":
                        changes, scale, n_cells = md_changes(scene, label, changes, cells.get((mode, case)), mode, case)
                    path_scene = scene.with_changes(loading=changes["loading"]) if "loading" in changes else scene
                    rec = run_model(path_scene, label, fid, changes, case, mode, scale, n_cells)
                    rec["created"] = time.strftime("%Y-%m-%dT%H:%M:%S%z")
                    write_record(results, rec)
                    amp = _f(_amp(rec["curve"])) if rec["status"] == "ok" else rec["status"][:100]
                    print(f"case {case} {mode} {label}: {amp}  ({rec['wall_time_s']:.3g} s)", flush=True)
    records = [r for r in load_records(results) if int(r["case"]) in args.cases and r["mode"] in modes]
    if not records:
        print(f"no records in {results}", file=sys.stderr)
        return 1
    summary = summarize(records)
    print(format_tables(summary, markdown=args.markdown))
    if args.figure:
        print(f"\nwrote {pareto_figure(summary, args.figure)}")
    return 0


if __name__ == "__main__":
    tracemalloc  # noqa: B018  (fidelity.run uses tracemalloc; imported here for clarity)
    sys.exit(main())
