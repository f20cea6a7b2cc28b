//! The reference experiment in closed loop, in both timings: `cargo run --release -p
//! dualv-verification --bin dualv-experiment`.
fn main() {}
