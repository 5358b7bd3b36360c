"""The walls' relative orientation in pull-out, ``loading.relative_rotation = "symmetric"`` (fidelity ``fe-both``).

Statics that prescribe only the walls' axial separation leave their relative rotation to the registry, and the
lattice answers by symmetry: a plane that maps both walls onto themselves makes the registry's moment vanish at
every ``u`` (:mod:`cntatomistic.symmetry`). Measured in flexible LJ statics of CNT(15,15) in CNT(20,20)
(``docs/validation.md``): the inner wall sits at the predicted 0.5 degrees from the built orientation at every
loaded point (8.72687e-3 rad against 8.72665e-3). A mesh breaks that symmetry a little, so walls left free on it
drift along a nearly flat moment (from 2e-3 to 1.5e-2 rad on 6 x 20 to 9 x 30 meshes), and the force with them
(+4.3 % on 6 x 20, against +0.4 % held at the predicted orientation).

So each class of symmetric orientations (:func:`cntatomistic.symmetry.symmetric_orientations`) is walked with the
inner wall's frame held there, and at each load the class of least total energy is kept (the statics' own
choice: a class stable at every loaded point of that pair has the least energy there). Walls whose symmetry
orders share no factor feel a torque only at the ``lcm``-th harmonic, nothing measurable: they walk one class, the
one nearest the built orientation. Walls that interact through the law have no torque at all (the law's energy
does not see the turn) and are walked as built.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np


def candidate_turns(cfg) -> list[np.ndarray]:
    """Each candidate's frame turn of every wall [rad] (a :class:`cntstudies.walls.WallsConfig`): one zero turn
    unless ``loading.relative_rotation = "symmetric"`` (module docstring)."""
    n = len(cfg.walls)
    if cfg.loading.relative_rotation != "symmetric" or cfg.interaction != "atoms":
        return [np.zeros(n)]
    if n != 2:
        raise ValueError(f"loading.relative_rotation = 'symmetric' is for two walls (got {n}): the orientation of "
                         "three or more walls is not one turn; use 'free'")
    from cntatomistic.symmetry import symmetric_orientations

    inner, outer = cfg.walls
    phis = symmetric_orientations(inner, outer, cfg.a_cc)
    if not phis:
        raise ValueError(f"loading.relative_rotation = 'symmetric': CNT{inner} in CNT{outer} have no common mirror "
                         "or glide plane (a chiral wall); use 'free'")
    if math.gcd(math.gcd(*inner), math.gcd(*outer)) == 1:       # no torque to speak of: one class suffices
        phis = phis[:1]
    return [np.array([phi, 0.0]) for phi in phis]


def least_energy(walks: list[dict[str, Any]], make_result: Callable[[], Any]) -> dict[str, Any]:
    """One walk from several (each a dict with ``res`` (a :class:`shellfe.solve.PathResult`), ``relax`` (its
    relaxation), ``turns`` (the frame turns per step) and ``energy`` (the total energy per step [nN nm])): at each
    step the walk of least energy; the result ends where the shortest walk ends (with its failure), and keeps
    ``relax`` of the walk chosen first and ``chosen`` (the walk's index per step). ``make_result``: an empty
    ``PathResult``."""
    if len(walks) == 1:
        return {**walks[0], "chosen": [0] * len(walks[0]["res"].states)}
    n = min(len(w["res"].states) for w in walks)
    energies = np.array([np.asarray(w["energy"][:n], float) for w in walks])
    chosen = [int(k) for k in np.argmin(energies, axis=0)] if n else []
    res = make_result()
    for k, c in enumerate(chosen):
        r = walks[c]["res"]
        res.steps.append(r.steps[k])
        res.states.append(r.states[k])
        res.loads.append(r.loads[k])
    short = min(walks, key=lambda w: len(w["res"].states))
    res.failure = short["res"].failure
    first = walks[chosen[0]] if chosen else walks[0]
    return {"res": res, "relax": first["relax"], "turns": [walks[c]["turns"][k] for k, c in enumerate(chosen)],
            "energy": [float(energies[c, k]) for k, c in enumerate(chosen)], "chosen": chosen}
