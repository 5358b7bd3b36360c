"""Figures users expect from the paper (matplotlib, extra ``[plot]``).

* :func:`energy_surface` -- ``Psi_flat(g_a, g_z)`` at fixed ``g_n`` (Fig. PES)
* :func:`sliding_paths` -- energy and tangential traction along the armchair
  path and the two zigzag paths (Figs. energy, F_AB1)
* :func:`sticking_limit` -- traction amplitude over ``g_n`` (Fig. F_max)
* :func:`pressure_curves` -- ``p(g_n)`` for AA, AB, SP (Fig. pressure_fit)
* :func:`fidelity_curves` -- pull-out force / moment of a comparison dataset
* :func:`surface_map` -- ``p``, ``t^1`` or ``t^2`` on the unrolled tube (Figs. 14-22)

Each returns the matplotlib Figure; :func:`save` writes it atomically.
"""
from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np


def _plt():
    try:
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt
    except ImportError:
        raise ImportError("figures need matplotlib: pip install 'graphene-contact[plot]'") from None
    return plt


def save(fig: Any, path: str | Path, dpi: int = 150) -> Path:
    """Write a figure atomically (temporary file, then rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.stem + ".", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight")
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def _periods(law):
    if law.lattice_periods is None:
        raise ValueError(f"law {law.name!r} has no lattice periods: no registry to plot")
    return law.lattice_periods


def energy_surface(law: Any, g_n: float = 0.3366, periods: float = 2.0, n: int = 121):
    """Contour of ``Psi`` [N/m] over ``(g_a, g_z)`` [nm] (Fig. PES)."""
    plt = _plt()
    la, lz = _periods(law)
    ga = np.linspace(0, periods * la, n)
    gz = np.linspace(0, periods * la, n)   # same extent as g_a (aspect 1)
    G = np.stack(np.meshgrid(ga, gz, indexing="ij"), axis=-1)
    gap = np.concatenate([np.full(G.shape[:-1] + (1,), g_n), G], axis=-1)
    E = law.evaluate(gap, 0).energy
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    cs = ax.contourf(ga, gz, E.T, levels=30, cmap="viridis")
    fig.colorbar(cs, ax=ax, label=r"$\Psi$ [N/m]")
    ax.set(xlabel=r"$g_a$ [nm]", ylabel=r"$g_z$ [nm]", aspect="equal",
           title=f"{law.name}:{law.parameter_set}, $g_n$ = {g_n} nm")
    return fig


def sliding_paths(law: Any, g_n: float = 0.3366, n: int = 241):
    """Energy and sliding-direction traction along the armchair path (g_z = 0) and the
    zigzag paths g_a = 0 and g_a = a_cc (Figs. energy, F_AB1)."""
    plt = _plt()
    la, lz = _periods(law)
    a_cc = la / 3.0
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex="col")
    s_a = np.linspace(0, 2 * la, n)
    s_z = np.linspace(0, 2 * lz, n)
    paths = [("armchair, $g_z$ = 0", 0, np.stack([np.full(n, g_n), s_a, np.zeros(n)], -1), 1),
             ("zigzag Path 1, $g_a$ = 0", 1, np.stack([np.full(n, g_n), np.zeros(n), s_z], -1), 2),
             ("zigzag Path 2, $g_a$ = $a_{cc}$", 1, np.stack([np.full(n, g_n), np.full(n, a_cc), s_z], -1), 2)]
    for label, col, gap, comp in paths:
        ev = law.evaluate(gap, 1)
        s = gap[:, comp]
        axes[0, col].plot(s, ev.energy, label=label)
        axes[1, col].plot(s, ev.traction[:, comp], label=label)
    for col, name in ((0, "$g_a$"), (1, "$g_z$")):
        axes[0, col].set(ylabel=r"$\Psi$ [N/m]")
        axes[1, col].set(xlabel=f"{name} [nm]", ylabel="sliding traction [GPa]")
        axes[0, col].legend(fontsize=8, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=2, frameon=False)
    fig.suptitle(f"{law.name}:{law.parameter_set} at $g_n$ = {g_n} nm")
    fig.tight_layout()                         # labels of neighbouring panels apart; legends above, off the curves
    return fig


def sticking_limit(law: Any, g_n: np.ndarray | None = None, n: int = 241):
    """Traction amplitude ``t_max - t_min`` [GPa] along the three paths over ``g_n`` (Fig. F_max)."""
    plt = _plt()
    la, lz = _periods(law)
    a_cc = la / 3.0
    gn = np.linspace(0.29, 0.5, 43) if g_n is None else np.asarray(g_n)
    s_a, s_z = np.linspace(0, la, n), np.linspace(0, lz, n)
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for label, ga, gz, comp in (("armchair", s_a, 0 * s_a, 1), ("zigzag Path 1", 0 * s_z, s_z, 2),
                                ("zigzag Path 2", a_cc + 0 * s_z, s_z, 2)):
        gap = np.stack(np.broadcast_arrays(gn[:, None], ga[None, :], gz[None, :]), axis=-1)
        t = law.evaluate(gap, 1).traction[..., comp]
        ax.semilogy(gn, t.max(axis=1) - t.min(axis=1), label=label)
    ax.set(xlabel=r"$g_n$ [nm]", ylabel=r"$t_{max} - t_{min}$ [GPa]", title=f"{law.name}:{law.parameter_set}")
    ax.legend()
    return fig


def pressure_curves(law: Any, g_n: np.ndarray | None = None):
    """Contact pressure ``p(g_n)`` [GPa] for AA, AB and SP stacking (Fig. pressure_fit)."""
    plt = _plt()
    la, _ = _periods(law)
    a_cc = la / 3.0
    gn = np.linspace(0.29, 0.6, 125) if g_n is None else np.asarray(g_n)
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for name, ga in (("AA", 0.0), ("AB", a_cc), ("SP", 1.5 * a_cc)):
        gap = np.stack([gn, np.full_like(gn, ga), np.zeros_like(gn)], axis=-1)
        ax.plot(gn, law.evaluate(gap, 1).traction[:, 0], label=name)
    ax.axhline(0, color="k", lw=0.5)
    ax.set(xlabel=r"$g_n$ [nm]", ylabel="p [GPa]", ylim=(-2, 15), title=f"{law.name}:{law.parameter_set}")
    ax.legend()
    return fig


#: a curve or field whose largest magnitude is below this [its units] is zero to round-off and drawn as zero
ROUND_OFF = 1e-10


def _label(da: Any, fallback: str) -> str:
    """An axis label from the variable's long name and units."""
    name = da.attrs.get("long_name", fallback)
    units = da.attrs.get("units", "")
    return f"{name} [{units}]" if units else name


