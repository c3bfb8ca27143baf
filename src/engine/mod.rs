//! The DEM engine: particle state, the step pipeline of four stages and time step control.
//!
//! The engine is driven from outside: a driver (the CLI, a co-simulation master, a test) sets
//! external forces per particle and calls [`Engine::advance_to`]; it reads the state through
//! [`Engine::state`] and never learns who drives it. The step is assembled from the effects the
//! model declares ([`Effects`]): a model without fracture runs the linear bond kernel, one without
//! contacts runs no neighbour search, and so on.
//!
//! Integration is leapfrog (kick-drift, velocities at half steps), which is symplectic: with an
//! undamped model the energy does not drift and linear and angular momentum are conserved to
//! rounding. The four stages and their timers follow the paper's Fig. 4: UpdateGrid,
//! ForceParticles, DetermineDt, MoveParticles (DetermineDt runs before the move it sizes; its
//! per-bond and per-particle minima are reduced inside ForceParticles, see `cpu::timestep`).

pub mod cpu;
pub mod gpu;
pub mod model;
pub mod snapshot;
pub mod state;
pub mod timers;

pub use model::{BondMode, ClumpInit, DtControl, Effects, Model, ParticleInit, Wall};
pub use state::StateView;
pub use timers::StageTimers;

use crate::physics::bond::{status, BondParams};
use crate::physics::contact::ContactLaw;
use crate::real::{conv, Real, V3};
use cpu::{forces, grid, integrate, rigid, timestep};
use state::{BondState, Bonds, Clumps, Particles};

/// Which backend runs the engine.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// rayon on the CPU cores ([`Engine`]).
    Cpu,
    /// wgpu compute kernels ([`gpu::GpuEngine`]).
    Gpu,
}

/// Why the engine stopped.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// A position or velocity became NaN or infinite.
    #[error("numerical instability at t = {time:.6e} s (step {step}): particle {particle} has a non-finite position or velocity; lower the time step safety factor")]
    NonFinite {
        /// Simulated time.
        time: f64,
        /// Step number.
        step: u64,
        /// First bad particle.
        particle: usize,
    },
    /// The model cannot be run.
    #[error("invalid model: {0}")]
    Invalid(String),
    /// A fixed time step above the elastic stability limit.
    #[error(
        "fixed time step {dt:.3e} s is above the elastic stability limit sqrt(m/k) = {limit:.3e} s"
    )]
    FixedDtUnstable {
        /// The requested step \[s\].
        dt: f64,
        /// The limit \[s\].
        limit: f64,
    },
}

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
    /// Smallest and largest time step taken \[s\].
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

/// The DEM engine in precision `T`.
pub struct Engine<T: Real> {
    pub(crate) p: Particles<T>,
    pub(crate) bonds: Bonds<T>,
    pub(crate) classes: Vec<BondParams<T>>,
    pub(crate) clumps: Clumps<T>,
    /// k_n0 + k_s of each bond class (a particle's bond stiffness for DetermineDt).
    pub(crate) class_stiffness: Vec<T>,
    pub(crate) grid: grid::NeighbourList<T>,
    pub(crate) walls: Vec<Wall<T>>,
    pub(crate) wall_xi: Vec<V3<T>>,
    pub(crate) laws: Vec<ContactLaw<T>>,
    pub(crate) n_materials: usize,
    pub(crate) effects: Effects,
    pub(crate) dt_control: DtControl,
    pub(crate) gravity: V3<T>,
    time: f64,
    /// Length of the last drift (x_n - x_{n-1} = v dt_drift); zero before the first step.
    dt_drift: T,
    /// The last step taken and what limited it.
    dt_last: f64,
    dt_limit: DtLimit,
    /// Stability factors sqrt(1 + zeta^2) - zeta of the bond and contact dash-pots.
    pub(crate) damping_factors: (f64, f64),
    /// Hertz constant for the contact-duration limit: t_c = hertz_time * v^(-1/5) (see
    /// `cpu::timestep::hertz_time_constant`); infinite without contacts.
    pub(crate) hertz_time: f64,
    /// Largest particle speed after the last move [m/s].
    pub(crate) v_max: f64,
    external_work: f64,
    external_forces_set: bool,
    stats: RunStats,
    timers: StageTimers,
    /// Bonds newly broken since the last rebuild: they need a neighbour-list rebuild.
    topology_changed: bool,
    n_failed: usize,
    n_broken: usize,
}

