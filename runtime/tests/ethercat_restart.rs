//! A bus started again and again in one process (feature `ethercat`): each start takes a
//! PDU storage and each drop gives it back, also after a refused start-up or a transport
//! that could not start, so the process holds one storage, not one per start (issue 10:
//! every start leaked about 18 KB). Alone in its test binary: the count is the process's.
#![cfg(feature = "ethercat")]

mod common;
mod emulator;

use common::short_program;
use dualv_runtime::ethercat::startup::Identity;
use dualv_runtime::ethercat::{pdu_storages, EthercatBus, Refused, Transport};
use emulator::rig::{bus_config, line_of, pace, served, start, IDENTITY};

/// Issue 10: five starts to OP, a refused start-up and a transport that could not start,
/// one after the other, use one PDU storage.
#[test]
fn issue_10_a_bus_started_again_reuses_its_pdu_storage() {
    let config = bus_config("", [""; 4]);
    let program = short_program(&config);
    for n in 0..5 {
        let line = served(&config, line_of(&[IDENTITY; 4]), &program);
        let bus = start(&config, &line).expect("OP");
        drop(bus);
        assert_eq!(pdu_storages(), 1, "after start {n}");
    }
    let other = Identity {
        product_code: 0x0001_0999,
        ..IDENTITY
    };
    let wrong = served(
        &config,
        line_of(&[IDENTITY, other, IDENTITY, IDENTITY]),
        &program,
    );
    assert!(
        start(&config, &wrong).is_err(),
        "a wrong identity is refused"
    );
    assert_eq!(pdu_storages(), 1, "after a refused start-up");
    let refusing: Transport = Box::new(|tx, rx| Err(Refused::with_ends("no line".into(), tx, rx)));
    let error = EthercatBus::start(config.bus_setup().expect("[ethercat]"), refusing, pace())
        .err()
        .expect("refused");
    assert!(error.to_string().contains("no line"), "{error}");
    let line = served(&config, line_of(&[IDENTITY; 4]), &program);
    drop(start(&config, &line).expect("OP after the refusals"));
    assert_eq!(pdu_storages(), 1, "after a transport that could not start");
}
