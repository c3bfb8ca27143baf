//! The one interface both backends implement: a driver (the run loop, a co-simulation master,
//! a test) builds a [`Simulator`] from a [`Model`](super::Model) and drives it window by
//! window without knowing which backend runs it.

use super::blocks::{self, BlockFrame, BlockState};
use super::snapshot::{GpuSnapshot, Snapshot};
use super::state::StateView;
use super::{DtLimit, Energy, EngineError, RunStats, StageTimers};
use crate::loads::SurfaceLoad;
use crate::real::{Real, V3};
use std::sync::atomic::AtomicBool;

/// Which backend runs the engine.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// rayon on the CPU cores ([`Engine`](super::Engine)).
    #[default]
    Cpu,
    /// wgpu compute kernels ([`GpuEngine`](super::gpu::GpuEngine)).
    Gpu,
}

impl Backend {
    /// "cpu" or "gpu".
    pub fn name(self) -> &'static str {
        match self {
            Backend::Cpu => "cpu",
            Backend::Gpu => "gpu",
        }
    }
}

/// The complete mutable state of either backend, for checkpoints. A snapshot restores only
/// into an engine of the same backend and precision built from the same model, and then
/// continues bit for bit.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub enum SimSnapshot<T> {
    /// The CPU engine's state.
    Cpu(Box<Snapshot<T>>),
    /// The GPU engine's buffers.
    Gpu(GpuSnapshot),
}

/// The contact force between two bodies (blocks, plates, walls' supports are bodies too).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyContact {
    /// The lower-numbered body.
    pub a: u32,
    /// The other body.
    pub b: u32,
    /// The force on `a` from `b` \[N\] (the force on `b` is its opposite).
    pub force_on_a: [f64; 3],
    /// The moment of that force about the origin, the sum of x_c x f over the particle pairs
    /// in contact (x_c each pair's contact point) \[N m\]; about a point P it is
    /// `moment_on_a - P x force_on_a`.
    pub moment_on_a: [f64; 3],
}

/// What steps an engine: its time and the step methods. Only the engine (`engine::advance`,
/// the one step loop) and the driver use it; everything else advances an engine through
/// `engine::advance` (checked by `tests/architecture.rs`).
pub trait Step<T: Real> {
    /// Simulated time \[s\].
    fn time(&self) -> f64;

    /// The last time step \[s\] (0 before the first) and the condition that limited it.
    fn last_dt(&self) -> (f64, DtLimit);

    /// Takes one step of the step size DetermineDt chooses.
    fn step(&mut self) -> Result<(), EngineError>;

    /// Takes `n` steps (the GPU records them in batches, with no read-back in between).
    fn steps(&mut self, n: u64) -> Result<(), EngineError> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// Takes one step toward `t`, shortened to land on it if it would pass it.
    fn step_toward(&mut self, t: f64) -> Result<(), EngineError>;

    /// Advances to time `t` exactly (the last step is shortened to land on it); returns
    /// `Ok(false)` at the first step boundary after `stop` is set (an interrupt), leaving a
    /// state that a snapshot continues exactly.
    fn advance_to_or_stop(&mut self, t: f64, stop: &AtomicBool) -> Result<bool, EngineError>;

    /// Advances to time `t` exactly.
    fn advance_to(&mut self, t: f64) -> Result<(), EngineError> {
        self.advance_to_or_stop(t, &AtomicBool::new(false))
            .map(|_| ())
    }
}

/// What reads an engine without changing it: its state, energy, bonds, contacts, forces,
/// snapshot, statistics and block reductions.
pub trait Query<T: Real> {
    /// Which backend this is.
    fn backend(&self) -> Backend;

    /// The device in words (CPU threads, or the GPU adapter).
    fn device(&self) -> String;

    /// A read-only view of the state. On the CPU it borrows the engine's arrays; on the GPU
    /// it is a copy read back now (positions, velocities, spins, forces, bond states: about
    /// 13 reals per particle and 5 per bond over the bus, plus a device wait).
    fn state(&self) -> StateView<'_, T>;

    /// The energy terms now, without stepping: the next step's ForceParticles (and its
    /// DetermineDt, for the kinetic energy synchronised as (1/2) m v_{n-1/2} . v_{n+1/2}) are
    /// evaluated on a copy of the state, which is then dropped. Costs one step and one copy of
    /// the state; the engine stays exactly where it was.
    fn energy(&self) -> Result<Energy, EngineError>;

    /// Whether [`Mutate::defer_energy`] works here: the energy at the current time can come
    /// from the next step's own force pass instead of a probe on a copy (the CPU; the GPU
    /// computes no energy in its kernels and reads it with a probe).
    fn can_defer_energy(&self) -> bool {
        false
    }

    /// When each clump (rigid body, in model order) turned deformable \[s\], None while it is
    /// rigid (a clump without a release force stays so). Empty on a backend without clumps.
    fn clump_releases(&self) -> Vec<Option<f64>> {
        Vec::new()
    }

    /// Failed bonds (past peak, broken ones included) and broken bonds.
    fn bond_counts(&self) -> (usize, usize);

    /// Bonds with each failure bit set: [tension, compression, shear, broken].
    fn failure_modes(&self) -> [usize; 4];

    /// Number of particles.
    fn n_particles(&self) -> usize;

    /// Number of bonds, broken ones included.
    fn n_bonds(&self) -> usize;

    /// The force every wall takes from the particles now \[N\] (re-evaluated at the current
    /// state from the stored tangential springs).
    fn wall_forces(&self) -> Vec<[f64; 3]>;

    /// The contact forces between bodies now, one entry per pair of bodies in contact (like
    /// the wall forces, re-evaluated at the current state from the stored springs).
    fn body_contacts(&self) -> Vec<BodyContact>;

