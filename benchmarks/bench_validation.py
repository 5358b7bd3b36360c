"""Predictive validation: continuum rungs from chirality radii against flexible LAMMPS statics of the same pairs.

    python benchmarks/bench_validation.py --md --jobs 2     # LAMMPS statics of the missing pairs (extra [md])
    python benchmarks/bench_validation.py                   # continuum rungs, table and figure from the records
    python benchmarks/bench_validation.py --markdown        # the table of docs/validation.md
    python benchmarks/bench_validation.py --potential KC-REBO ...   # KC between REBO walls (records *--KC--*)

Pairs (:data:`PAIRS`): zigzag (n,0)@(n+9,0) and armchair (n,n)@(n+5,n+5), inner radii 0.39-1.40 nm, and a
same-angle chiral pair, each an axially periodic box of about 10 nm (whole common periods). The reference:
molecular statics with flexible walls, REBO inside them and AIREBO's LJ between them (``tube_statics(...,
intralayer="airebo")``, ftol 1e-4 eV/A), the inner tube's ring pulled in prescribed steps. By the mirror
symmetry of achiral pairs the force is odd in ``u`` with period ``T_f`` (half the common period), so its
fundamental peaks at ``T_f/4`` and ``3 T_f/4``: the path samples ``0, T_f/4, T_f/2, 3 T_f/4`` and the amplitude is
max - min of those samples. The continuum rungs walk a finer path through the same points (24 steps to 3 T_f/4);
their max - min over it is the value compared, and equals that of the four samples for every achiral pair.

Continuum rungs, all from chirality radii and the law, set and material that ``contactlaws.recommend`` gives
for the reference's potential (``LJ-AIREBO``): ``fe-both`` (both walls deformable shells, periodic cell),
``fe`` (rigid master at the predicted relaxed radius), ``rigid`` at the predicted relaxed radii
(:mod:`contactlaws.relaxation`, the cheap predictive rung) and at the chirality radii, and ``fe-both`` with the
paper's LJ set and REBO+LJ constants. Records: ``benchmarks/results/validation``.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results" / "validation"
#: the reference potentials: LAMMPS settings of the statics, the walls' bond length [nm] (the intralayer potential's
#: own; the recommended set's a_cc) and the record tag
POTENTIALS = {
    "LJ-AIREBO": {"md": {"potential": "LJ", "intralayer": "airebo"}, "a_cc": 0.1397, "tag": "",
                  "label": "LJ inside AIREBO"},
    "KC-REBO": {"md": {"potential": "KC", "intralayer": "rebo"}, "a_cc": 0.14203, "tag": "KC--",
                "label": "KC between REBO walls"},
}
POTENTIAL = "LJ-AIREBO"


def use_potential(name: str) -> None:
    """Select the reference potential of the records, runs and tables (:data:`POTENTIALS`)."""
    global POTENTIAL
    if name not in POTENTIALS:
        raise SystemExit(f"--potential must be one of {sorted(POTENTIALS)}, got {name!r}")
    POTENTIAL = name
#: (label, inner, outer, kind); lengths: whole common periods closest to 10 nm
PAIRS = [
    ("z10-19", (10, 0), (19, 0), "zigzag"), ("z17-26", (17, 0), (26, 0), "zigzag"),
    ("z26-35", (26, 0), (35, 0), "zigzag"), ("z36-45", (36, 0), (45, 0), "zigzag"),
    ("a6-11", (6, 6), (11, 11), "armchair"), ("a10-15", (10, 10), (15, 15), "armchair"),
    ("a15-20", (15, 15), (20, 20), "armchair"), ("a21-26", (21, 21), (26, 26), "armchair"),
    ("c14.6-21.9", (14, 6), (21, 9), "chiral"),
]
MD_FTOL = 1e-4          # eV/A, as the ladder benchmark's statics
MD_FTOL_ARMCHAIR = 1e-6
#: the statics' load: the walls' relative centre-of-mass displacement (every atom free), as the shell engine spreads
#: it; the first records moved one ring of the inner tube and held one of the outer (``*--md_statics_ring.json``),
#: which lets the tube lag elastically behind the ring (KC zigzag: -12 % in amplitude, LJ under 1 %)
MD_LOADING = "distributed"
TARGET_LENGTH = 10.0    # nm


def md_box_min() -> float:
    """The statics' shortest periodic box [nm]: twice the interlayer cutoff, at least 2 nm, as the atoms rung's
    cell. Converged periodic statics do not depend on the box (whole common periods): LJ a15-20 gives 0.09684 nN
    per 10 nm in 9 and in 18 cells, KC a6-11 3.0662 nN in 10 and 20. Their 10 nm boxes of the first records left
    CG at force norms of 1e-3 eV/A (LJ a15-20: 5 % high); the records ``*md_statics_cg10nm.json`` keep them."""
    from cntstudies.lattice_walls import cutoff

    return max(2.0, 2.0 * cutoff(POTENTIAL))


def pair_geometry(inner, outer) -> dict[str, Any]:
    """Cells, length [nm], force period [nm] and the MD path of a pair."""
    from contactlaws.nanotube import TubePair

    pair = TubePair.from_indices(inner, outer, POTENTIALS[POTENTIAL]["a_cc"])
    T = pair.axial_period
    cells = max(1, round(TARGET_LENGTH / T))
    chiral = pair.inner.m not in (0, pair.inner.n)
    force_period = T if chiral else T / 2.0
    # chiral: the rigid force vanishes; a short path (as the ladder benchmark's Case 3), not one long period
    u = np.array([0.0, 0.05, 0.10, 0.15]) if chiral else force_period * np.array([0.0, 0.25, 0.5, 0.75])
    md_cells = max(1, math.ceil(md_box_min() / T - 1e-9))
    return {"cells": cells, "length": cells * T, "period": T, "force_period": force_period, "u": u.tolist(),
            "md_cells": md_cells, "md_length": md_cells * T,
            "chiral": bool(chiral), "gap_chirality": pair.gap, "radii_chirality": [pair.inner.radius, pair.outer.radius]}


def _record_path(label: str, rung: str) -> Path:
    return RESULTS / f"{label}--{POTENTIALS[POTENTIAL]['tag']}{rung}.json"


def _write(path: Path, rec: dict[str, Any]) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(rec, indent=1) + "\n")
    tmp.replace(path)


def md_ftol(kind: str) -> float:
    """The statics' force tolerance [eV/A] (LAMMPS: the 2-norm of the global force vector): 1e-6 for armchair pairs,
    whose force is a tenth of a nanonewton, and the chiral one (1e-4 nN), 1e-4 for the others. Measured on the four LJ armchair pairs: 1e-6 gives
    the same interlayer forces as 1e-4 to 1e-5 nN (CG stops on its line search first). The spring's pull differs
    from the interlayer force by up to 12 % (a21-26) at either tolerance; the interlayer force is the one
    compared."""
    return MD_FTOL_ARMCHAIR if kind in ("armchair", "chiral") else MD_FTOL


def run_md(label: str, inner, outer) -> dict[str, Any]:
    """Flexible LAMMPS statics of one pair; its record (also written)."""
    import warnings

    from cntatomistic.tubes import tube_statics

    geo = pair_geometry(inner, outer)
    ftol = md_ftol(next(k for lab, _, _, k in PAIRS if lab == label))
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = tube_statics(inner=inner, outer=outer, cells=geo["md_cells"], steps=geo["u"], ftol=ftol, max_iter=20000,
                          a_cc=POTENTIALS[POTENTIAL]["a_cc"], loading=MD_LOADING, **POTENTIALS[POTENTIAL]["md"])
    scale = geo["length"] / geo["md_length"]          # the box's loads per the pair's ~10 nm length
    P, R = ds.pullout_force.values * scale, ds.reaction.values * scale
    rec = {"label": label, "inner": list(inner), "outer": list(outer), "rung": "md statics", "potential": POTENTIAL,
           **geo, "pullout_force": P.tolist(), "units": "nN", "reaction": R.tolist(),
           "force_scale": scale, "force_scale_note": "loads of the md_cells box times length / md_length",
           "balance": float(np.abs(P - R).max() / max(np.ptp(P), 1e-300)),
           "residual_force_nN": ds.residual_force.values.tolist(),
           "relaxation_residual_force_nN": ds.attrs["relaxation_residual_force_nN"],
           "newton_polish": ds.attrs["newton_polish"],
           "relaxed_radii": ds.relaxed_radius.values.tolist(), "relaxed_gap": float(ds.attrs["relaxed_mean_gap_nm"]),
           "atoms": int(ds.attrs["atoms"]), "cg_iterations": ds.min_iterations.values.astype(int).tolist(),
           "wall_time_s": time.perf_counter() - t0, "wall_time_relax_s": float(ds.attrs["wall_time_relax_s"]),
           "ftol_eV_per_A": ftol, "a_cc_nm": POTENTIALS[POTENTIAL]["a_cc"], "lammps": POTENTIALS[POTENTIAL]["md"],
           "loading": MD_LOADING, "u_measured": ds.u_measured.values.tolist(),
           "boundary_conditions": ds.attrs["boundary_conditions"],
           "created": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
    _write(_record_path(label, "md_statics"), rec)
    return rec


def _init_worker(potential: str) -> None:
    use_potential(potential)


def md_main(jobs: int, only: list[str] | None) -> int:
    RESULTS.mkdir(parents=True, exist_ok=True)
    todo = [(lab, i, o) for lab, i, o, _ in PAIRS if (only is None or lab in only)
            and not _record_path(lab, "md_statics").exists()]
    todo.sort(key=lambda t: -sum(t[1]) - sum(t[2]))                     # largest first
    print(f"LAMMPS statics of {len(todo)} pairs on {jobs} processes: {[t[0] for t in todo]}", flush=True)
    with ProcessPoolExecutor(max_workers=jobs, initializer=_init_worker, initargs=(POTENTIAL,)) as pool:
        futures = {pool.submit(run_md, *t): t[0] for t in todo}
        for fut, lab in futures.items():
            try:
                rec = fut.result()
                print(f"{lab}: {rec['atoms']} atoms, amplitude {max(rec['pullout_force']) - min(rec['pullout_force']):.4f}"
                      f" nN, relaxed gap {rec['relaxed_gap']:.4f} nm, {rec['wall_time_s']:.0f} s", flush=True)
            except Exception as exc:                                   # the others go on; the record is missing
                print(f"{lab}: failed: {type(exc).__name__}: {exc}", flush=True)
    return 0


#: the continuum rungs: (name, fidelity, tubes.radii, law and set from the recommendation or given, material set)
#: (the closed form needs a global Fourier form; the recommended set's corrugation depends on each pair's curvature,
#: so the rigid quadrature is the cheap rung)
RUNGS = [("fe-both", "fe-both", "unrelaxed", None), ("fe", "fe", "predicted", None),
         ("rigid (predicted radii)", "rigid", "predicted", None),
         ("rigid (chirality radii)", "rigid", "unrelaxed", None),
         ("fe-both, paper LJ + REBO+LJ", "fe-both", "unrelaxed", ("mgs2024", "LJ", "REBO+LJ")),
         ("fe-both, atoms", "fe-both", "unrelaxed", None)]
#: rungs run only when named (``--rungs``) and tabulated only with ``--optional``: walls that respond as their
#: lattice (fe.walls = "lattice"; CNT(6,6) cannot carry it, so not every pair has a record)
OPTIONAL_RUNGS = [("fe-both, lattice walls", "fe-both", "unrelaxed", None)]
#: rungs that change the scene's FE settings (fe.interaction = "atoms": the walls interact through their atoms
#: with the reference's own interlayer potential, AIREBO's LJ or KC; :mod:`cntstudies.lattice_walls`)
RUNG_FE = {"fe-both, atoms": lambda: {"interaction": "atoms", "pair_potential": POTENTIAL},
           "fe-both, lattice walls": lambda: {"interaction": "atoms", "pair_potential": POTENTIAL, "walls": "lattice"}}
#: the fe-both rungs' rotation condition (cntstudies.orientation): the walls held at the mirror-symmetric orientation
#: of least energy, where the free statics' walls settle (LJ (15,15)@(20,20): 0.5 degrees at every loaded point);
#: "free" left the lattice walls' 6 x 20 mesh drifting off it (+4.3 % against +0.4 %); chiral pairs have none
#: and run free
ROTATION = "symmetric"
#: the rungs of LJ inside AIREBO only (the paper's LJ set)
LJ_ONLY = ("fe-both, paper LJ + REBO+LJ",)


def rungs() -> list[tuple]:
    """The rungs of the selected potential: the paper's LJ rung only against LJ inside AIREBO."""
    return RUNGS if POTENTIAL == "LJ-AIREBO" else [r for r in RUNGS if r[0] not in LJ_ONLY]


