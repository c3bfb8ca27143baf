//! The final run summary.

use crate::engine::{Energy, RunStats, StageTimers};
use serde::Serialize;

/// Everything a run reports at the end.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Scene title.
    pub title: String,
    /// Precision.
    pub precision: String,
    /// Threads.
    pub threads: usize,
    /// Particles.
    pub particles: usize,
    /// Bonds.
    pub bonds: usize,
    /// Run statistics.
    pub stats: RunStats,
    /// Simulated time \[s\].
    pub simulated_time: f64,
    /// Energy at the start.
    pub energy_start: Energy,
    /// Energy at the end.
    pub energy_end: Energy,
    /// Failed bonds at the end.
    pub failed_bonds: usize,
    /// Broken bonds at the end.
    pub broken_bonds: usize,
    /// Bonds failed in tension, compression, shear, and broken.
    pub failure_modes: [usize; 4],
    /// Crack area at the end: the summed areas of the broken bonds \[m^2\].
    pub crack_area: f64,
    /// Wall-clock seconds per stage.
    pub stage_seconds: Vec<(String, f64)>,
    /// Wall-clock seconds of the steps (on the GPU the batches; the stages are not split there).
    pub wall_seconds: f64,
    /// Bond-steps per second of wall-clock time (all bonds, broken ones included: the run's
    /// size, not the kernels' work; `bench freefall` counts the intact ones).
    pub bond_steps_per_s: f64,
    /// Particle-steps per second.
    pub particle_steps_per_s: f64,
    /// Backend ("cpu" or "gpu").
    pub backend: String,
    /// A co-simulation's cost (None: a plain run).
    pub coupling: Option<CouplingCost>,
    /// What the time-series records cost.
    pub records: RecordCost,
}

/// What the time-series records cost within the run (issue 14's bound: under 5 % of the run
/// for 100,000 records of a small scene).
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct RecordCost {
    /// Records written in this run (a restart's own).
    pub records: u64,
    /// Wall seconds of the records' own work: their state (block reductions, wall forces),
    /// energy reads that took no step, NetCDF and CSV writes.
    pub record_seconds: f64,
    /// Wall seconds the records' energy terms added to the steps that evaluated them
    /// (`StageTimers::energy_extra`).
    pub energy_seconds: f64,
    /// Wall seconds of the run's loop over its output times (steps, records, frames and
    /// checkpoints).
    pub run_seconds: f64,
}

impl RecordCost {
    /// The records' share of the run's loop.
    pub fn share(&self) -> f64 {
        (self.record_seconds + self.energy_seconds) / self.run_seconds.max(1e-12)
    }
}

/// Where a co-simulation's wall time went.
#[derive(Clone, Debug, Serialize)]
pub struct CouplingCost {
    /// Windows taken.
    pub windows: u64,
    /// Passes over the windows of an iterated coupling (0: explicit).
    pub passes: u64,
    /// Per partner (the DEM included): its name and the wall seconds in its calls (inputs
    /// set, step).
    pub partner_seconds: Vec<(String, f64)>,
    /// The master's own wall seconds (extrapolation, exchange, bookkeeping).
    pub master_seconds: f64,
}

