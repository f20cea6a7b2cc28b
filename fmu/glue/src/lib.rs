//! Shared FMI 2.0 Co-Simulation glue: exported C functions, state machine, argument checks, logging.
#![deny(missing_docs)]
