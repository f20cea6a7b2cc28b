//! One simulated CiA 402 drive: its power stage, its encoder (quantisation, seeded noise)
//! and its torque stage (per mille quantisation, the drive's own torque limit).

use rand_core::Rng;
use rand_xorshift::XorShiftRng;

use crate::cia402::statusword::REMOTE;
use crate::cia402::PowerStage;
use crate::pdo::{RxPdo, TxPdo};
use crate::sections::DriveConfig;

/// Error code (0x603F) of an injected fault: 0x2310, continuous overcurrent.
pub const INJECTED_FAULT_CODE: u16 = 0x2310;

/// How a simulated drive rounds and disturbs what passes through it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fidelity {
    /// Round positions to whole counts.
    pub encoder_quantisation: bool,
    /// Round target torques to whole per mille.
    pub torque_quantisation: bool,
    /// Uniform position noise in [-a, a] [counts].
    pub noise_counts: f64,
}

/// A simulated drive.
#[derive(Clone, Debug)]
pub struct SimDrive {
    /// Its units.
    pub config: DriveConfig,
    /// Its power state machine.
    pub stage: PowerStage,
    /// Error code (0x603F).
    pub error_code: u16,
    /// Refuses every command (a drive with its safe torque off engaged).
    pub stuck: bool,
    /// Reports NaN positions (a broken encoder link).
    pub broken_encoder: bool,
    /// Torque actual value [per mille] last applied.
    pub torque_actual: f64,
}

impl SimDrive {
    /// A drive just powered on.
    pub fn new(config: DriveConfig) -> Self {
        SimDrive {
            config,
            stage: PowerStage::new(),
            error_code: 0,
            stuck: false,
            broken_encoder: false,
            torque_actual: 0.0,
        }
    }

    /// The TxPDO of a joint at `q` [rad] moving at `qdot` [rad/s].
    pub fn feedback(&self, q: f64, qdot: f64, fidelity: &Fidelity, rng: &mut XorShiftRng) -> TxPdo {
        let mut position = self.config.rad_to_counts(q);
        if fidelity.noise_counts > 0.0 {
            // Uniform in [-1, 1) from the top 53 bits.
            let unit = (rng.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0;
            position += fidelity.noise_counts * unit;
        }
        if fidelity.encoder_quantisation {
            position = position.round();
        }
        if self.broken_encoder {
            position = f64::NAN;
        }
        TxPdo {
            statusword: self.stage.state.statusword_bits() | REMOTE,
            position,
            velocity: self.config.rad_per_s_to_counts(qdot),
            torque: self.torque_actual,
            error_code: self.error_code,
        }
    }

    /// Takes the controlword; returns the target torque as the drive received it [per
    /// mille], rounded when quantised, clamped to the drive's torque limit.
    pub fn command(&mut self, rx: &RxPdo, fidelity: &Fidelity) -> f64 {
        if !self.stuck {
            self.stage.apply(rx.controlword);
        }
        let mut target = rx.target_torque;
        if fidelity.torque_quantisation {
            target = target.round();
        }
        let limit = self.config.nm_to_per_mille(self.config.torque_limit).abs();
        if target.is_finite() {
            target.clamp(-limit, limit)
        } else {
            0.0
        }
    }

    /// Applies a target torque [per mille] that reached the power stage; returns the joint
    /// torque [N m] (zero unless operation is enabled).
    pub fn apply(&mut self, target: f64) -> f64 {
        self.torque_actual = if self.stage.torque_enabled() {
            target
        } else {
            0.0
        };
        self.config.per_mille_to_nm(self.torque_actual)
    }

    /// An internal fault: the reaction starts, torque goes off.
    pub fn fail(&mut self, code: u16) {
        self.stage.fault();
        self.error_code = code;
    }
}
