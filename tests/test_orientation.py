"""The walls' orientation classes (``loading.relative_rotation = "symmetric"``): candidates and the per-step choice."""
import math

import numpy as np
import pytest

from cntstudies import orientation
from cntstudies.walls import WallsConfig
from shellfe.solve import PathResult, StepInfo


def _walk(energy, turn, fail=False):
    res = PathResult()
    for k, e in enumerate(energy):
        res.steps.append(StepInfo(s=0.1 * k, converged=True, iterations=1, residuals=[0.0], energy_norms=[], step_lengths=[]))
        res.states.append(np.full(3, turn + k))
        res.loads.append(0.1 * k)
    if fail:
        res.failure = StepInfo(s=0.1 * len(energy), converged=False, iterations=9, residuals=[1.0], energy_norms=[], step_lengths=[])
    return {"res": res, "relax": f"relax {turn}", "turns": [np.array([turn, 0.0])] * len(energy), "energy": energy}


def test_each_step_keeps_the_walk_of_least_energy_and_the_shortest_walk_ends_the_path():
    a = _walk([-1.0, -2.0, -3.0, -4.0], 0.1)
    b = _walk([-1.5, -1.0, -3.5], 0.2, fail=True)
    w = orientation.least_energy([a, b], PathResult)
    assert w["chosen"] == [1, 0, 1]
    assert [t[0] for t in w["turns"]] == [0.2, 0.1, 0.2]
    assert w["energy"] == [-1.5, -2.0, -3.5] and w["relax"] == "relax 0.2"
    assert [q[0] for q in w["res"].states] == [0.2, 1.1, 2.2] and w["res"].loads == pytest.approx([0.0, 0.1, 0.2])
    assert w["res"].failure is b["res"].failure and not w["res"].converged
    one = orientation.least_energy([a], PathResult)
    assert one["chosen"] == [0, 0, 0, 0] and one["res"] is a["res"]


def test_candidates_follow_the_rotation_condition_and_the_interaction():
    held = WallsConfig(walls=((10, 10), (15, 15)))
    assert [t.tolist() for t in orientation.candidate_turns(held)] == [[0.0, 0.0]]
    sym = held.model_copy(update={"loading": held.loading.model_copy(update={"relative_rotation": "symmetric"})})
    assert [t.tolist() for t in orientation.candidate_turns(sym)] == [[0.0, 0.0]]        # the law: no torque
    atoms = sym.model_copy(update={"interaction": "atoms"})
    turns = orientation.candidate_turns(atoms)
    assert len(turns) == 2 and all(t[1] == 0.0 for t in turns)
    assert sorted(round(math.degrees(t[0]), 6) for t in turns) == [-2.0, 1.0]
    coprime = atoms.model_copy(update={"walls": ((6, 6), (11, 11))})
    assert len(orientation.candidate_turns(coprime)) == 1                                 # no torque to speak of
    with pytest.raises(ValueError, match="is for two walls"):
        orientation.candidate_turns(atoms.model_copy(update={"walls": ((5, 5), (10, 10), (15, 15))}))


def test_symmetric_is_refused_where_no_orientation_is_symmetric():
    from cntstudies.loading import Loading

    with pytest.raises(ValueError, match="'symmetric' is for pull-out"):
        Loading(mode="twist", relative_rotation="symmetric")
    chiral = WallsConfig(walls=((6, 3), (10, 5)), interaction="atoms")
    chiral = chiral.model_copy(update={"loading": chiral.loading.model_copy(update={"relative_rotation": "symmetric"})})
    with pytest.raises(ValueError, match="no common mirror or glide plane"):
        orientation.candidate_turns(chiral)
