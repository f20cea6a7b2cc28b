//! One controller tick (paper Section IV, Fig. 5): measured q in, joint torques out.
//!
//! tau = sat(R (Kp e + Kd edot + tau_ff)), e = q_d - q (eq. 17), tau_ff from the chosen model
//! at the desired state (eq. 18), R the projector of eq. (19-20) built from Jm at the
//! measured configuration, sat a uniform scaling (see [`crate::projection`]).
//!
//! edot is the filtered derivative of the sampled error (the same filter as the velocity
//! estimate, applied to e): the desired and measured motion then see the same filter delay,
//! so that a fast but well-tracked motion does not read as a velocity error.

use dualv_model::dynamics::{inverse_dynamics, paper_torques, PaperFidelity};
use dualv_model::{forward_kinematics, wrap_angle, Data, Error as ModelError, Joints, Model, Pose};

use crate::config::{ConfigError, ControllerConfig, Feedforward};
use crate::fault::Fault;
use crate::projection::{saturate_uniformly, Projector};
use crate::state::{ControllerState, FilterHistory, Reference, Status, TickOutput};
use crate::state_error::SnapshotError;
use crate::velocity_filter::RateFilter;

/// The discrete-time controller. Build it once; [`Controller::tick`] does no allocation and
/// no I/O.
///
/// Its runtime state is one [`ControllerState`] kept twice: a tick reads the current one and
/// writes the other, which becomes current. The state before the last tick is then still
/// there, and [`Controller::undo_tick`] goes back to it without a copy (the controller FMU
/// evaluates a tick when a master reads tau, and must undo it when q is set again).
#[derive(Clone, Debug)]
pub struct Controller {
    model: Model,
    config: ControllerConfig,
    desired: Data,
    /// The coefficients of both filters (velocity estimate and error rate).
    rate_filter: RateFilter,
    /// The state after the last tick, and the one before it (see `current`).
    states: [ControllerState; 2],
    /// Which of `states` is current: `states[1]` when true.
    current: bool,
    /// Whether the other state is the one before the last tick, which nothing has changed
    /// since (so that [`Controller::undo_tick`] may go back to it).
    undoable: bool,
    /// What [`Controller::prepare`] computed for the next tick's reference.
    prepared: Option<Prepared>,
}

/// The part of a tick that depends on its reference alone, computed before the tick: the
/// desired joint state (in `Controller::desired`), its acceleration and the feedforward.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Prepared {
    /// The reference, bit for bit (`==` on floats would take -0.0 for 0.0).
    reference: [u64; 9],
    qddot_desired: Joints,
    feedforward: Joints,
}

fn reference_bits(r: &Reference) -> [u64; 9] {
    let (p, v, a) = (&r.pose, &r.velocity, &r.acceleration);
    [p.x, p.y, p.z, v.x, v.y, v.z, a.x, a.y, a.z].map(f64::to_bits)
}

impl Controller {
    /// Validates `model` and `config` and builds the controller (idle).
    pub fn new(model: Model, config: ControllerConfig) -> Result<Self, ConfigError> {
        model.validate().map_err(ConfigError::Model)?;
        config.validate()?;
        let state = ControllerState {
            position_rate: FilterHistory::UNPRIMED,
            error_rate: FilterHistory::UNPRIMED,
            last_pose: model.home_pose(),
            last_pose_step: Pose::zeros(),
            status: Status::Idle,
            output: TickOutput::ZERO,
        };
        Ok(Controller {
            rate_filter: RateFilter::new(config.velocity_cutoff, config.period),
            model,
            config,
            desired: Data::new(),
            states: [state; 2],
            current: false,
            undoable: false,
            prepared: None,
        })
    }

    /// The state after the last tick.
    #[inline]
    fn state(&self) -> &ControllerState {
        &self.states[usize::from(self.current)]
    }

    /// The current state, to change it in place (not a tick: nothing to undo after it).
    fn state_mut(&mut self) -> &mut ControllerState {
        self.undoable = false;
        &mut self.states[usize::from(self.current)]
    }

    /// The controller's model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The options it was built with.
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// Idle, running or faulted (with the reason).
    pub fn status(&self) -> Status {
        self.state().status
    }

    /// The fault that stopped the controller, if any.
    pub fn fault(&self) -> Option<Fault> {
        match self.state().status {
            Status::Faulted(f) => Some(f),
            _ => None,
        }
    }

    /// The last tick's output (zero torque before the first tick and after a fault).
    pub fn output(&self) -> &TickOutput {
        &self.state().output
    }

    /// Back to idle, forgetting the filters and any fault.
    pub fn reset(&mut self) {
        self.prepared = None;
        let state = self.state_mut();
        state.status = Status::Idle;
        state.position_rate.primed = false;
        state.error_rate.primed = false;
        state.output = TickOutput::ZERO;
    }

