//! The CPU engine: the model's arrays in precision `T` and the step of four stages.

use super::super::guard;
use super::super::model::DtControl;
use super::super::prepared::Prepared;
use super::super::simulator::{reached, Backend, Mutate, Query, SimSnapshot, Step};
use super::super::state::{Bonds, Clumps, Particles, StateView};
use super::super::{DtLimit, Energy, EngineError, Model, RunStats, StageTimers, Wall};
use super::{forces, grid, integrate, loads, release, rigid, timestep};
use crate::engine::model::{BondMode, Effects};
use crate::loads::SurfaceLoad;
use crate::physics::bond::{status, BondParams};
use crate::physics::contact::ContactLaw;
use crate::real::{Real, V3};
use std::borrow::Cow;
use std::sync::atomic::{AtomicBool, Ordering};

/// The DEM engine on the CPU cores, in precision `T`.
#[derive(Clone)]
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
    pub(crate) wall_laws: Vec<ContactLaw<T>>,
    pub(crate) n_materials: usize,
    pub(crate) effects: Effects,
    pub(crate) dt_control: DtControl,
    pub(crate) gravity: V3<T>,
    pub(crate) loads: Vec<SurfaceLoad>,
    pub(crate) time: f64,
    /// Length of the last drift (x_n - x_{n-1} = v dt_drift); zero before the first step.
    pub(crate) dt_drift: T,
    /// The last step taken and what limited it.
    pub(crate) dt_last: f64,
    pub(crate) dt_limit: DtLimit,
    /// Stability factors sqrt(1 + zeta^2) - zeta of the bond and contact dash-pots.
    pub(crate) damping_factors: (f64, f64),
    /// Hertz constant of the contact-duration limit (see [`Prepared::hertz_time`]).
    pub(crate) hertz_time: f64,
    /// Largest particle speed after the last move [m/s].
    pub(crate) v_max: f64,
    /// The elastic limit sqrt(m/K) of the stiffest particle at the last step \[s\] (for the
    /// cause of an instability).
    pub(crate) elastic_limit: f64,
    pub(crate) external_work: f64,
    pub(crate) external_forces_set: bool,
    /// The next step computes the energy at its start (a deferred read), kept in `deferred`.
    pub(crate) energy_requested: bool,
    pub(crate) deferred: Option<Energy>,
    pub(crate) stats: RunStats,
    pub(crate) timers: StageTimers,
    /// Bonds newly broken since the last rebuild: they need a neighbour-list rebuild.
    pub(crate) topology_changed: bool,
    pub(crate) n_failed: usize,
    pub(crate) n_broken: usize,
}

impl<T: Real> Engine<T> {
    /// Builds an engine from a model.
    pub fn new(model: &Model) -> Result<Self, EngineError> {
        let m = Prepared::<T>::new(model)?;
        let n = m.p.len();
        // At least one slot per particle, so the gather can zip one chunk per particle.
        let wall_xi = vec![[T::zero(); 3]; n * m.walls.len().max(1)];
        let v_max =
            m.p.v
                .iter()
                .map(|v| crate::real::norm(*v).f64())
                .fold(0.0, f64::max);
        Ok(Engine {
            grid: grid::NeighbourList::new(m.skin_factor),
            p: m.p,
            bonds: m.bonds,
            classes: m.classes,
            clumps: m.clumps,
            class_stiffness: m.class_stiffness,
            walls: m.walls,
            wall_xi,
            laws: m.laws,
            wall_laws: m.wall_laws,
            n_materials: m.n_materials,
            effects: m.effects,
            dt_control: m.dt_control,
            gravity: m.gravity,
            loads: Vec::new(),
            time: 0.0,
            dt_drift: T::zero(),
            dt_last: 0.0,
            dt_limit: DtLimit::Elastic,
            damping_factors: m.damping_factors,
            hertz_time: m.hertz_time,
            v_max,
            elastic_limit: f64::INFINITY,
            external_work: 0.0,
            external_forces_set: false,
            energy_requested: false,
            deferred: None,
            stats: RunStats {
                dt_min: f64::INFINITY,
                ..Default::default()
            },
            timers: StageTimers::default(),
            topology_changed: true,
            n_failed: 0,
            n_broken: 0,
        })
    }

