#!/usr/bin/env bash
# Set up a virtual environment in .venv (if needed) and run the main job on built-in defaults:
# the paper's model-side results (verification kit, stackings, rigid-tube Cases 1-3) into results/.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m venv .venv
. .venv/bin/activate
python -m pip install -q --upgrade pip
python -m pip install -q -e ".[plot,progress]" -e plugins/paper -e plugins/multishell
contactlaws paper -o results "$@"
