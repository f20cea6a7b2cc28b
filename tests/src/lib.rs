//! Shared test support: proptest strategies over the Dual-V's workspace and the fixed-seed
//! configuration every property test uses, a counting allocator, and the reader of the
//! workspace's own sources that checks the rules of the tree. The tests are in `tests/`.
#![deny(missing_docs)]

pub mod counting_alloc;
pub mod source_scan;
pub mod strategies;