impl Summary {
    /// Collects the summary from the pieces.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        title: &str,
        precision: &str,
        threads: usize,
        particles: usize,
        bonds: usize,
        stats: &RunStats,
        simulated_time: f64,
        energy_start: Energy,
        energy_end: Energy,
        counts: (usize, usize),
        failure_modes: [usize; 4],
        timers: &StageTimers,
        backend: &str,
    ) -> Self {
        let wall = timers.wall.as_secs_f64().max(1e-12);
        Summary {
            title: title.to_string(),
            precision: precision.to_string(),
            threads,
            particles,
            bonds,
            stats: stats.clone(),
            simulated_time,
            energy_start,
            energy_end,
            failed_bonds: counts.0,
            broken_bonds: counts.1,
            failure_modes,
            crack_area: 0.0,
            coupling: None,
            records: RecordCost::default(),
            stage_seconds: timers
                .stages()
                .iter()
                .map(|(n, s)| (n.to_string(), *s))
                .collect(),
            wall_seconds: timers.wall.as_secs_f64(),
            bond_steps_per_s: bonds as f64 * stats.steps as f64 / wall,
            particle_steps_per_s: particles as f64 * stats.steps as f64 / wall,
            backend: backend.to_string(),
        }
    }

    /// Human-readable text.
    pub fn text(&self) -> String {
        let s = &self.stats;
        let e0 = &self.energy_start;
        let e1 = &self.energy_end;
        let balance = e0.total() + e1.external_work - e1.total();
        let mut out = String::new();
        out += &format!("== {} ==\n", self.title);
        out += &format!(
            "particles {}  bonds {}  precision {}  threads {}\n",
            self.particles, self.bonds, self.precision, self.threads
        );
        out += &format!(
            "steps {}  simulated {:.6} s  dt {:.3e} .. {:.3e} s  neighbour rebuilds {}\n",
            s.steps, self.simulated_time, s.dt_min, s.dt_max, s.grid_rebuilds
        );
        let lim: Vec<String> = s
            .limited_by
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect();
        out += &format!("dt limited by: {}\n", lim.join(", "));
        if s.fixed_dt_violations > 0 {
            out += &format!(
                "WARNING: the fixed dt exceeded the elastic limit in {} steps\n",
                s.fixed_dt_violations
            );
        }
        {
            out += &format!(
                "energy [J]      start          end\n  kinetic     {:>12.5e} {:>12.5e}\n  gravity     {:>12.5e} {:>12.5e}\n  bond elastic{:>12.5e} {:>12.5e}\n  contact el. {:>12.5e} {:>12.5e}\n  total       {:>12.5e} {:>12.5e}\n  external work since start {:.5e}\n  dissipated (damping, friction, plastic slip, breaking; the balance) {:.5e}\n",
                e0.kinetic, e1.kinetic, e0.gravity, e1.gravity, e0.bond_elastic, e1.bond_elastic, e0.contact_elastic, e1.contact_elastic, e0.total(), e1.total(), e1.external_work, balance
            );
        }
        let fm = self.failure_modes;
        out += &format!(
            "bonds: failed {} (in tension {}, compression {}, shear {})  broken {} (crack area {:.4} m^2)\n",
            self.failed_bonds, fm[0], fm[1], fm[2], self.broken_bonds, self.crack_area
        );
        let stages: Vec<String> = self
            .stage_seconds
            .iter()
            .map(|(n, t)| format!("{n} {t:.3} s"))
            .collect();
        if self.backend == "cpu" {
            out += &format!(
                "stages: {}; wall time of the steps {:.3} s\n",
                stages.join(", "),
                self.wall_seconds
            );
        } else {
            out += &format!("GPU wall time of the steps {:.3} s (batched; `bench freefall --backend gpu` splits it by stage)\n", self.wall_seconds);
        }
        out += &format!(
            "throughput: {:.3e} bond-steps/s, {:.3e} particle-steps/s\n",
            self.bond_steps_per_s, self.particle_steps_per_s
        );
        let r = &self.records;
        if r.records > 0 {
            out += &format!(
                "records: {} cost {:.3} s ({:.1} % of the run's {:.3} s; {:.1} us each: {:.1} writing, {:.1} their energy terms)\n",
                r.records,
                r.record_seconds + r.energy_seconds,
                100.0 * r.share(),
                r.run_seconds,
                1e6 * (r.record_seconds + r.energy_seconds) / r.records as f64,
                1e6 * r.record_seconds / r.records as f64,
                1e6 * r.energy_seconds / r.records as f64,
            );
        }
        if let Some(c) = &self.coupling {
            let per = |s: f64| 1e6 * s / c.windows.max(1) as f64;
            let parts: Vec<String> = c
                .partner_seconds
                .iter()
                .map(|(n, s)| format!("{n} {s:.3} s ({:.1} us/window)", per(*s)))
                .collect();
            let passes = if c.passes > 0 {
                format!(" in {} passes", c.passes)
            } else {
                String::new()
            };
            out += &format!(
                "co-simulation: {} windows{passes}; {}; master {:.3} s ({:.2} us/window)\n",
                c.windows,
                parts.join(", "),
                c.master_seconds,
                per(c.master_seconds)
            );
        }
        out
    }
}
