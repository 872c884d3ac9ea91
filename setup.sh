#!/usr/bin/env bash
# Create (or update) the project virtualenv in .venv with everything the package, the
# pipeline and the tests need. torch is pinned to the local CPU build by constraints.txt.
set -euo pipefail
cd "$(dirname "$0")"
PYTHON=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$PYTHON" -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -c constraints.txt -e ".[dev]"
