#!/usr/bin/env bash
# FMI interop tests with fmpy: installs fmpy into .venv, builds the FMUs, runs pytest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
"$root/scripts/setup-fmpy.sh"
cd "$root"
exec "$root/.venv/bin/python" -m pytest -q "$root/tests/interop" "$@"