    /// Starts tracking from measured angles `q` [rad] with `first` the reference at the first
    /// tick. Refuses (and stays idle) if the robot is more than
    /// [`ControllerConfig::start_tolerance`] from it, or if `q` or the reference is invalid.
    pub fn start(&mut self, q: &Joints, first: &Reference) -> Result<(), Fault> {
        self.prepared = None;
        check_measurement(q)?;
        self.desired
            .update(&self.model, &first.pose, &first.velocity)
            .map_err(Fault::Reference)?;
        let mut joint = 0;
        let mut distance: f64 = 0.0;
        for j in 0..4 {
            let d = wrap_angle(self.desired.q[j] - q[j]).abs();
            if d > distance {
                distance = d;
                joint = j;
            }
        }
        if distance > self.config.start_tolerance {
            return Err(Fault::StartTooFar {
                joint,
                distance,
                tolerance: self.config.start_tolerance,
            });
        }
        let fk = forward_kinematics(&self.model, q, &first.pose, &self.config.fk)
            .map_err(Fault::ForwardKinematics)?;
        // The robot is assumed at rest: start the filters in steady state on the
        // current angles and error.
        let error = joint_error(&self.desired.q, q);
        let period = self.config.period;
        let state = self.state_mut();
        state.last_pose = fk.pose;
        state.last_pose_step = Pose::zeros();
        state.position_rate = FilterHistory::primed_on_ramp(q, &Joints::zeros(), period);
        state.error_rate = FilterHistory::primed_on_ramp(&error, &Joints::zeros(), period);
        state.status = Status::Running;
        Ok(())
    }

    /// One control period: measured angles `q` [rad] and the reference at this tick in, the
    /// torque and monitoring values out. On a fault the controller latches, the output torque
    /// is zero and the fault is returned (and kept in [`Controller::status`]).
    ///
    /// A tick that faults changes nothing but the status and the torque: the filters and the
    /// pose memory stay as before it. [`Controller::undo_tick`] can undo it.
    pub fn tick(&mut self, q: &Joints, reference: &Reference) -> Result<&TickOutput, Fault> {
        let prepared = self.prepared.take();
        let (model, config, rate_filter) = (&self.model, &self.config, &self.rate_filter);
        let desired = &mut self.desired;
        let [first, second] = &mut self.states;
        let (before, after) = if self.current {
            (&*second, first)
        } else {
            (&*first, second)
        };
        let result = match before.status {
            Status::Running => {
                let tick = Tick {
                    model,
                    config,
                    rate_filter,
                };
                tick.compute(desired, prepared, before, after, q, reference)
            }
            Status::Idle => Err(Fault::NotStarted),
            Status::Faulted(f) => Err(f),
        };
        if let Err(fault) = result {
            *after = *before;
            after.status = Status::Faulted(fault);
            after.output.torque = Joints::zeros();
        }
        self.current = !self.current;
        self.undoable = true;
        match result {
            Ok(()) => Ok(&self.state().output),
            Err(fault) => Err(fault),
        }
    }

    /// Goes back to the state before the last tick, as if it had not run; `false` (and
    /// nothing changed) when the state was changed since that tick (start, reset, restore,
    /// an undo) or no tick ran. Costs no copy: the tick wrote its state beside the one it
    /// read. A preparation of [`Controller::prepare`] is dropped.
    pub fn undo_tick(&mut self) -> bool {
        if !std::mem::take(&mut self.undoable) {
            return false;
        }
        self.prepared = None;
        self.current = !self.current;
        true
    }

    /// The state before the last tick, while [`Controller::undo_tick`] could go back to it.
    pub fn state_before_last_tick(&self) -> Option<&ControllerState> {
        self.undoable
            .then(|| &self.states[usize::from(!self.current)])
    }

    /// Computes what the tick for `reference` needs that does not depend on the measured
    /// angles (the desired joint state by inverse kinematics, the feedforward), so that a
    /// loop can do it after sending one tick's torque and the next tick, called with the
    /// same reference (bit for bit), sends its own sooner. The tick's results are the same
    /// bits as without it; a reference the model refuses is left for the tick to report,
    /// and a tick with another reference computes its own.
    pub fn prepare(&mut self, reference: &Reference) {
        self.prepared = None;
        let d = &mut self.desired;
        if d.update(&self.model, &reference.pose, &reference.velocity)
            .is_err()
        {
            return;
        }
        let qddot_desired = d.joint_acceleration(&reference.acceleration);
        if let Ok(feedforward) = feedforward(&self.model, &self.config, d, reference) {
            self.prepared = Some(Prepared {
                reference: reference_bits(reference),
                qddot_desired,
                feedforward,
            });
        }
    }

