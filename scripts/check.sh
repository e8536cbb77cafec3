#!/usr/bin/env bash
# The project's one check, for developers and CI alike: install (torch CPU 2.13.0 first, from
# this disk's wheel, so that the train extra never pulls a CUDA build), then lint, type-check
# and run every test. Run it inside a virtual environment; .ci/run makes a fresh one.
set -euo pipefail
cd "$(dirname "$0")/.."
python -m pip install --quiet "torch==2.13.0"
python -m pip install --quiet -e ".[dev]"
ruff check .
ruff format --check .
mypy
# pytest exits 5 when it collects no test; `set -e` makes that (like any failure) fail the check.
python -m pytest -q
