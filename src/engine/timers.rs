//! Wall-clock timers of the four step stages (the paper's Fig. 4).

use std::time::Duration;

/// Accumulated time per stage.
#[derive(Clone, Copy, Debug, Default)]
pub struct StageTimers {
    /// UpdateGrid: neighbour search (cell list and candidate pairs).
    pub update_grid: Duration,
    /// ForceParticles: bond, contact and wall forces gathered per particle.
    pub force_particles: Duration,
    /// MoveParticles: leapfrog integration.
    pub move_particles: Duration,
    /// DetermineDt: the next time step.
    pub determine_dt: Duration,
    /// Wall-clock time of the steps, bookkeeping between the stages included (on the GPU: of
    /// the batches of steps, where the stages are not timed one by one).
    pub wall: Duration,
    /// Steps timed.
    pub steps: u64,
    /// Of them, the steps that also evaluated a record's energy terms (CPU), and their wall time.
    pub energy_steps: u64,
    /// Wall-clock time of the `energy_steps`.
    pub energy_wall: Duration,
}

impl StageTimers {
    /// Adds one step's stage times.
    pub fn add(&mut self, g: Duration, f: Duration, m: Duration, d: Duration) {
        self.update_grid += g;
        self.force_particles += f;
        self.move_particles += m;
        self.determine_dt += d;
        self.steps += 1;
    }

    /// The time the records' energy terms added to the steps that evaluated them \[s\]: their
    /// number times their mean wall time less the other steps' (0 where either is missing).
    /// Measured within the run, step against step, so it holds on a machine whose speed drifts.
    pub fn energy_extra(&self) -> f64 {
        let plain = self.steps.saturating_sub(self.energy_steps);
        if self.energy_steps == 0 || plain == 0 {
            return 0.0;
        }
        let mean_energy = self.energy_wall.as_secs_f64() / self.energy_steps as f64;
        let mean_plain = (self.wall - self.energy_wall).as_secs_f64() / plain as f64;
        (self.energy_steps as f64 * (mean_energy - mean_plain)).max(0.0)
    }

    /// Sum of the four stages.
    pub fn total(&self) -> Duration {
        self.update_grid + self.force_particles + self.move_particles + self.determine_dt
    }

    /// The stages as (name, seconds).
    pub fn stages(&self) -> [(&'static str, f64); 4] {
        [
            ("UpdateGrid", self.update_grid.as_secs_f64()),
            ("ForceParticles", self.force_particles.as_secs_f64()),
            ("MoveParticles", self.move_particles.as_secs_f64()),
            ("DetermineDt", self.determine_dt.as_secs_f64()),
        ]
    }
}