    /// Whether the next tick, called with `reference`, will use a preparation of
    /// [`Controller::prepare`] instead of computing its reference-only part: for a loop to
    /// check that it prepared the tick it meant to.
    pub fn is_prepared_for(&self, reference: &Reference) -> bool {
        matches!(&self.prepared, Some(p) if p.reference == reference_bits(reference))
    }

    /// The runtime state, to resume this run later with [`Controller::restore`].
    pub fn snapshot(&self) -> ControllerState {
        *self.state()
    }

    /// Puts back a state taken by [`Controller::snapshot`] of a controller built with the same
    /// model and options: the following ticks are then bit-identical to those of the
    /// original run. Refuses an invalid state and leaves the controller unchanged.
    pub fn restore(&mut self, state: &ControllerState) -> Result<(), SnapshotError> {
        state.validate()?;
        self.prepared = None;
        *self.state_mut() = *state;
        Ok(())
    }
}

/// What a tick reads besides its state: the built parts of the controller.
struct Tick<'a> {
    model: &'a Model,
    config: &'a ControllerConfig,
    rate_filter: &'a RateFilter,
}

impl Tick<'_> {
    /// The tick of a running controller: reads `before`, writes all of `after` (unless it
    /// faults: then the caller sets `after`).
    #[inline]
    fn compute(
        &self,
        d: &mut Data,
        prepared: Option<Prepared>,
        before: &ControllerState,
        after: &mut ControllerState,
        q: &Joints,
        reference: &Reference,
    ) -> Result<(), Fault> {
        check_measurement(q)?;
        let (model, config) = (self.model, self.config);
        let prepared = match prepared {
            Some(p) if p.reference == reference_bits(reference) => Some(p),
            _ => None,
        };
        let qddot_d = match &prepared {
            Some(p) => p.qddot_desired,
            None => {
                // Desired joint state through the model (IK, Jm, Jmdot Xdot).
                d.update(model, &reference.pose, &reference.velocity)
                    .map_err(Fault::Reference)?;
                d.joint_acceleration(&reference.acceleration)
            }
        };
        let error = joint_error(&d.q, q);
        for j in 0..4 {
            if error[j].abs() > config.max_joint_error {
                return Err(Fault::TrackingError {
                    joint: j,
                    error: error[j].abs(),
                    limit: config.max_joint_error,
                });
            }
        }
        let filter = self.rate_filter;
        let error_rate = filter.advance(&before.error_rate, &error, &mut after.error_rate);
        let qdot_estimate = filter.advance(&before.position_rate, q, &mut after.position_rate);
        let feedback = config.kp.component_mul(&error) + config.kd.component_mul(&error_rate);

        let feedforward = match &prepared {
            Some(p) => p.feedforward,
            None => feedforward(model, config, d, reference).map_err(Fault::Reference)?,
        };

        // The measured configuration: pose for the Cartesian error, Jm for the projection.
        // Warm start extrapolated from the last two ticks: off by ~Xddot h^2 (0.1 um)
        // instead of ~Xdot h (50 um), which saves a Gauss-Newton iteration.
        let guess = before.last_pose + before.last_pose_step;
        let fk =
            forward_kinematics(model, q, &guess, &config.fk).map_err(Fault::ForwardKinematics)?;
        after.last_pose_step = fk.pose - before.last_pose;
        after.last_pose = fk.pose;

        let raw = feedback + feedforward;
        let projector = Projector::new(&fk.jm).ok_or(Fault::Projection)?;
        let projected = projector.project(&raw);
        let mut torque = if config.projection {
            projected.torque
        } else {
            raw
        };
        let saturation_scale = saturate_uniformly(&mut torque, config.torque_limit);
        let internal_sent = projector.project(&torque).internal;

        let mut cartesian_error = reference.pose - fk.pose;
        cartesian_error.z = wrap_angle(cartesian_error.z);
        after.status = Status::Running;
        after.output = TickOutput {
            torque,
            feedback,
            feedforward,
            q_desired: d.q,
            qdot_desired: d.qdot,
            qddot_desired: qddot_d,
            reference: *reference,
            pose_estimate: fk.pose,
            qdot_estimate,
            joint_error: error,
            cartesian_error,
            internal_before: projected.internal,
            internal_sent,
            saturation_scale,
            fk_residual: fk.residual,
        };
        Ok(())
    }
}

