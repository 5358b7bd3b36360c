#!/usr/bin/env bash
# Set up a virtual environment in .venv (if needed) and run the test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m venv .venv
. .venv/bin/activate
python -m pip install -q --upgrade pip
python -m pip install -q -e ".[test]" -e plugins/paper -e plugins/multishell
python -m pytest -q "$@"
