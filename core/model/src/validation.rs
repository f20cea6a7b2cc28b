//! The checks of a [`Model`]: every value physical, the home pose reachable by every chain.
//! Apart from the parameter types, because the reachability is inverse kinematics, which
//! reads the types: neither module imports one that imports it back.

use crate::error::{Error, ParamField, Requirement};
use crate::kinematics::chain_position;
use crate::params::Model;
use crate::types::NUM_CHAINS;

impl Model {
    /// Checks that every value is physical and that the home pose is reachable.
    ///
    /// The error names the first offending field, for example `chains[2].crank.length`.
    pub fn validate(&self) -> Result<(), Error> {
        for (i, c) in self.chains.iter().enumerate() {
            let chain = Some(i);
            finite_all(&c.base, ParamField::Base, chain)?;
            finite_all(&c.attachment, ParamField::Attachment, chain)?;
            positive(c.crank.length, ParamField::CrankLength, chain)?;
            positive(c.crank.mass, ParamField::CrankMass, chain)?;
            non_negative(c.crank.inertia, ParamField::CrankInertia, chain)?;
            non_negative(c.crank.com, ParamField::CrankCom, chain)?;
            positive(c.coupler.length, ParamField::CouplerLength, chain)?;
            positive(c.coupler.mass, ParamField::CouplerMass, chain)?;
            non_negative(c.coupler.inertia, ParamField::CouplerInertia, chain)?;
            non_negative(c.coupler.com, ParamField::CouplerCom, chain)?;
            if c.coupler.com > c.coupler.length {
                return Err(Error::InvalidParameter {
                    field: ParamField::CouplerCom,
                    chain,
                    value: c.coupler.com,
                    requirement: Requirement::AtMostCouplerLength,
                });
            }
        }
        positive(self.plate.mass, ParamField::PlateMass, None)?;
        non_negative(self.plate.inertia, ParamField::PlateInertia, None)?;
        non_negative(self.drive.rotor_inertia, ParamField::RotorInertia, None)?;
        non_negative(
            self.drive.viscous_friction,
            ParamField::ViscousFriction,
            None,
        )?;
        non_negative(
            self.drive.coulomb_friction,
            ParamField::CoulombFriction,
            None,
        )?;
        positive(
            self.drive.coulomb_smoothing,
            ParamField::CoulombSmoothing,
            None,
        )?;
        positive(self.drive.torque_limit, ParamField::TorqueLimit, None)?;
        finite_all(&self.gravity, ParamField::Gravity, None)?;
        finite_all(&self.home, ParamField::Home, None)?;
        positive(
            self.characteristic_length,
            ParamField::CharacteristicLength,
            None,
        )?;
        let home = self.home_pose();
        for i in 0..NUM_CHAINS {
            chain_position(self, i, &home).map_err(|_| Error::HomeUnreachable { chain: i })?;
        }
        Ok(())
    }
}

fn positive(value: f64, field: ParamField, chain: Option<usize>) -> Result<(), Error> {
    let ok = value.is_finite() && value > 0.0;
    require(ok, value, field, chain, Requirement::Positive)
}

fn non_negative(value: f64, field: ParamField, chain: Option<usize>) -> Result<(), Error> {
    let ok = value.is_finite() && value >= 0.0;
    require(ok, value, field, chain, Requirement::NonNegative)
}

/// `Ok` if `ok`, else the error naming `field` of `chain`, its `value` and `requirement`.
fn require(
    ok: bool,
    value: f64,
    field: ParamField,
    chain: Option<usize>,
    requirement: Requirement,
) -> Result<(), Error> {
    if ok {
        return Ok(());
    }
    Err(Error::InvalidParameter {
        field,
        chain,
        value,
        requirement,
    })
}

fn finite_all(values: &[f64], field: ParamField, chain: Option<usize>) -> Result<(), Error> {
    match values.iter().find(|v| !v.is_finite()) {
        None => Ok(()),
        Some(&value) => Err(Error::InvalidParameter {
            field,
            chain,
            value,
            requirement: Requirement::Finite,
        }),
    }
}