    /// The external forces currently set \[N\].
    pub fn external_forces(&self) -> &[V3<T>] {
        &self.p.f_ext
    }

    /// Takes one step and returns the energy terms at the time the step began (kinetic energy
    /// synchronised with positions as the leapfrog's v_{n-1/2} . v_{n+1/2}).
    pub fn step_with_energy(&mut self) -> Result<Energy, EngineError> {
        Ok(self.step_inner(None, true)?.expect("energy requested"))
    }

    /// Per-bond status bits (see [`status`]).
    pub fn bond_status(&self) -> impl Iterator<Item = u8> + '_ {
        self.bonds.state.iter().map(|s| s.status)
    }

    /// Whether bond `b` is broken.
    pub fn is_broken(&self, b: usize) -> bool {
        self.bonds.state[b].status & status::BROKEN != 0
    }

    /// Bonds not broken (the bonds a step evaluates, unless they are dormant in a block that
    /// is rigid until loaded).
    pub fn n_intact_bonds(&self) -> usize {
        self.bonds.len() - self.n_broken
    }

    /// Energy terms from the current (unsynchronised) state: kinetic energy of the half-step
    /// velocities, elastic terms of the last spring histories. For progress reports.
    pub fn energy_estimate(&self) -> Energy {
        let mut e = forces::potential_energy(self);
        e.kinetic = integrate::kinetic_energy(&self.p, &self.clumps);
        e.time = self.time;
        e.external_work = self.external_work;
        e
    }

    pub(crate) fn step_inner(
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
        // ForceParticles (the loads first: they are part of each particle's external force)
        if !self.loads.is_empty() {
            loads::apply_loads(&mut self.p, &self.loads, self.time);
        }
        let report = forces::force_particles(self, want_energy);
        if report.new_broken > 0 {
            self.topology_changed = true;
        }
        self.n_failed += report.new_failed;
        self.n_broken += report.new_broken;
        let mut energy = None;
        if want_energy {
            energy = Some(forces::potential_energy_with(self, report.bond_elastic));
        }
        let t2 = std::time::Instant::now();
        // DetermineDt
        let (mut dt, mut limit, violates) = timestep::determine_dt(self, &report);
        self.elastic_limit = report.min_mass_per_stiffness.sqrt();
        // A step that cannot advance the time (a speed of 1e300 m/s makes the contact limit
        // vanish) would repeat forever: stop with its cause.
        if !(dt > 0.0 && self.time + dt > self.time) {
            return Err(EngineError::NoProgress {
                time: self.time,
                dt,
                limit: format!("{limit:?}").to_lowercase(),
            });
        }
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
        let external = self.external_forces_set || !self.loads.is_empty();
        let moved = integrate::move_particles(
            &mut self.p,
            &self.grid.x_ref,
            kick,
            dt_t,
            want_energy,
            external,
        );
        let rigid = rigid::move_clumps(
            &mut self.p,
            &mut self.clumps,
            &self.grid.x_ref,
            kick,
            dt_t,
            want_energy,
        );
        let cause = || guard::likely_cause(&self.dt_control, dt, limit, self.elastic_limit);
        if let Some(bad) = moved.non_finite.or(rigid.non_finite) {
            return Err(EngineError::NonFinite {
                time: self.time,
                step: self.stats.steps,
                particle: bad,
                cause: cause(),
            });
        }
        let (rate2, fastest) = if rigid.max_rate2.0 > moved.max_rate2.0 {
            rigid.max_rate2
        } else {
            moved.max_rate2
        };
        let ratio = rate2.sqrt() * dt;
        let interacting = self.effects.bonds != BondMode::None || report.contact_possible;
        if guard::step_too_long(ratio, interacting) {
            return Err(EngineError::Unstable {
                time: self.time,
                step: self.stats.steps,
                particle: fastest,
                what: format!(
                    "moved {:.3e} m in one step of {dt:.3e} s, {ratio:.2} of its radius (the limit is {})",
                    ratio * self.p.radius[fastest].f64(),
                    guard::STEP_DISPLACEMENT_LIMIT
                ),
                cause: cause(),
            });
        }
        self.grid.max_disp2 = moved.max_disp2.max(T::c(rigid.max_disp2));
        self.v_max = moved.max_speed2.max(rigid.max_speed2).sqrt();
        if let Some(e) = energy.as_mut() {
            e.kinetic = moved.kinetic_sync + rigid.kinetic_sync;
            e.time = self.time;
            // The work up to t_n, where the other terms stand (this step's comes after).
            e.external_work = self.external_work;
        }
        self.external_work += moved.external_work + rigid.external_work;
        self.dt_drift = dt_t;
        // A landing step ends exactly on its target (time + (t - time) can miss it by an ulp).
        self.time = match (limit, land) {
            (DtLimit::Landing, Some(t_end)) => t_end,
            _ => self.time + dt,
        };
        self.dt_last = dt;
        self.dt_limit = limit;
        // A rigid-until-loaded block that this step's forces overload turns deformable now.
        if self.clumps.release_force.iter().any(|f| f.is_finite()) {
            release::release_loaded(self);
        }
        let t4 = std::time::Instant::now();
        self.timers.add(t1 - t0, t2 - t1, t4 - t3, t3 - t2);
        self.timers.wall += t4 - t0;
        if want_energy {
            self.timers.energy_steps += 1;
            self.timers.energy_wall += t4 - t0;
        }
        let s = &mut self.stats;
        s.steps += 1;
        s.dt_min = s.dt_min.min(dt);
        s.dt_max = s.dt_max.max(dt);
        *s.limited_by.entry(format!("{limit:?}")).or_default() += 1;
        Ok(energy)
    }

    /// One step (landing on `land` if it would pass it), computing the energy at its start
    /// when a deferred read asked for it.
    fn step_deferring(&mut self, land: Option<f64>) -> Result<(), EngineError> {
        let want = std::mem::take(&mut self.energy_requested);
        if let Some(en) = self.step_inner(land, want)? {
            self.deferred = Some(en);
        }
        Ok(())
    }

    /// The view of the state, borrowed.
    pub fn view(&self) -> StateView<'_, T> {
        StateView {
            x: Cow::Borrowed(&self.p.x),
            v: Cow::Borrowed(&self.p.v),
            w: Cow::Borrowed(&self.p.w),
            radius: Cow::Borrowed(&self.p.radius),
            mass: Cow::Borrowed(&self.p.mass),
            body: Cow::Borrowed(&self.p.body),
            force: Cow::Borrowed(&self.p.force),
            bond_i: Cow::Borrowed(&self.bonds.i),
            bond_j: Cow::Borrowed(&self.bonds.j),
            bond_state: Cow::Borrowed(&self.bonds.state),
        }
    }
}

