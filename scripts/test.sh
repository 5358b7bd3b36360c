#!/usr/bin/env bash
# Set up a virtual environment in .venv (if needed) with the test and LAMMPS extras, and run the
# test suite (arguments go to pytest, e.g. -m slow for the heavier checks).
set -euo pipefail
cd "$(dirname "$0")/.."
# small element matrices: one BLAS thread is faster than many on a small machine
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
python3 -m venv .venv
. .venv/bin/activate
python -m pip install -q --upgrade pip
python -m pip install -q -e ".[test,md]" -e plugins/paper -e plugins/multishell
python -m pytest -q "$@"
