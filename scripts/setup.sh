#!/usr/bin/env bash
# Create .venv (if needed) and install the toolkit, its plugins and the given extras into it.
# Usage: source scripts/setup.sh "test,md"   (run from the repository root)
set -euo pipefail
# small element matrices: one BLAS thread is faster than many on a small machine
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
python3 -m venv .venv
. .venv/bin/activate
python -m pip install -q --upgrade pip
python -m pip install -q -e ".[$1]" -e plugins/paper -e plugins/multishell -e plugins/reference