impl<T: Real> Engine<T> {
    /// Builds an engine from a model.
    pub fn new(model: &Model) -> Result<Self, EngineError> {
        model.check().map_err(EngineError::Invalid)?;
        let mut p = Particles::from_model(model);
        let clumps = Clumps::from_model(model, &mut p);
        let classes: Vec<BondParams<T>> = model.bond_classes.iter().map(|c| c.cast()).collect();
        let bonds = Bonds::from_model(model, p.len());
        let n_materials = model.contact_laws.len();
        let laws = model::pair_laws(&model.contact_laws)
            .into_iter()
            .map(|l| ContactLaw {
                e: T::c(l.e),
                nu: T::c(l.nu),
                mu: T::c(l.mu),
                zeta: T::c(l.zeta),
            })
            .collect();
        let walls: Vec<Wall<T>> = model.walls.iter().map(|w| w.cast()).collect();
        // At least one slot per particle, so the gather can zip one chunk per particle.
        let wall_xi = vec![[T::zero(); 3]; p.len() * walls.len().max(1)];
        let gravity = if model.effects.gravity {
            conv(model.gravity)
        } else {
            [T::zero(); 3]
        };
        let mut e = Engine {
            grid: grid::NeighbourList::new(model.skin_factor),
            p,
            bonds,
            classes,
            clumps,
            class_stiffness: Vec::new(),
            walls,
            wall_xi,
            laws,
            n_materials,
            effects: model.effects,
            dt_control: model.dt,
            gravity,
            time: 0.0,
            dt_drift: T::zero(),
            dt_last: 0.0,
            dt_limit: DtLimit::Elastic,
            hertz_time: f64::INFINITY,
            v_max: 0.0,
            damping_factors: (
                timestep::damping_factor(
                    model
                        .bond_classes
                        .iter()
                        .map(|c| c.zeta)
                        .fold(0.0, f64::max),
                ),
                timestep::damping_factor(
                    model
                        .contact_laws
                        .iter()
                        .map(|l| l.zeta)
                        .fold(0.0, f64::max),
                ),
            ),
            external_work: 0.0,
            external_forces_set: false,
            stats: RunStats {
                dt_min: f64::INFINITY,
                ..Default::default()
            },
            timers: StageTimers::default(),
            topology_changed: true,
            n_failed: 0,
            n_broken: 0,
        };
        e.p.k_bond = timestep::bond_stiffness(&e.p, &e.bonds, &e.classes);
        e.class_stiffness = e.classes.iter().map(|c| c.k_n0() + c.k_s).collect();
        if e.effects.contacts {
            e.hertz_time = timestep::hertz_time_constant(&e.p, &e.laws);
        }
        e.v_max =
            e.p.v
                .iter()
                .map(|v| crate::real::norm(*v).f64())
                .fold(0.0, f64::max);
        if let DtControl::Fixed(dt) = e.dt_control {
            let limit = timestep::elastic_limit_from_bonds(&e, 1.0);
            if dt > limit {
                return Err(EngineError::FixedDtUnstable { dt, limit });
            }
        }
        Ok(e)
    }

    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The last time step taken \[s\] (0 before the first step) and what limited it.
    pub fn last_dt(&self) -> (f64, DtLimit) {
        (self.dt_last, self.dt_limit)
    }

