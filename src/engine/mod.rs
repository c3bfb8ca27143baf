//! The DEM engine: particle state, the step pipeline of four stages and time step control.
//!
//! The engine is driven from outside through the [`Simulator`] interface, which the CPU
//! [`Engine`] and the [`gpu::GpuEngine`] implement as peers: a driver (the run loop, a
//! co-simulation master, a test) adds loads that the engine evaluates every step, sets plain
//! external forces, calls `engine::advance` (the one step loop, over [`Step`]), and reads the state, the energy and the
//! per-block reductions between calls, never learning which backend runs. The step is assembled from the effects the
//! model declares ([`Effects`]): a model without fracture runs the linear bond kernel, one without
//! contacts runs no neighbour search, and so on.
//!
//! Integration is leapfrog (kick-drift, velocities at half steps), which is symplectic: with an
//! undamped model the energy does not drift and linear and angular momentum are conserved to
//! rounding. The four stages and their timers follow the paper's Fig. 4: UpdateGrid,
//! ForceParticles, DetermineDt, MoveParticles (DetermineDt runs before the move it sizes; its
//! per-bond and per-particle minima are reduced inside ForceParticles, see `cpu::timestep`).

pub mod blocks;
pub mod cpu;
pub mod cracks;
pub mod dt;
mod error;
pub mod gpu;
pub mod guard;
pub(crate) mod interact;
pub mod model;
pub mod prepared;
pub mod simulator;
pub mod snapshot;
pub mod state;
pub mod stepping;
pub mod timers;

pub use blocks::{BlockFrame, BlockState};
pub use cpu::Engine;
pub use error::EngineError;
pub use model::{BondMode, ClumpInit, DtControl, Effects, Model, ParticleInit, Wall};
pub use simulator::{reached, Backend, BodyContact, Mutate, Query, SimSnapshot, Simulator, Step};
pub use state::StateView;
pub use stepping::{advance, advance_uninterrupted, Advanced, StepObserver, Until};
pub use timers::StageTimers;

/// Which condition limited a time step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum DtLimit {
    /// The elastic stability limit safety * sqrt(m / k).
    Elastic,
    /// The accuracy limit on tensile displacement per step, fraction * q_t / v_rel.
    Tensile,
    /// The Hertz contact duration at the current speeds, times the contact fraction.
    Contact,
    /// The scene's maximum time step.
    Maximum,
    /// A fixed time step.
    Fixed,
    /// Shortened to land on the requested time.
    Landing,
}

/// Running statistics of a run.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct RunStats {
    /// Steps taken.
    pub steps: u64,
    /// Smallest and largest time step taken \[s\] (infinite before the first step: null in
    /// JSON, which has no infinity, read back as infinite).
    #[serde(with = "infinite_as_null")]
    pub dt_min: f64,
    /// Largest time step taken \[s\].
    pub dt_max: f64,
    /// Steps limited by each condition.
    pub limited_by: std::collections::BTreeMap<String, u64>,
    /// Steps whose fixed dt exceeded the current elastic limit.
    pub fixed_dt_violations: u64,
    /// Neighbour list rebuilds.
    pub grid_rebuilds: u64,
}

/// An f64 that may be infinite, as JSON null (a checkpoint taken before the first step holds
/// the smallest step as infinite).
mod infinite_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else {
            s.serialize_none()
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
    }
}

/// Energy terms at one instant \[J\].
#[derive(Clone, Copy, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Energy {
    /// Simulated time \[s\].
    pub time: f64,
    /// Kinetic energy, translational and rotational (leapfrog-synchronised).
    pub kinetic: f64,
    /// Gravitational potential energy, m g . x summed (zero at the origin).
    pub gravity: f64,
    /// Elastic energy in intact bonds (eq 5 integrated, plus the shear spring).
    pub bond_elastic: f64,
    /// Elastic energy in contacts (Hertz normal, tangential spring).
    pub contact_elastic: f64,
    /// Work done by external forces since the start.
    pub external_work: f64,
}

impl Energy {
    /// Kinetic + potential + elastic.
    pub fn total(&self) -> f64 {
        self.kinetic + self.gravity + self.bond_elastic + self.contact_elastic
    }
}

/// Builds the engine of a backend and precision for a model, behind the one interface.
pub fn build<T: gpu::GpuReal>(
    model: &Model,
    backend: Backend,
) -> Result<Box<dyn Simulator<T>>, EngineError> {
    T::build_engine(model, backend)
}

/// [`build`] for one precision, compiled once in this crate: the engines' code behind the
/// interface is made (monomorphised) here, not again in every crate that builds an engine (a
/// test binary, an example), which took 10-20 s of compilation each.
pub(crate) fn build_in<T: gpu::GpuReal>(
    model: &Model,
    backend: Backend,
) -> Result<Box<dyn Simulator<T>>, EngineError> {
    Ok(match backend {
        Backend::Cpu => Box::new(Engine::<T>::new(model)?),
        Backend::Gpu => Box::new(gpu::GpuEngine::<T>::new(model)?),
    })
}