def scene_for(label: str, inner, outer, radii: str, calibration) -> Any:
    """The scene of one rung: the pair at the MD length, periodic FE cells, the MD's load points."""
    import contactlaws
    from cntstudies.scene import Scene

    geo = pair_geometry(inner, outer)
    if calibration is None:
        r = contactlaws.recommend(POTENTIAL)
        calibration = (r.law, r.parameter_set, r.material_set)
    law, pset, material = calibration
    return Scene.from_dict({"name": label, "tubes": {"inner": inner, "outer": outer, "unit_cells": geo["cells"],
                                                     "radii": radii},
                            "law": {"name": law, "parameters": pset, "below_limit": "ignore"},
                            "loading": {"mode": "pullout", "points": geo["u"]},
                            "fe": {"material": material, "periodic": True, "slave": "outer"}})


def run_rung(label: str, inner, outer, rung: tuple) -> dict[str, Any]:
    """One continuum rung of one pair; its record (also written)."""
    import warnings

    from cntstudies import fidelity

    name, fid, radii, calibration = rung
    sc = scene_for(label, inner, outer, radii, calibration)
    if name in RUNG_FE:
        sc = sc.with_changes(fe=RUNG_FE[name]())
    if fid == "fe-both":                # where the statics' walls, free to turn, settle: a symmetric orientation
        chiral = next(k for lab, *_, k in PAIRS if lab == label) == "chiral"      # none: free, as the statics
        sc = sc.with_changes(loading={"relative_rotation": "free" if chiral else ROTATION})
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            ds = fidelity.run(sc, fid)
        except Exception as exc:                               # recorded, never dropped
            rec = {"label": label, "rung": name, "status": f"failed: {type(exc).__name__}: {exc}"[:400]}
            _write(_record_path(label, _slug(name)), rec)
            return rec
    P = ds.pullout_force.values
    r_in, r_out = sc.resolved_radii
    rec = {"label": label, "rung": name, "fidelity": fid, "status": "ok", "law": sc.law.name,
           "parameter_set": sc.law.parameters, "material_set": sc.fe.material, "radii": radii,
           "relative_rotation": sc.loading.relative_rotation,
           "max_turn_rad": (float(np.abs(ds.inner_wall_rotation.values).max()) if "inner_wall_rotation" in ds else None),
           "inner_wall_rotation": (ds.inner_wall_rotation.values.tolist() if "inner_wall_rotation" in ds else None),
           "u": ds.u.values.tolist(), "pullout_force": P.tolist(), "amplitude": float(P.max() - P.min()),
           "wall_time_s": time.perf_counter() - t0, "size": int(ds.attrs.get("size", -1)),
           "size_kind": str(ds.attrs.get("size_kind", "")), "r_inner": r_in, "r_outer": r_out,
           "relaxed_gap": (float(ds.attrs["r_outer_relaxed"] - ds.attrs["r_inner_relaxed"])
                           if "r_outer_relaxed" in ds.attrs else r_out - r_in if radii == "predicted" else None),
           "mesh": json.loads(ds.attrs["mesh_selection"])["chosen"] if "mesh_selection" in ds.attrs else None}
    _write(_record_path(label, _slug(name)), rec)
    return rec


