"""Nanotube scenes: config validation, TOML, CLI, a coarse Case 1 pull-out."""
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

from contactlaws import archive
from cntstudies.shell_cli import main
from cntstudies.shell_scene import LoadingConfig, MeshConfig, SceneConfig, load_scene, run_scene

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "scenes"


def test_config_validation():
    with pytest.raises(ValidationError, match="n_axial"):
        MeshConfig(degree=3, n_axial=7)
    with pytest.raises(ValidationError, match="chirality"):
        SceneConfig(inner=(-1, 0))
    with pytest.raises(ValidationError):
        SceneConfig(slave="middle")
    with pytest.raises(ValidationError):
        SceneConfig(unknown_key=1)


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.toml")), ids=lambda p: p.name)
def test_example_scenes_are_scenes_with_both_shell_views(path):
    from cntstudies.scene import Scene
    from cntstudies.shell_configs import fe_both_config, fe_config

    scene = Scene.from_toml(path)
    cfg = fe_config(scene)
    geo = cfg.resolved()
    assert geo["length"] == pytest.approx(scene.tubes.resolved_length) and geo["master_radius"] > 0.9
    assert geo["master_radius"] == scene.tubes.resolved_radii[1 if scene.fe.slave == "inner" else 0]
    assert geo["load_max"] == pytest.approx(scene.path_values()[-1]) and cfg.loading.kind == scene.loading.mode
    both = fe_both_config(scene)
    assert both.walls == (scene.tubes.inner, scene.tubes.outer) and both.law_parameters == scene.law.parameters


SMALL_SCENE = """name = "small"
[tubes]
inner = [10, 0]
outer = [19, 0]
unit_cells = 4
[loading]
mode = "pullout"
stop = 0.1
steps = 2
[fe]
degree = 2
n_axial = 4
n_circ = 32
"""


@pytest.mark.parametrize("command,fidelity", [("run", "fe"), ("walls", "fe-both")])
def test_shellfe_runs_a_scene_file_as_its_fidelity(tmp_path, command, fidelity, capsys):
    from cntstudies.fidelity import run
    from cntstudies.scene import Scene

    path = tmp_path / "small.toml"
    path.write_text(SMALL_SCENE)
    assert main([command, str(path), "-o", str(tmp_path / "r.nc"), "--no-progress"]) == 0
    assert f"{fidelity}: 3 steps" in capsys.readouterr().out
    got = archive.read(tmp_path / "r.nc")
    want = run(Scene.from_toml(path), fidelity)
    assert got.attrs["fidelity"] == fidelity
    np.testing.assert_allclose(got["pullout_force"].values, want["pullout_force"].values, rtol=1e-9, atol=1e-12)


def test_shellfe_still_reads_the_engine_config(tmp_path, capsys):
    path = tmp_path / "engine.toml"
    path.write_text('name = "small-engine"\ninner = [10, 0]\nouter = [19, 0]\nlength = 1.68\n'
                    '[mesh]\ndegree = 2\nn_axial = 5\nn_circ = 32\n[loading]\nkind = "pullout"\nmax = 0.1\n'
                    'n_steps = 2\n')
    assert main(["run", str(path), "-o", str(tmp_path / "e.nc"), "--no-progress"]) == 0
    assert "3 converged steps" in capsys.readouterr().out and load_scene(path).name == "small-engine"
    bad = tmp_path / "bad.toml"
    bad.write_text('[tubes]\ninner = [10, 0]\nouter = [9, 0]\n')
    assert main(["run", str(bad), "-o", str(tmp_path / "b.nc")]) == 2
    assert "invalid scene" in capsys.readouterr().err


def test_case1_resolved_geometry():
    geo = SceneConfig().resolved()
    assert geo["slave_radius"] == pytest.approx(1.0013, abs=1e-4)
    assert geo["master_radius"] == 1.3466 and geo["length"] == 10.0584
    assert geo["load_max"] == pytest.approx(3 * 0.1397)
    geo = SceneConfig(slave="outer").resolved()
    assert geo["slave_radius"] == pytest.approx(1.3479, abs=1e-4) and geo["master_radius"] == 1.0036


