#!/usr/bin/env bash
# The project's one check, for developers and CI alike: install (torch 2.13.0 first: on these
# machines pip's configuration finds the CPU wheel on disk, so the train extra's torch>=2.8 is
# already met and no CUDA build is pulled), then lint, type-check and run every test. Run it
# inside a virtual environment; .ci/run makes a fresh one.
set -euo pipefail
cd "$(dirname "$0")/.."
python -m pip install --quiet "torch==2.13.0"
python -m pip install --quiet -e ".[dev]"
ruff check .
ruff format --check .
mypy
# pytest exits 5 when it collects no test; `set -e` makes that (like any failure) fail the check.
python -m pytest -q