def fidelity_curves(comparison: Any, references: Sequence[Any] = ()):
    """The output of :func:`cntstudies.ladder.compare` for every fidelity; a curve that is zero to round-off
    (every fidelity below :data:`ROUND_OFF`) is drawn as zero and said to be. ``references``: atomistic curves
    drawn over them as open markers (objects with ``label``, ``values``, ``curve``, in the comparison's
    units; e.g. :func:`cntstudies.md_reference.reference_curves`)."""
    plt = _plt()
    out = "pullout_force" if "pullout_force" in comparison else "twisting_moment"
    var = comparison[out].dims[-1]
    fig, ax = plt.subplots(figsize=(6, 4))
    ys = {str(f): np.asarray(comparison[out].sel(fidelity=f).values, float) for f in comparison.fidelity.values}
    ys = {f: y for f, y in ys.items() if not np.all(np.isnan(y))}
    peak = max((float(np.nanmax(np.abs(y))) for y in ys.values()), default=0.0)
    zero = peak < ROUND_OFF and not any(np.nanmax(np.abs(r.curve)) >= ROUND_OFF for r in references)
    for f, y in ys.items():
        tiny = float(np.nanmax(np.abs(y))) < ROUND_OFF                  # this curve alone is zero to round-off
        ax.plot(comparison[var], np.zeros_like(y) if tiny else y, marker=".", markersize=3,
                label=f"{f} (zero to round-off)" if tiny and not zero else f)
    for r, m in zip(references, "osD^v"):
        ax.plot(r.values, r.curve, m, mfc="none", mec="k", ms=6, ls="none", label=r.label)
    if zero:
        ax.set_ylim(-1, 1)
        ax.text(0.5, 0.6, f"zero at every fidelity (largest |value| {peak:.1e}, round-off)", transform=ax.transAxes,
                ha="center", fontsize=9)
    ax.set(xlabel=_label(comparison[var], var), ylabel=_label(comparison[out], out),
           title=comparison.attrs.get("scene", ""))
    ax.legend(fontsize=8, loc="best", framealpha=0.8)
    fig.tight_layout()
    return fig