/// The feedforward torque the options select, at the desired state in `d`.
fn feedforward(
    model: &Model,
    config: &ControllerConfig,
    d: &Data,
    reference: &Reference,
) -> Result<Joints, ModelError> {
    match config.feedforward {
        Feedforward::None => Ok(Joints::zeros()),
        Feedforward::Exact => inverse_dynamics(model, d, &reference.acceleration),
        Feedforward::Paper | Feedforward::PaperNoTau3 => {
            let fidelity = if config.feedforward == Feedforward::Paper {
                PaperFidelity::WithTau3
            } else {
                PaperFidelity::WithoutTau3
            };
            paper_torques(model, d, &reference.acceleration).map(|t| t.total(fidelity))
        }
    }
}

fn check_measurement(q: &Joints) -> Result<(), Fault> {
    match q.iter().position(|v| !v.is_finite()) {
        Some(joint) => Err(Fault::NonFiniteMeasurement { joint }),
        None => Ok(()),
    }
}

fn joint_error(q_desired: &Joints, q: &Joints) -> Joints {
    Joints::from_fn(|j, _| wrap_angle(q_desired[j] - q[j]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use dualv_model::inverse_kinematics;

    /// A reference moving from rest through the workspace, with its derivatives.
    fn reference_at(model: &Model, t: f64) -> Reference {
        let w = 2.0 * core::f64::consts::PI * 1.5;
        let amplitude = Pose::new(0.03, -0.02, 0.08);
        Reference {
            pose: model.home_pose() + amplitude * (1.0 - libm::cos(w * t)),
            velocity: amplitude * (w * libm::sin(w * t)),
            acceleration: amplitude * (w * w * libm::cos(w * t)),
        }
    }

    fn started(model: &Model, feedforward: Feedforward) -> Controller {
        let mut config = ControllerConfig::for_model(model).unwrap();
        config.feedforward = feedforward;
        let mut c = Controller::new(model.clone(), config).unwrap();
        let first = reference_at(model, 0.0);
        c.start(&inverse_kinematics(model, &first.pose).unwrap(), &first)
            .unwrap();
        c
    }

    /// Two controllers on the same measurements (the robot lagging the reference), one
    /// prepared before each tick, one not, for every feedforward: the same bits, tick by
    /// tick, in the output and in the state.
    #[test]
    fn a_prepared_tick_is_bit_identical_to_an_unprepared_one() {
        let model = Model::dual_v();
        for feedforward in [
            Feedforward::None,
            Feedforward::Exact,
            Feedforward::Paper,
            Feedforward::PaperNoTau3,
        ] {
            let mut plain = started(&model, feedforward);
            let mut prepared = started(&model, feedforward);
            let mut used = 0;
            for k in 0..400 {
                let t = k as f64 * 1e-3;
                let reference = reference_at(&model, t);
                let lagging = reference_at(&model, t - 2e-3).pose;
                let q = inverse_kinematics(&model, &lagging).unwrap();
                prepared.prepare(&reference);
                used += usize::from(prepared.prepared.is_some());
                let a = *plain.tick(&q, &reference).unwrap();
                let b = *prepared.tick(&q, &reference).unwrap();
                let bits = |o: &TickOutput| o.values().map(f64::to_bits);
                assert_eq!(bits(&a), bits(&b), "{feedforward:?}, tick {k}");
                assert_eq!(plain.snapshot(), prepared.snapshot());
                assert!(prepared.prepared.is_none(), "a preparation serves one tick");
            }
            assert_eq!(used, 400, "{feedforward:?}: every preparation succeeded");
        }
    }

    /// A tick with another reference than the prepared one computes its own: the same
    /// bits as a controller that never prepared.
    #[test]
    fn a_tick_with_another_reference_ignores_the_preparation() {
        let model = Model::dual_v();
        let mut plain = started(&model, Feedforward::Paper);
        let mut prepared = started(&model, Feedforward::Paper);
        let reference = reference_at(&model, 0.1);
        let mut other = reference;
        // The smallest change: one bit of one acceleration component.
        other.acceleration.x = f64::from_bits(other.acceleration.x.to_bits() + 1);
        let q = inverse_kinematics(&model, &reference_at(&model, 0.098).pose).unwrap();
        prepared.prepare(&other);
        let a = *plain.tick(&q, &reference).unwrap();
        let b = *prepared.tick(&q, &reference).unwrap();
        assert_eq!(a.values().map(f64::to_bits), b.values().map(f64::to_bits));
    }

    /// A reference the model refuses prepares nothing; the tick reports it as without.
    #[test]
    fn an_unreachable_reference_is_left_for_the_tick_to_report() {
        let model = Model::dual_v();
        let mut c = started(&model, Feedforward::Paper);
        let far = Reference::at_rest(Pose::new(10.0, 10.0, 0.0));
        c.prepare(&far);
        assert!(c.prepared.is_none());
        let q = inverse_kinematics(&model, &model.home_pose()).unwrap();
        assert!(matches!(c.tick(&q, &far), Err(Fault::Reference(_))));
    }
}