impl<T: Real> Step<T> for Engine<T> {
    fn time(&self) -> f64 {
        self.time
    }

    fn last_dt(&self) -> (f64, DtLimit) {
        (self.dt_last, self.dt_limit)
    }

    fn step(&mut self) -> Result<(), EngineError> {
        self.step_deferring(None)
    }

    fn step_toward(&mut self, t: f64) -> Result<(), EngineError> {
        self.step_deferring(Some(t))
    }

    fn advance_to_or_stop(&mut self, t: f64, stop: &AtomicBool) -> Result<bool, EngineError> {
        while !reached(self.time, t) {
            if stop.load(Ordering::Relaxed) {
                return Ok(false);
            }
            self.step_deferring(Some(t))?;
        }
        // Reached within the rounding of a sum of steps (1e-12 relative): the engine stands at
        // t itself, so a record or a co-simulation window is stamped with its exact time.
        self.time = t;
        Ok(true)
    }
}

impl<T: Real> Query<T> for Engine<T> {
    fn backend(&self) -> Backend {
        Backend::Cpu
    }

    fn device(&self) -> String {
        format!("CPU, {} thread(s)", rayon::current_num_threads())
    }

    fn state(&self) -> StateView<'_, T> {
        self.view()
    }

    fn energy(&self) -> Result<Energy, EngineError> {
        let mut probe = self.clone();
        // The probe's dt only enters the synchronised kinetic energy; a landing step would
        // shorten it, the probe takes the step DetermineDt chooses.
        Ok(probe.step_inner(None, true)?.expect("energy requested"))
    }

    fn can_defer_energy(&self) -> bool {
        true
    }

    fn bond_counts(&self) -> (usize, usize) {
        (self.n_failed, self.n_broken)
    }

    fn clump_releases(&self) -> Vec<Option<f64>> {
        self.clumps.released_at.clone()
    }

    fn failure_modes(&self) -> [usize; 4] {
        let mut c = [0; 4];
        for st in &self.bonds.state {
            status::count(&mut c, st.status);
        }
        c
    }

    fn n_particles(&self) -> usize {
        self.p.len()
    }

    fn n_bonds(&self) -> usize {
        self.bonds.len()
    }

    fn wall_forces(&self) -> Vec<[f64; 3]> {
        forces::wall_forces(self)
    }

    fn body_contacts(&self) -> Vec<crate::engine::BodyContact> {
        forces::body_contacts(self)
    }

    fn wall_points(&self) -> Vec<[f64; 3]> {
        self.walls
            .iter()
            .map(|w| w.point.map(|c| c.f64()))
            .collect()
    }

    fn applied_forces(&self) -> Vec<V3<f64>> {
        // The loads at the current heights and time, as the next step applies them.
        let factors = loads::factors(&self.loads, self.time);
        (0..self.p.len())
            .map(|i| {
                loads::applied(
                    &self.loads,
                    &factors,
                    i,
                    self.p.x[i],
                    self.p.v[i],
                    self.time,
                    self.p.f_ext[i],
                )
                .map(|c| c.f64())
            })
            .collect()
    }

    fn snapshot(&self) -> SimSnapshot<T> {
        SimSnapshot::Cpu(Box::new(self.cpu_snapshot()))
    }

    fn stats(&self) -> RunStats {
        self.stats.clone()
    }

    fn momentum(&self) -> ([f64; 3], [f64; 3]) {
        // Clumps carry their own angular momentum.
        integrate::momentum(&self.p, &self.clumps)
    }

    fn timers(&self) -> StageTimers {
        self.timers
    }

    fn elastic_limit(&self) -> f64 {
        self.elastic_limit
    }
}