def _slug(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name).strip("_")


def continuum_main(only: list[str] | None, names: list[str] | None, rerun: bool) -> int:
    RESULTS.mkdir(parents=True, exist_ok=True)
    for lab, i, o, _ in PAIRS:
        if only is not None and lab not in only:
            continue
        for rung in rungs() + OPTIONAL_RUNGS:
            if (names is not None and rung[0] not in names) or (names is None and rung in OPTIONAL_RUNGS):
                continue
            if _record_path(lab, _slug(rung[0])).exists() and not rerun:
                continue
            rec = run_rung(lab, i, o, rung)
            print(f"{lab:<11} {rung[0]:<28} {rec['status'][:60]:<8} "
                  + (f"amplitude {rec['amplitude']:.4f} nN, {rec['wall_time_s']:.1f} s" if rec["status"] == "ok" else ""),
                  flush=True)
    return 0


def summarize(optional: bool = False) -> list[dict[str, Any]]:
    """One row per pair and rung: amplitude (max - min) and its error against the statics, the phase (the sign of
    the force at ``T_f/4`` against the statics'), the relaxed gap and its error, the wall time and the cost ratio;
    ``optional``: also the :data:`OPTIONAL_RUNGS` that have a record."""
    rows = []
    for lab, i, o, kind in PAIRS:
        path = _record_path(lab, "md_statics")
        if not path.exists():
            continue
        md = json.loads(path.read_text())
        P = np.asarray(md["pullout_force"])
        amp_md = float(P.max() - P.min())
        quarter = float(np.asarray(md["u"])[1])
        sign_md = float(np.sign(P[1]))
        rows.append({"pair": lab, "kind": kind, "rung": "md statics", "status": "ok", "amplitude": amp_md,
                     "error": 0.0, "phase": "-", "gap": md["relaxed_gap"], "gap_error": 0.0, "wall_time_s": md["wall_time_s"],
                     "cost_ratio": 1.0, "size": f"{md['atoms']} atoms"})
        for rung in rungs() + (OPTIONAL_RUNGS if optional else []):
            rp = _record_path(lab, _slug(rung[0]))
            if not rp.exists():
                continue
            rec = json.loads(rp.read_text())
            row = {"pair": lab, "kind": kind, "rung": rung[0], "status": rec["status"]}
            if rec["status"] == "ok":
                u, y = np.asarray(rec["u"]), np.asarray(rec["pullout_force"])
                at_quarter = float(np.interp(quarter, u, y))
                amp = amplitude_at(rec, md["u"])
                row.update(amplitude=amp, error=amp / amp_md - 1.0 if amp_md > 0 else math.nan,
                           phase=("right" if np.sign(at_quarter) == sign_md else "antiphase") if not md["chiral"] and
                           abs(at_quarter) > 1e-9 else "-",
                           gap=rec.get("relaxed_gap"), gap_error=(rec["relaxed_gap"] - md["relaxed_gap"]
                                                                 if rec.get("relaxed_gap") is not None else None),
                           wall_time_s=rec["wall_time_s"], cost_ratio=md["wall_time_s"] / max(rec["wall_time_s"], 1e-4),
                           size=f"{rec['size']} {rec['size_kind']}".strip())
            rows.append(row)
    return rows


