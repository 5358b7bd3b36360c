#!/usr/bin/env bash
# Set up a virtual environment in .venv (if needed) with the test and LAMMPS extras, and run the
# test suite (arguments go to pytest, e.g. -m slow for the heavier checks).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh "test,md"
python -m pytest -q "$@"