impl<T: Real> Mutate<T> for Engine<T> {
    fn defer_energy(&mut self) {
        self.energy_requested = true;
        self.deferred = None;
    }

    fn take_deferred_energy(&mut self) -> Option<Energy> {
        self.deferred.take()
    }

    fn set_wall_point(&mut self, index: usize, point: [f64; 3]) -> Result<(), EngineError> {
        super::super::simulator::check_wall_point(index, self.walls.len(), point)?;
        self.walls[index].point = point.map(T::c);
        Ok(())
    }

    fn set_velocities(&mut self, particles: &[usize], v: [f64; 3]) -> Result<(), EngineError> {
        let p = &self.p;
        super::super::simulator::check_kinematic(
            particles,
            p.len(),
            |i| p.inv_mass[i] == T::zero() && p.clump[i] == super::super::state::NO_CLUMP,
            v,
        )?;
        for &i in particles {
            self.p.v[i] = v.map(T::c);
        }
        Ok(())
    }

    fn set_external_forces(&mut self, f: &[V3<T>]) -> Result<(), EngineError> {
        if f.len() != self.p.len() {
            return Err(EngineError::Load(format!(
                "{} external forces for {} particles",
                f.len(),
                self.p.len()
            )));
        }
        if let Some(i) = f.iter().position(|v| v.iter().any(|c| !c.is_finite())) {
            return Err(EngineError::Load(format!(
                "external force on particle {i} is not finite"
            )));
        }
        self.p.f_ext.copy_from_slice(f);
        self.external_forces_set = true;
        if self.loads.is_empty() {
            self.p.f_app.copy_from_slice(f);
        }
        Ok(())
    }

    fn add_load(&mut self, load: SurfaceLoad) -> Result<(), EngineError> {
        load.check(self.p.len(), &load.name)
            .map_err(EngineError::Load)?;
        self.loads.push(load);
        Ok(())
    }

    fn clear_loads(&mut self) {
        self.loads.clear();
        self.p.f_app.copy_from_slice(&self.p.f_ext);
    }

    fn restore(&mut self, s: SimSnapshot<T>) -> Result<(), EngineError> {
        match s {
            SimSnapshot::Cpu(s) => self.cpu_restore(*s).map_err(EngineError::Restore),
            SimSnapshot::Gpu(_) => Err(EngineError::Restore(
                "the snapshot is of the GPU backend, this engine runs on the CPU".into(),
            )),
        }
    }
}
