#!/usr/bin/env bash
# The main job: the paper's reference experiment in closed loop, in both timings (classical
# and proposed), through the FMI C ABI: builds the DualVController and DualVPlant FMUs into
# out/fmu, runs the shipped closed-loop system (harness/systems/dualv_closed_loop.ssd) with
# the dualv-harness master, writes out/closed_loop_{classical,proposed}.csv and prints a
# side-by-side summary beside the Rust-only reference run (out/closed_loop_*_rust.csv).
# Extra arguments go to dualv-experiment (e.g. --feedforward exact, --no-projection).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
cargo run --quiet --release -p dualv-fmu-pack -- out/fmu
cargo run --quiet --release -p dualv-verification --bin dualv-experiment -- \
    --through both --fmu-dir out/fmu --out out "$@"
