//! The periodic cycle and what it decides: [`run()`] (the loop), [`supervisor`] (one cycle's
//! decisions), [`enable`] (the drives' power-up), [`watchdog`], [`stop`] (the reasons),
//! [`record`] (what each cycle records).

pub mod enable;
pub mod record;
pub mod run;
pub mod stop;
pub mod supervisor;
pub mod watchdog;

pub use record::{Phase, Record};
pub use run::{run, Control, Outcome, Sink};
pub use stop::StopReason;
pub use supervisor::Supervisor;
pub use watchdog::Watchdog;