def test_case1_pullout_coarse(tmp_path):
    """Coarse mesh, 8 steps over one axial period: periodic with l_a/2, sign and size of the force."""
    cfg = SceneConfig(mesh=MeshConfig(degree=2, n_axial=5, n_circ=48), loading=LoadingConfig(n_steps=8),
                      progress=False, fields_at=(2,), field_grid=(5, 16))
    ds = run_scene(cfg)
    assert ds.attrs["converged"] == 1
    P = ds["pullout_force"].values
    u = ds["u"].values
    la = 3 * 0.1397
    assert u[-1] == pytest.approx(la)
    assert np.allclose(P[:5], P[4:], atol=1e-6)                  # period l_a / 2
    assert abs(P[0]) < 1e-6 and P[1] < 0                           # P = -P_max sin(4 pi u / l_a)
    assert np.allclose(P, ds["pullout_force_reaction"].values, atol=1e-5 * abs(P).max())
    assert 1.5 < -P[1] < 2.5
    assert -6e-4 < ds.attrs["slave_axial_strain"] < -1e-4             # Sec. 6.2: -3.9e-4 (inner)
    assert "pressure" in ds and 2 in ds.field_step.values
    out = archive.write(ds, tmp_path / "r.nc")
    back = archive.read(out)
    assert back["pullout_force"].attrs["units"] == "nN"


def test_cli_run(tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text('inner = [26, 0]\nouter = [35, 0]\n[mesh]\ndegree = 2\nn_axial = 3\nn_circ = 32\n'
                     '[loading]\nn_steps = 2\n')
    assert main(["run", str(scene), "-o", str(tmp_path / "o.nc"), "--no-progress"]) == 0
    assert (tmp_path / "o.nc").exists()
    bad = tmp_path / "bad.toml"
    bad.write_text('inner = [26, 0]\n[mesh]\nn_axial = 2\ndegree = 2\n')
    assert main(["run", str(bad), "-o", str(tmp_path / "b.nc")]) == 2


def test_case1_stiff_limit_recovers_rigid_analytical_force():
    """A 100x stiffer slave with the master at its chirality radius: P_max -> 1.7235 nN (App. D)."""
    from contactlaws.nanotube import TubePair

    pair = TubePair.from_indices((26, 0), (35, 0))
    cfg = SceneConfig(master_radius=pair.outer.radius, progress=False,
                      material_overrides=dict(lam=4827.0, mu=13142.0, c_b=3540.0),
                      mesh=MeshConfig(degree=2, n_axial=3, n_circ=32), loading=LoadingConfig(n_steps=8))
    P = run_scene(cfg)["pullout_force"].values
    assert P[1] == pytest.approx(-1.7235, rel=3e-3)       # u = l_a/8: sin(4 pi u / l_a) = 1
    assert P[3] == pytest.approx(1.7235, rel=3e-3)


def test_case1_outer_slave_same_sign_convention():
    """Either tube as slave: P = dPi/du of the inner relative to the outer has the same sign."""
    cfg = SceneConfig(slave="outer", mesh=MeshConfig(degree=2, n_axial=5, n_circ=48),
                      loading=LoadingConfig(n_steps=8), progress=False)
    ds = run_scene(cfg)
    P = ds["pullout_force"].values
    assert ds.attrs["converged"] == 1 and P[1] < 0 and 1.5 < -P[1] < 2.5
    assert np.allclose(P, ds["pullout_force_reaction"].values, atol=1e-5 * abs(P).max())
    assert 1e-4 < ds.attrs["slave_axial_strain"] < 6e-4           # Sec. 6.2: +3.6e-4 (outer)


def test_case1_twist_moment_vanishes():
    cfg = SceneConfig(mesh=MeshConfig(degree=2, n_axial=5, n_circ=48),
                      loading=LoadingConfig(kind="twist", n_steps=3), progress=False)
    ds = run_scene(cfg)
    M = ds["twisting_moment"].values
    assert ds.attrs["converged"] == 1 and ds["phi"].values[-1] == pytest.approx(2 * np.pi / 26 / 35 * 1, rel=1e-9)
    assert np.abs(M).max() < 1e-3                                  # nN nm; the paper's FE gives zero
    assert np.allclose(M, ds["twisting_moment_reaction"].values, atol=1e-9)


def test_case1_surface_fields_follow_paper_pattern():
    """Sec. 6.2.2: the pressure is uniform at g_a = l_a/4, it varies circumferentially at g_a = 0."""
    cfg = SceneConfig(mesh=MeshConfig(degree=2, n_axial=5, n_circ=48), loading=LoadingConfig(n_steps=8),
                      progress=False, fields_at=(0, 2), field_grid=(5, 64))
    ds = run_scene(cfg)
    p0, p2 = ds["pressure"].sel(field_step=0).values, ds["pressure"].sel(field_step=2).values
    assert np.ptp(p2) < 0.05 * np.ptp(p0)
    assert p0.mean() < 0                                              # attraction (Table cnt_geo_after_relax)
    mid = ds["theta1"].size // 2
    assert np.abs(ds["t1"].sel(field_step=0).values[mid]).max() < 1e-3 * np.abs(ds["t2"].sel(field_step=0).values).max()
