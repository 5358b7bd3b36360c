#!/usr/bin/env bash
# Set up a virtual environment in .venv (if needed) and run the main job on built-in defaults:
# the paper's model-side results (verification kit, stackings, rigid-tube Cases 1-3) and a coarse
# shell FE run of Case 1 against the rigid fidelities, as archives in results/ (about a minute).
set -euo pipefail
cd "$(dirname "$0")/.."
# small element matrices: one BLAS thread is faster than many on a small machine
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
python3 -m venv .venv
. .venv/bin/activate
python -m pip install -q --upgrade pip
python -m pip install -q -e ".[plot,progress]" -e plugins/paper -e plugins/multishell
contactlaws paper -o results "$@"
