"""Studies resume only what is unchanged, and their inputs are read strictly (issue 12, class 2)."""
from __future__ import annotations

import pytest

from cntstudies.scene import Scene
from cntstudies.study import load_study, run_study, task_key


def _scenes(steps=4, law_set=None):
    sc = [Scene.paper_case(1, loading={"steps": steps})]
    if law_set:
        sc = [s.with_changes(law={"parameters": law_set}) for s in sc]
    return sc


def test_resume_reruns_a_task_whose_scene_or_law_changed(tmp_path):
    first = run_study(_scenes(), ["analytical"], tmp_path, progress=False)
    assert [o.status for o in first] == ["done"]
    assert [o.status for o in run_study(_scenes(), ["analytical"], tmp_path, progress=False)] == ["skipped"]
    changed = run_study(_scenes(steps=6), ["analytical"], tmp_path, progress=False)     # same name, other path
    assert [o.status for o in changed] == ["rerun"]
    from contactlaws import archive

    assert archive.read(tmp_path / "case1-pullout__analytical.nc").sizes["u"] == 7
    other_law = run_study(_scenes(steps=6, law_set="KC"), ["analytical"], tmp_path, progress=False)
    assert [o.status for o in other_law] == ["rerun"]
    assert task_key(_scenes()[0], "analytical") != task_key(_scenes()[0], "rigid")
    assert task_key(_scenes()[0], "analytical") == task_key(_scenes()[0], "analytical")


ONE = '[[scenes]]\nname = "c1"\ntubes = { inner = [26, 0], outer = [35, 0] }\n'


@pytest.mark.parametrize("text,match", [
    ('fidelities = ["analytical"]\nfidelity = ["rigid"]\n' + ONE, r"unknown key\(s\) \['fidelity'\]"),
    ('fidelities = "analytical"\n' + ONE, "must be a list of names"),
    ('fidelities = []\n' + ONE, "fidelities is empty"),
    ('fidelities = ["analytical"]\n', r"needs one or more \[\[scenes\]\]"),
    ('fidelities = ["analytical"]\n[[scenes]]\nname = "a__b"\ntubes = { inner = [26, 0], outer = [35, 0] }\n',
     "may not contain '__'"),
])
def test_a_study_file_is_read_strictly(tmp_path, text, match):
    f = tmp_path / "study.toml"
    f.write_text(text)
    with pytest.raises(ValueError, match=match):
        load_study(f)


def test_run_study_refuses_a_string_or_empty_fidelity_list(tmp_path):
    with pytest.raises(ValueError, match="must be a list of names"):
        run_study(_scenes(), "analytical", tmp_path, progress=False)
    with pytest.raises(ValueError, match="fidelities is empty"):
        run_study(_scenes(), [], tmp_path, progress=False)
    assert not any(tmp_path.iterdir())                            # nothing ran, nothing written