def reference_change() -> str:
    """Markdown table: the first statics (10 nm boxes, CG alone, ``*md_statics_cg10nm.json``) against the
    converged ones (short boxes, CG and the Newton polish): amplitudes, the balance of the spring's pull and the
    interlayer force (max |P - R| over the amplitude), the forces left [nN] and the wall times [s]."""
    out = ["| pair | first statics [nN] | balance | converged statics [nN] | change | balance | forces left [nN] | "
           "box [nm] | time [s] (first, converged) |", "|" + "---|" * 9]
    for lab, *_ in PAIRS:
        old_p, new_p = _record_path(lab, "md_statics_cg10nm"), _record_path(lab, "md_statics")
        if not (old_p.exists() and new_p.exists()):
            continue
        old, new = json.loads(old_p.read_text()), json.loads(new_p.read_text())
        a_old, a_new = np.ptp(old["pullout_force"]), np.ptp(new["pullout_force"])
        b_old = np.abs(np.subtract(old["pullout_force"], old["reaction"])).max() / a_old
        left = max(r[0] for r in new["residual_force_nN"])
        out.append(f"| {lab} | {a_old:.4f} | {b_old:.1e} | {a_new:.4f} | {100 * (a_new / a_old - 1):+.2f} % | "
                   f"{new['balance']:.1e} | {left:.1e} | {new['md_length']:.2f} | {old['wall_time_s']:.0f}, "
                   f"{new['wall_time_s']:.0f} |")
    return "\n".join(out)


