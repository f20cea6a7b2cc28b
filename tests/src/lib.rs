//! Cross-crate property tests and shared proptest strategies.
#![deny(missing_docs)]
