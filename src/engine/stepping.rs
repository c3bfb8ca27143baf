//! The step loop: the one place outside a backend that steps an engine. A run, the
//! co-simulation's DEM partner, packing, the calibration tests, the spin check and the bench all
//! advance through [`advance`]; what else takes part (a study's probes, a test's samples, an
//! end condition) is a [`StepObserver`] called after every step.
//!
//! Without an observer the backend advances on its own (the GPU in batches with no read-back
//! in between); with one it steps one step at a time and the observer reads the engine between
//! steps (on the GPU a read-back for what it reads).

use super::{EngineError, Simulator};
use crate::real::Real;
use std::sync::atomic::{AtomicBool, Ordering};

/// What takes part in a run between steps: called after every step and once at the end.
pub trait StepObserver<T: Real> {
    /// After every step; `false` ends the advance at this step ([`Advanced::Ended`]).
    fn after_step(&mut self, sim: &dyn Simulator<T>) -> bool;

    /// Once, after the last step and record of a run (a driver calls it; [`advance`] does not).
    fn finish(&mut self, _sim: &dyn Simulator<T>) {}
}

/// A closure as an observer (a test's or a calibration's sampling).
impl<T: Real, F: FnMut(&dyn Simulator<T>) -> bool> StepObserver<T> for F {
    fn after_step(&mut self, sim: &dyn Simulator<T>) -> bool {
        self(sim)
    }
}

/// How far [`advance`] goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Until {
    /// To time t exactly: the last step is shortened to land on it.
    Time(f64),
    /// This many steps of the size DetermineDt chooses (the GPU takes them in batches without
    /// an observer).
    Steps(u64),
    /// Step by step until the observer returns false (steps of the size DetermineDt chooses,
    /// none shortened); an error without an observer.
    Observed,
}

/// How an [`advance`] ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Advanced {
    /// It went as far as asked.
    Reached,
    /// `stop` was set (an interrupt): it ended at a step boundary, at a state a snapshot
    /// continues exactly.
    Stopped,
    /// The observer asked to end, after the step it was called for.
    Ended,
}

/// Advances `sim` as `until` says, calling `observer` after every step; checks `stop` between
/// steps (without an observer the backend checks it at its own step boundaries).
pub fn advance<'o, T: Real>(
    sim: &mut dyn Simulator<T>,
    until: Until,
    stop: &AtomicBool,
    observer: Option<&mut (dyn StepObserver<T> + 'o)>,
) -> Result<Advanced, EngineError> {
    let stopped = || stop.load(Ordering::Relaxed);
    match (until, observer) {
        (Until::Time(t), None) => Ok(if sim.advance_to_or_stop(t, stop)? {
            Advanced::Reached
        } else {
            Advanced::Stopped
        }),
        (Until::Time(t), Some(obs)) => {
            while !super::reached(sim.time(), t) {
                if stopped() {
                    return Ok(Advanced::Stopped);
                }
                sim.step_toward(t)?;
                if !obs.after_step(sim) {
                    return Ok(Advanced::Ended);
                }
            }
            Ok(Advanced::Reached)
        }
        (Until::Steps(n), None) => {
            if stopped() {
                return Ok(Advanced::Stopped);
            }
            sim.steps(n)?;
            Ok(Advanced::Reached)
        }
        (Until::Steps(n), Some(obs)) => {
            for _ in 0..n {
                if stopped() {
                    return Ok(Advanced::Stopped);
                }
                sim.step()?;
                if !obs.after_step(sim) {
                    return Ok(Advanced::Ended);
                }
            }
            Ok(Advanced::Reached)
        }
        (Until::Observed, None) => Err(EngineError::Load(
            "an advance until the observer ends it needs an observer".into(),
        )),
        (Until::Observed, Some(obs)) => loop {
            if stopped() {
                return Ok(Advanced::Stopped);
            }
            sim.step()?;
            if !obs.after_step(sim) {
                return Ok(Advanced::Ended);
            }
        },
    }
}

/// [`advance`] with no interrupt.
pub fn advance_uninterrupted<'o, T: Real>(
    sim: &mut dyn Simulator<T>,
    until: Until,
    observer: Option<&mut (dyn StepObserver<T> + 'o)>,
) -> Result<Advanced, EngineError> {
    advance(sim, until, &AtomicBool::new(false), observer)
}