    /// Read-only view of the state.
    pub fn state(&self) -> StateView<'_, T> {
        StateView {
            x: &self.p.x,
            v: &self.p.v,
            w: &self.p.w,
            radius: &self.p.radius,
            mass: &self.p.mass,
            body: &self.p.body,
            force: &self.p.force,
            bond_i: &self.bonds.i,
            bond_j: &self.bonds.j,
            bond_state: &self.bonds.state,
        }
    }

    /// External forces per particle \[N\], applied from the next step on until changed (e.g.
    /// wave pressure times exposed area, set by a load or a co-simulation partner).
    pub fn external_forces_mut(&mut self) -> &mut [V3<T>] {
        self.external_forces_set = true;
        &mut self.p.f_ext
    }

    /// The external forces currently set \[N\].
    pub fn external_forces(&self) -> &[V3<T>] {
        &self.p.f_ext
    }

    /// Per-stage wall-clock times so far.
    pub fn timers(&self) -> &StageTimers {
        &self.timers
    }

    /// Run statistics so far.
    pub fn stats(&self) -> &RunStats {
        &self.stats
    }

    /// Number of particles.
    pub fn n_particles(&self) -> usize {
        self.p.len()
    }

    /// Number of bonds (intact or not).
    pub fn n_bonds(&self) -> usize {
        self.bonds.len()
    }

    /// Bonds that have failed (past peak, including broken ones) and bonds broken.
    pub fn bond_counts(&self) -> (usize, usize) {
        (self.n_failed, self.n_broken)
    }

    /// Advances to time `t_end` exactly (the last step is shortened to land on it).
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), EngineError> {
        while t_end - self.time > 1e-12 * t_end.abs().max(1e-300) {
            self.step_inner(Some(t_end), false)?;
        }
        Ok(())
    }

    /// Like [`Engine::advance_to`], but returns `Ok(false)` at the first step boundary after
    /// `stop` is set (an interrupt), leaving the state consistent for a checkpoint.
    pub fn advance_to_or_stop(
        &mut self,
        t_end: f64,
        stop: &std::sync::atomic::AtomicBool,
    ) -> Result<bool, EngineError> {
        while t_end - self.time > 1e-12 * t_end.abs().max(1e-300) {
            if stop.load(std::sync::atomic::Ordering::Relaxed) {
                return Ok(false);
            }
            self.step_inner(Some(t_end), false)?;
        }
        Ok(true)
    }

    /// Takes one step of the current time step.
    pub fn step(&mut self) -> Result<(), EngineError> {
        self.step_inner(None, false).map(|_| ())
    }

    /// Takes one step and returns the energy terms at the time the step began (kinetic energy
    /// synchronised with positions as the leapfrog's v_{n-1/2} . v_{n+1/2}).
    pub fn step_with_energy(&mut self) -> Result<Energy, EngineError> {
        Ok(self.step_inner(None, true)?.expect("energy requested"))
    }

    /// Linear momentum [kg m/s] and angular momentum about the origin [kg m^2/s], including the
    /// particles' spin. With leapfrog the pair (x_{n+1}, v_{n+1/2}) conserves both exactly.
    pub fn momentum(&self) -> ([f64; 3], [f64; 3]) {
        integrate::momentum(&self.p, &self.clumps)
    }

    fn step_inner(
        &mut self,
        land: Option<f64>,
        want_energy: bool,
    ) -> Result<Option<Energy>, EngineError> {
        // UpdateGrid
        let t0 = std::time::Instant::now();
        if self.effects.contacts && grid::needs_rebuild(&self.grid, self.topology_changed) {
            self.grid.rebuild(&self.p, &self.bonds);
            self.topology_changed = false;
            self.stats.grid_rebuilds += 1;
        }
        let t1 = std::time::Instant::now();
        // ForceParticles
        let report = forces::force_particles(self);
        if report.new_broken > 0 {
            self.topology_changed = true;
        }
        self.n_failed += report.new_failed;
        self.n_broken += report.new_broken;
        let mut energy = None;
        if want_energy {
            energy = Some(forces::potential_energy(self));
        }
        let t2 = std::time::Instant::now();
        // DetermineDt
        let (mut dt, mut limit, violates) = timestep::determine_dt(self, &report);
        if violates {
            self.stats.fixed_dt_violations += 1;
        }
        if let Some(t_end) = land {
            let rest = t_end - self.time;
            if rest <= dt {
                dt = rest;
                limit = DtLimit::Landing;
            }
        }
        let dt_t = T::c(dt);
        let t3 = std::time::Instant::now();
        // MoveParticles
        let kick = T::c(0.5) * (self.dt_drift + dt_t);
        let moved = integrate::move_particles(
            &mut self.p,
            &self.grid.x_ref,
            kick,
            dt_t,
            want_energy,
            self.external_forces_set,
        );
        let rigid = rigid::move_clumps(
            &mut self.p,
            &mut self.clumps,
            &self.grid.x_ref,
            kick,
            dt_t,
            want_energy,
        );
        if let Some(bad) = moved.non_finite.or(rigid.non_finite) {
            return Err(EngineError::NonFinite {
                time: self.time,
                step: self.stats.steps,
                particle: bad,
            });
        }
        self.grid.max_disp2 = moved.max_disp2.max(T::c(rigid.max_disp2));
        self.v_max = moved.max_speed2.max(rigid.max_speed2).sqrt();
        self.external_work += moved.external_work + rigid.external_work;
        if let Some(e) = energy.as_mut() {
            e.kinetic = moved.kinetic_sync + rigid.kinetic_sync;
            e.time = self.time;
            e.external_work = self.external_work;
        }
        self.dt_drift = dt_t;
        self.time += dt;
        self.dt_last = dt;
        self.dt_limit = limit;
        let t4 = std::time::Instant::now();
        self.timers.add(t1 - t0, t2 - t1, t4 - t3, t3 - t2);
        let s = &mut self.stats;
        s.steps += 1;
        s.dt_min = s.dt_min.min(dt);
        s.dt_max = s.dt_max.max(dt);
        *s.limited_by.entry(format!("{limit:?}")).or_default() += 1;
        Ok(energy)
    }

    /// Per-bond status bits (see [`status`]).
    pub fn bond_status(&self) -> impl Iterator<Item = u8> + '_ {
        self.bonds.state.iter().map(|s| s.status)
    }

    /// Bonds with each failure bit set: [tension, compression, shear, broken].
    pub fn failure_modes(&self) -> [usize; 4] {
        let mut c = [0; 4];
        for st in &self.bonds.state {
            status::count(&mut c, st.status);
        }
        c
    }

    /// Per particle: whether any of its bonds has failed, and how many of its bonds are broken.
    pub fn particle_damage(&self) -> (Vec<u8>, Vec<u32>) {
        let n = self.p.len();
        let (mut failed, mut broken) = (vec![0u8; n], vec![0u32; n]);
        for (k, st) in self.bonds.state.iter().enumerate() {
            for end in [self.bonds.i[k] as usize, self.bonds.j[k] as usize] {
                if st.status & status::FAILED != 0 {
                    failed[end] = 1;
                }
                if st.status & status::BROKEN != 0 {
                    broken[end] += 1;
                }
            }
        }
        (failed, broken)
    }

    /// The force every wall takes from the particles now \[N\] (the reaction of the contact forces
    /// of the last ForceParticles pass, re-evaluated from the stored tangential springs).
    pub fn wall_forces(&self) -> Vec<[f64; 3]> {
        forces::wall_forces(self)
    }

    /// Whether bond `b` is broken.
    pub fn is_broken(&self, b: usize) -> bool {
        self.bonds.state[b].status & status::BROKEN != 0
    }

    /// Total energy terms now, from the current (unsynchronised) state: for progress reports.
    pub fn energy_estimate(&self) -> Energy {
        let mut e = forces::potential_energy(self);
        e.kinetic = integrate::kinetic_energy(&self.p, &self.clumps);
        e.time = self.time;
        e.external_work = self.external_work;
        e
    }
}

/// Keeps `BondState` visible to the state view's users.
pub type BondStateOf<T> = BondState<T>;
