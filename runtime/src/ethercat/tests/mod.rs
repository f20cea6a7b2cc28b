mod config;
#[cfg(feature = "ethercat")]
mod crab;
mod dc_align;
mod layout;
mod objects;
mod round_trip;
mod startup;
