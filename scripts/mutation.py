#!/usr/bin/env python3
"""Mutation testing of one module against chosen tests (mutmut), in a scratch copy of the repository.

    python scripts/mutation.py src/shellfe/wallcontact.py tests/shellfe/test_walls_exact.py [more tests ...]
        [--workdir DIR] [--max-children 2] [--only GLOB [--only GLOB ...]] [--numpy]

mutmut (https://mutmut.readthedocs.io) makes one small plausible bug at a time (operators, constants,
dropped arguments) in the module and runs the tests against it; a *survivor* is a bug no test caught.
The run happens in a copy (``--workdir``, default a new temporary directory, kept for ``mutmut show``)
so the checkout is never touched. mutmut cannot mutate numba-compiled functions (``shellfe.compiled``);
the Python around them (dispatch, NumPy reference paths) is mutated. Include
``tests/shellfe/test_fast_paths.py`` (compiled against NumPy to 1e-12) in the tests so that both branches
are exercised; ``--numpy`` runs everything on the NumPy paths instead (``SHELLFE_COMPILED=0``). Prints the
counts and the survivors; review each (equivalent mutants are recorded as such in ``docs/testing.md``).
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("module", help="file to mutate, e.g. src/shellfe/wallcontact.py")
    ap.add_argument("tests", nargs="+", help="test files or node ids that should catch the mutants")
    ap.add_argument("--workdir", default="", help="scratch copy (default: a new temporary directory)")
    ap.add_argument("--max-children", type=int, default=2)
    ap.add_argument("--numpy", action="store_true", help="run on the NumPy paths only (SHELLFE_COMPILED=0)")
    ap.add_argument("--only", action="append", default=[],
                    help="mutant names to run (mutmut glob, e.g. 'shellfe.wallcontact.x*_RadialKinematics*'; repeatable)")
    args = ap.parse_args()
    module = Path(args.module)
    if not (ROOT / module).is_file() or module.suffix != ".py":
        ap.error(f"module {module} is not a Python file of this repository")
    for t in args.tests:
        if not (ROOT / t.split("::")[0]).exists():
            ap.error(f"test {t} not found")
    work = Path(args.workdir or tempfile.mkdtemp(prefix="mutation-"))
    if work.exists() and any(work.iterdir()):
        shutil.rmtree(work)
    work.mkdir(parents=True, exist_ok=True)
    for d in ("src", "tests", "plugins", "examples", "benchmarks"):
        shutil.copytree(ROOT / d, work / d, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    tests = ", ".join(f'"{t}"' for t in args.tests)
    cfg = (ROOT / "pyproject.toml").read_text()
    cfg += (f'\n[tool.mutmut]\nsource_paths = ["src/"]\nonly_mutate = ["{module.as_posix()}"]\n'
            f'pytest_add_cli_args_test_selection = [{tests}]\nalso_copy = ["plugins/", "examples/", "benchmarks/"]\n')
    (work / "pyproject.toml").write_text(cfg)
    env = {**os.environ, "SHELLFE_COMPILED": "0" if args.numpy else os.environ.get("SHELLFE_COMPILED", "1"),
           "OPENBLAS_NUM_THREADS": "1",
           "PYTHONPATH": os.pathsep.join([str(work / "mutants" / "src"), os.environ.get("PYTHONPATH", "")])}
    print(f"mutating {module} against {', '.join(args.tests)} in {work}", flush=True)
    cmd = [sys.executable, "-m", "mutmut", "run", "--max-children", str(args.max_children)]
    cmd += args.only
    rc = subprocess.call(cmd, cwd=work, env=env)

    def results() -> str:
        return subprocess.run([sys.executable, "-m", "mutmut", "results", "--all", "true"], cwd=work, env=env,
                              capture_output=True, text=True).stdout

    if all(ln.strip().endswith("not checked") for ln in results().splitlines() if ":" in ln):
        # mutmut 3.10 in a freshly generated tree can stop after its stats phase with "could not find any
        # test case" although the tests do reach the code; a second run in the same tree works
        print("\nno mutant was checked: running mutmut a second time in the same tree", flush=True)
        rc = subprocess.call(cmd, cwd=work, env=env)
    out = subprocess.CompletedProcess([], 0, stdout=results())
    lines = [ln.strip() for ln in out.stdout.splitlines() if ":" in ln]
    counts: dict[str, int] = {}
    for ln in lines:
        status = ln.rsplit(":", 1)[1].strip()
        counts[status] = counts.get(status, 0) + 1
    print("\nstatus counts:", ", ".join(f"{k} {v}" for k, v in sorted(counts.items())) or "(none)")
    survivors = [ln.rsplit(":", 1)[0] for ln in lines if ln.endswith("survived")]
    for s in survivors:
        print("  survived:", s)
    print(f"\ninspect one with: (cd {work} && python -m mutmut show NAME)")
    return rc


if __name__ == "__main__":
    raise SystemExit(main())