def pareto(results: Any, cost: str = "wall_time", error: str = "error_max"):
    """Error against cost per model (a Pareto plot); ``results`` has dims ``(case, fidelity)``
    or ``(fidelity,)`` with ``status`` and a ``reference`` attribute (left out: its error is 0)."""
    plt = _plt()
    ds = results if "case" in results.dims else results.expand_dims(case=[results.attrs.get("scene", "")])
    ref = results.attrs.get("reference")
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for case in ds.case.values:
        r = ds.sel(case=case)
        keep = [f for f in r.fidelity.values if str(r.status.sel(fidelity=f).item()) == "ok" and f != ref]
        x = np.array([float(r[cost].sel(fidelity=f)) for f in keep])
        y = np.array([float(r[error].sel(fidelity=f)) for f in keep])
        order = np.argsort(x)
        ax.loglog(x[order], y[order], "o", label=f"case {case}")
        for k, (f, xi, yi) in enumerate(sorted(zip(keep, x, y), key=lambda t: t[1])):
            dy = 4 if k % 2 == 0 else -10                # neighbours in cost alternate above and below
            ax.annotate(str(f), (xi, yi), fontsize=7, xytext=(4, dy), textcoords="offset points")
    ax.set(xlabel=f"{cost} [{ds[cost].attrs.get('units', '')}]",
           ylabel=f"{error} [{ds[error].attrs.get('units', '')}]", title=f"error versus cost (reference: {ref})")
    ax.legend()
    return fig


def surface_map(field: Any, name: str = "pressure", radius: float | None = None):
    """A field over the unrolled tube: dims ``(z, theta)`` (rigid fields of
    :func:`contactlaws.rigid.surface_fields`) or ``(theta1, theta2)`` (shell FE
    fields at one step, e.g. ``ds.sel(field_step=3)``): axial [nm] and angle [rad].

    A field of both signs gets a diverging map centred on zero; a field of one sign a sequential map over its
    own range (a symmetric norm would draw it in one flat colour); a field constant to round-off is drawn
    flat and the title says so."""
    plt = _plt()
    da = field[name]
    ax_dim, ang_dim = da.dims
    z, th = da[ax_dim].values, da[ang_dim].values
    x = th * radius if radius is not None else th
    v = np.asarray(da.values, float)
    lo, hi = float(np.nanmin(v)), float(np.nanmax(v))
    scale = max(abs(lo), abs(hi))
    fig, ax = plt.subplots(figsize=(6, 3.5))
    note = ""
    if hi - lo <= ROUND_OFF * max(scale, 1.0):
        mesh = ax.pcolormesh(z, x, v.T, shading="auto", cmap="viridis", vmin=lo - 1.0, vmax=hi + 1.0)
        note = f" (constant {0.0 if scale < ROUND_OFF else lo:.4g} to round-off)"
    elif lo < -ROUND_OFF * scale and hi > ROUND_OFF * scale:
        mesh = ax.pcolormesh(z, x, v.T, shading="auto", cmap="RdBu_r", vmin=-scale, vmax=scale)
    else:
        mesh = ax.pcolormesh(z, x, v.T, shading="auto", cmap="viridis", vmin=lo, vmax=hi)
    bar = fig.colorbar(mesh, ax=ax, label=_label(da, name))
    bar.formatter.set_useOffset(False)                # absolute values on the bar (an offset text hits the title)
    bar.update_ticks()
    ax.set(xlabel="z [nm]", ylabel="s [nm]" if radius is not None else r"$\theta$ [rad]", title=f"{name}{note}")
    return fig
