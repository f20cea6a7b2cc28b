#!/usr/bin/env bash
# Every test of the project, on a fresh machine: installs what the tests need (fmpy,
# libcosimpy, lxml and pytest into .venv), builds the two FMUs and dualv-harness, runs the
# Rust tests of the whole workspace, then the FMI interop tests with fmpy and libcosim. CI
# runs exactly this (.ci/run).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

echo "== fmpy, libcosimpy, lxml, pytest and pysoem into .venv"
scripts/setup-python.sh

echo "== chromium (the report's rendering test)"
command -v chromium >/dev/null || { apt-get update && apt-get install -y chromium; }

echo "== build the FMUs into out/fmu"
cargo run --quiet --release -p dualv-fmu-pack -- out/fmu

echo "== dualv-harness into target/release (cargo install --path harness puts it on PATH)"
cargo build --quiet --release -p dualv-harness --bin dualv-harness

echo "== the model builds without std (for the drive runtime and any target)"
cargo build --quiet -p dualv-model --no-default-features

echo "== Rust tests (workspace)"
export DUALV_FMU_DIR="$root/out/fmu"
# The interop tests that need pysoem and a network namespace fail here instead of skipping.
export DUALV_REQUIRE_INTEROP=1
cargo test --workspace --quiet

echo "== the EtherCAT backend's ethercrab side (feature ethercat, off in the workspace build)"
cargo test --quiet -p dualv-runtime --features ethercat --lib --test ethercat_pdu_loop --test ethercat_coe --test ethercat_closed_loop --test ethercat_dc_lock --test ethercat_faults --test ethercat_restart --test config --test ethercat_veth --test ethercat_pysoem --test ethercat_drive_over_veth

echo "== FMI interop tests (fmpy, libcosim)"
.venv/bin/python -m pytest -q tests/interop

echo "== verification report (--quick) into out/report"
cargo run --quiet --release -p dualv-verification --bin dualv-report -- \
    --quick --fmu-dir out/fmu --out out/report
