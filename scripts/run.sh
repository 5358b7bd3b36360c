#!/usr/bin/env bash
# Set up a virtual environment in .venv (if needed) and run the main job on built-in defaults:
# the paper's model-side results (verification kit, stackings, rigid-tube Cases 1-3) and a coarse
# shell FE run of Case 1 against the rigid fidelities, as archives in results/ (about a minute).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh "plot,progress,fast"
contactlaws paper -o results "$@"