def amplitude_at(rec: dict[str, Any], points) -> float:
    """A rung's amplitude [nN] as the statics measure theirs: max - min at the statics' load points ``points``
    [nm] (every rung's path passes through them). Where a force curve is not a sinusoid (armchair pairs: the
    extremum moves off ``T_f/4``), max - min over the finer path would be larger than the statics can see."""
    u, y = np.asarray(rec["u"]), np.asarray(rec["pullout_force"])
    at = np.interp(np.asarray(points, float), u, y)
    return float(at.max() - at.min())


def _fmt(v: Any, spec: str, none: str = "-") -> str:
    return none if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, spec)


def table(rows: list[dict[str, Any]], markdown: bool) -> str:
    cols = ["pair", "rung", "amplitude [nN]", "vs statics", "phase", "relaxed gap [nm]", "gap error [nm]",
            "time [s]", "statics / rung", "size"]
    out = []
    for r in rows:
        if r["status"] != "ok":
            out.append([r["pair"], r["rung"], r["status"][:50]] + [""] * (len(cols) - 3))
            continue
        out.append([r["pair"], r["rung"], _fmt(r["amplitude"], ".4f"), _fmt(100 * r["error"], "+.1f") + " %"
                    if r["rung"] != "md statics" else "-", r["phase"], _fmt(r["gap"], ".4f"),
                    _fmt(r["gap_error"], "+.4f") if r["rung"] != "md statics" else "-", _fmt(r["wall_time_s"], ".3g"),
                    _fmt(r["cost_ratio"], ".3g") if r["rung"] != "md statics" else "-", r["size"]])
    if markdown:
        return "\n".join(["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)] + ["| " + " | ".join(x) + " |" for x in out])
    w = [max(len(c), *(len(x[k]) for x in out)) for k, c in enumerate(cols)]
    return "\n".join(["  ".join(c.ljust(w[k]) for k, c in enumerate(cols))] +
                     ["  ".join(x[k].ljust(w[k]) for k in range(len(cols))) for x in out])


def figure(rows: list[dict[str, Any]], path: str | Path) -> Path:
    """Amplitude error against the statics versus wall time, one colour per rung, one marker per pair kind; the
    statics' own times as black markers along the top with grey lines; the 3 % target as a line."""
    from matplotlib.lines import Line2D

    from cntstudies import plots

    plt = plots._plt()
    fig, ax = plt.subplots(figsize=(9.0, 4.8))
    names = [r[0] for r in rungs() + OPTIONAL_RUNGS if any(x["rung"] == r[0] for x in rows)]
    markers = {"zigzag": "o", "armchair": "s", "chiral": "^"}
    for r in rows:
        if r["rung"] == "md statics" or r["status"] != "ok" or r["kind"] == "chiral":
            continue
        ax.loglog(max(r["wall_time_s"], 1e-3), max(abs(r["error"]), 1e-4), markers[r["kind"]], ms=6, mec="k", mew=0.4,
                  color=f"C{names.index(r['rung'])}", alpha=0.85)
    md_rows = [r for r in rows if r["rung"] == "md statics" and r["kind"] != "chiral"]
    for r in md_rows:                # the statics' own times, per pair, along the top (their error is zero)
        ax.axvline(r["wall_time_s"], color="0.75", lw=0.8, zorder=0)
        ax.semilogx(r["wall_time_s"], 2.0, markers[r["kind"]], ms=6, color="k", mec="k")
    if md_rows:
        ax.text(min(r["wall_time_s"] for r in md_rows), 1.25, "LAMMPS statics (black, each pair's time)  ",
                ha="right", fontsize=8)
    ax.axhline(0.03, color="k", ls="--", lw=0.8)
    ax.text(0.01, 0.033, "3 %", fontsize=8, transform=ax.get_yaxis_transform())
    handles = [Line2D([], [], ls="none", marker="o", color=f"C{k}", mec="k", mew=0.4, label=n) for k, n in
               enumerate(names)]
    handles += [Line2D([], [], ls="none", marker=m, color="0.6", mec="k", mew=0.4, label=k) for k, m in markers.items()
                if k != "chiral"]
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    ax.set(xlabel="wall time [s] (2 shared cores)", ylabel="|amplitude error| against the flexible statics",
           title=f"predictive error versus cost, {len({r['pair'] for r in rows if r['kind'] != 'chiral'})} achiral "
                 f"pairs, {POTENTIALS[POTENTIAL]['label']}", ylim=(1e-4, 3))
    ax.title.set_fontsize(9)
    ax.grid(True, which="major", alpha=0.3)
    fig.tight_layout()
    return plots.save(fig, path, dpi=100)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--md", action="store_true", help="run the LAMMPS statics of the pairs without a record")
    ap.add_argument("--jobs", type=int, default=1, help="parallel LAMMPS processes (--md)")
    ap.add_argument("--pairs", nargs="*", default=None, help="labels of the pairs (default: all)")
    ap.add_argument("--run", action="store_true", help="run the continuum rungs without a record")
    ap.add_argument("--rungs", nargs="*", default=None, help="names of the rungs to run (default: all)")
    ap.add_argument("--rerun", action="store_true", help="with --run: also the rungs that have a record")
    ap.add_argument("--markdown", action="store_true", help="print the table as markdown")
    ap.add_argument("--optional", action="store_true", help="tabulate the optional rungs' records too")
    ap.add_argument("--figure", default=None, help="write the error-versus-cost figure (PNG)")
    ap.add_argument("--reference-change", action="store_true",
                    help="print the first statics against the converged ones (markdown)")
    ap.add_argument("--potential", default="LJ-AIREBO", choices=sorted(POTENTIALS),
                    help="the reference potential (default LJ-AIREBO)")
    args = ap.parse_args(argv)
    use_potential(args.potential)
    if args.md:
        return md_main(args.jobs, args.pairs)
    if args.reference_change:
        print(reference_change())
        return 0
    if args.run:
        continuum_main(args.pairs, args.rungs, args.rerun)
    rows = summarize(args.optional)
    if not rows:
        print(f"no records in {RESULTS}: run with --md (LAMMPS) and --run first", file=sys.stderr)
        return 1
    print(table(rows, args.markdown))
    if args.figure:
        print(f"wrote {figure(rows, args.figure)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
