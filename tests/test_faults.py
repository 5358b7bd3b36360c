"""Fault injection (issue 12): a process killed with SIGKILL while it writes an archive or runs a study
loses nothing that was complete, leaves no file that looks complete but is not, and a rerun finishes."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from contactlaws import archive

WRITER = """
import sys, numpy as np, xarray as xr
from contactlaws import archive
n = int(sys.argv[2])
ds = xr.Dataset({"energy": ("g_n", np.linspace(0, 1, n))}, coords={"g_n": np.linspace(0.3, 0.6, n)})
ds = archive.annotate(ds)
ds.attrs.update(archive.provenance("test", None, version=int(sys.argv[3])))
archive.write(ds, sys.argv[1])
print("written", flush=True)
if len(sys.argv) > 4:
    while True:                       # keep rewriting until killed
        archive.write(ds, sys.argv[1])
"""


def _py(*args, **kw):
    return subprocess.Popen([sys.executable, "-c", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, **kw)


@pytest.mark.skipif(os.name != "posix", reason="SIGKILL")
def test_sigkill_during_writes_keeps_the_last_complete_archive(tmp_path):
    target = tmp_path / "a.nc"
    first = _py(WRITER, str(target), "1000", "1")
    assert first.wait(timeout=60) == 0 and archive.read(target).attrs["version"] == 1
    busy = _py(WRITER, str(target), "2000000", "2", "loop")             # about 16 MB per write
    assert busy.stdout.readline().strip() == b"written"
    time.sleep(0.3)                                                    # inside one of the rewrites
    busy.send_signal(signal.SIGKILL)
    busy.wait(timeout=30)
    ds = archive.read(target)                                          # complete: the old or a new version
    assert ds.attrs["version"] in (1, 2) and ds.sizes["g_n"] in (1000, 2000000)
    orphans = list(tmp_path.glob(".a.nc.*.tmp"))
    last = _py(WRITER, str(target), "10", "3")
    assert last.wait(timeout=60) == 0
    assert archive.read(target).attrs["version"] == 3
    assert not any(p.exists() for p in orphans)                        # the killed writer's temporary is gone
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.nc"]


STUDY = """
import sys
from cntstudies.scene import Scene
from cntstudies.study import run_study
scenes = [Scene.paper_case(c, loading={"steps": 40}) for c in (1, 2, 3)]
run_study(scenes, ["rigid"], sys.argv[1], progress=False)
"""


@pytest.mark.skipif(os.name != "posix", reason="SIGKILL")
def test_a_study_killed_midway_resumes_where_it_stopped(tmp_path):
    from cntstudies.scene import Scene
    from cntstudies.study import run_study

    proc = _py(STUDY, str(tmp_path))
    t0 = time.time()
    while not list(tmp_path.glob("*__rigid.nc")) and time.time() - t0 < 60:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    done = {p.name for p in tmp_path.glob("*__rigid.nc")}
    assert 1 <= len(done) <= 3
    for p in tmp_path.glob("*__rigid.nc"):
        archive.read(p)                                               # every file that exists is complete
    scenes = [Scene.paper_case(c, loading={"steps": 40}) for c in (1, 2, 3)]
    outcomes = run_study(scenes, ["rigid"], tmp_path, progress=False)
    status = {f"{o.scene}__{o.fidelity}.nc": o.status for o in outcomes}
    assert all(status[n] == "skipped" for n in done)
    assert all(s in ("done", "skipped") for s in status.values()) and len(status) == 3
    assert not [p for p in Path(tmp_path).iterdir() if p.name.endswith(".tmp")]