    /// The walls' points \[m\], in model order.
    fn wall_points(&self) -> Vec<[f64; 3]>;

    /// The total external force (plain forces and loads) on each particle at the current
    /// positions and time \[N\].
    fn applied_forces(&self) -> Vec<V3<f64>>;

    /// The complete mutable state.
    fn snapshot(&self) -> SimSnapshot<T>;

    /// Run statistics so far.
    fn stats(&self) -> RunStats;

    /// Per-stage and total wall-clock time so far.
    fn timers(&self) -> StageTimers;

    /// The elastic limit sqrt(m/K) of the stiffest particle at the last step \[s\] (infinite
    /// before the first step): what a fixed step is measured against when a run goes unstable.
    fn elastic_limit(&self) -> f64;

    /// Linear momentum \[kg m/s\] and angular momentum about the origin \[kg m^2/s\], the
    /// particles' spin included, of the pair (x_n, v_{n-1/2}) that leapfrog conserves exactly.
    fn momentum(&self) -> ([f64; 3], [f64; 3]) {
        blocks::momentum(&self.state())
    }

    /// Per-block reductions of the current state against the blocks' initial frames.
    fn blocks(&self, frame: &BlockFrame) -> Vec<BlockState> {
        let mut b = blocks::reduce(&self.state(), frame);
        for c in self.body_contacts() {
            for (body, sign) in [(c.a as usize, 1.0), (c.b as usize, -1.0)] {
                if let Some(s) = b.get_mut(body) {
                    for k in 0..3 {
                        s.contact_force[k] += sign * c.force_on_a[k];
                    }
                }
            }
        }
        b
    }
}

/// What changes an engine between steps: walls, kinematic velocities, external forces and
/// loads, a restored snapshot, a deferred energy request.
pub trait Mutate<T: Real> {
    /// Asks the next step to compute the energy terms at its start (now) as it goes; they are
    /// then returned by [`Mutate::take_deferred_energy`]. A driver uses it to read a
    /// record's energy without a probe when it steps on anyway.
    fn defer_energy(&mut self) {}

    /// The energy terms a deferred request produced (None if no step has run since, or the
    /// backend cannot defer).
    fn take_deferred_energy(&mut self) -> Option<Energy> {
        None
    }

    /// Moves wall `index` to pass through `point` (its normal kept), from the next step on: a
    /// wall a co-simulation partner displaces (a caisson on its foundation). The stored
    /// tangential springs of its contacts are kept. Not part of a snapshot: who moves a wall
    /// restores its point.
    fn set_wall_point(&mut self, index: usize, point: [f64; 3]) -> Result<(), EngineError>;

    /// Sets the velocity \[m/s\] of kinematic (fixed) particles from the next step on: a test
    /// machine's loader changing its speed. A particle that is not fixed is an error.
    fn set_velocities(&mut self, particles: &[usize], v: [f64; 3]) -> Result<(), EngineError>;

    /// Sets a plain external force per particle \[N\], applied from the next step on until
    /// set again (loads come on top).
    fn set_external_forces(&mut self, f: &[V3<T>]) -> Result<(), EngineError>;

    /// Adds a load the engine evaluates at every step.
    fn add_load(&mut self, load: SurfaceLoad) -> Result<(), EngineError>;

    /// Removes every load.
    fn clear_loads(&mut self);

    /// Restores a snapshot of this backend and precision, taken from the same model.
    fn restore(&mut self, s: SimSnapshot<T>) -> Result<(), EngineError>;
}

/// A DEM engine, on either backend, in precision `T`.
///
/// Time: the engine stands at [`Step::time`] with positions x(t); velocities are the
/// leapfrog's half-step ones. Reads ([`Query::state`], [`Query::energy`], the block
/// reductions) never advance it.
///
/// It is the three parts together: [`Step`], [`Query`], [`Mutate`]; every engine that has the
/// three is one.
pub trait Simulator<T: Real>: Step<T> + Query<T> + Mutate<T> {}

impl<T: Real, S: Step<T> + Query<T> + Mutate<T> + ?Sized> Simulator<T> for S {}

/// Whether `t` is reached from `now` (to the rounding of a sum of steps).
pub fn reached(now: f64, t: f64) -> bool {
    t - now <= 1e-12 * t.abs().max(1e-300)
}

/// Checks a wall move: the index exists and the point is finite (both backends).
pub(crate) fn check_wall_point(
    index: usize,
    walls: usize,
    point: [f64; 3],
) -> Result<(), EngineError> {
    if index >= walls {
        return Err(EngineError::Load(format!(
            "wall {index} does not exist (the model has {walls} walls)"
        )));
    }
    if point.iter().any(|c| !c.is_finite()) {
        return Err(EngineError::Load(format!(
            "wall {index}'s new point {point:?} is not finite"
        )));
    }
    Ok(())
}

/// Checks a velocity change of kinematic particles (both backends): each index exists and is
/// fixed (`fixed(i)`), and the velocity is finite.
pub(crate) fn check_kinematic(
    particles: &[usize],
    n: usize,
    fixed: impl Fn(usize) -> bool,
    v: [f64; 3],
) -> Result<(), EngineError> {
    if v.iter().any(|c| !c.is_finite()) {
        return Err(EngineError::Load(format!("velocity {v:?} is not finite")));
    }
    for &i in particles {
        if i >= n {
            return Err(EngineError::Load(format!(
                "particle {i} does not exist (the model has {n})"
            )));
        }
        if !fixed(i) {
            return Err(EngineError::Load(format!(
                "particle {i} is not fixed: only a kinematic particle moves at a set velocity"
            )));
        }
    }
    Ok(())
}
