//! Objectivity of the bond law: a bonded block spinning or tumbling in free flight (no gravity,
//! no contact). A rigid rotation must not strain a bond, so the only bond energy is the
//! centrifugal stretch, no bond fails, and the energy balance's dissipated remainder
//! (E_0 + W_ext - E(t), what the dash-pots took) never goes negative.
//!
//! The analytic reference is a spinning slender bar (rotating about an axis through its middle,
//! normal to it): in uniaxial stress sigma(x) = rho Omega^2 (h^2 - x^2) / 2 along the half
//! length h, the strain energy is U = 2 A rho^2 Omega^4 h^5 / (15 E) ([`spinning_bar_energy`]).

use crate::engine::{advance_uninterrupted, build, Backend, EngineError, Until};
use crate::scene;

/// One record of a spin run.
#[derive(Clone, Copy, Debug)]
pub struct SpinRecord {
    /// Time \[s\].
    pub time: f64,
    /// Elastic energy in the bonds \[J\].
    pub bond_elastic: f64,
    /// Kinetic energy \[J\].
    pub kinetic: f64,
    /// Dissipated remainder E_0 + W_ext - E(t) \[J\]: what the dash-pots took; negative means
    /// energy was created.
    pub remainder: f64,
    /// Bonds with a failure bit, and broken bonds.
    pub failed: (usize, usize),
}

/// A spin run: the records and the initial kinetic energy (the scale of round-off).
#[derive(Clone, Debug)]
pub struct SpinRun {
    /// Kinetic energy at t = 0 \[J\].
    pub kinetic0: f64,
    /// One record per `records` of the horizon.
    pub records: Vec<SpinRecord>,
    /// Time steps taken.
    pub steps: u64,
}

impl SpinRun {
    /// The most negative dissipated remainder over the run, relative to the initial kinetic
    /// energy (0 when never negative).
    pub fn worst_remainder(&self) -> f64 {
        self.records
            .iter()
            .map(|r| r.remainder / self.kinetic0)
            .fold(0.0, f64::min)
    }

    /// The largest number of failed bonds seen.
    pub fn max_failed(&self) -> usize {
        self.records.iter().map(|r| r.failed.0).max().unwrap_or(0)
    }
}

/// Strain energy \[J\] of a slender bar of section `area` \[m^2\], half length `h` \[m\],
/// density `rho` and modulus `e`, spinning at `omega` \[rad/s\] about an axis through its middle
/// normal to it: U = int sigma^2 / (2E) A dx with sigma = rho omega^2 (h^2 - x^2) / 2, which is
/// 2 A rho^2 omega^4 h^5 / (15 E).
pub fn spinning_bar_energy(area: f64, h: f64, rho: f64, e: f64, omega: f64) -> f64 {
    2.0 * area * rho * rho * omega.powi(4) * h.powi(5) / (15.0 * e)
}

/// A body given as scene TOML (`[[bodies]]` table lines without the header), spinning at
/// `angular_velocity` \[rad/s\] about its centroid, without gravity, run for `t_end` \[s\] on
/// `backend`, recorded `records` times. `tables` holds extra top-level tables of the scene
/// (e.g. `[time]` with `elastic_safety = 0.25`, or `[resolution]` and `[materials.concrete]`
/// for a random packing), or is empty.
pub fn spin_run<T: crate::engine::gpu::GpuReal>(
    tables: &str,
    body: &str,
    angular_velocity: [f64; 3],
    t_end: f64,
    records: usize,
    backend: Backend,
) -> Result<SpinRun, String> {
    let [wx, wy, wz] = angular_velocity;
    let text = format!(
        "title = \"spin\"\n{tables}\n[effects]\ngravity = false\n[[bodies]]\n{body}\n\
         angular_velocity = [{wx:?}, {wy:?}, {wz:?}]\n"
    );
    let s = scene::parse(&text, "spin").map_err(|e| e.to_string())?;
    let b = crate::setup::build(&s, "spin").map_err(|e| e.to_string())?;
    let mut e = build::<T>(&b.model, backend).map_err(|e| e.to_string())?;
    let mut run = || -> Result<SpinRun, EngineError> {
        let e0 = e.energy()?;
        let mut out = Vec::with_capacity(records);
        for k in 1..=records {
            advance_uninterrupted(
                &mut *e,
                Until::Time(t_end * k as f64 / records as f64),
                None,
            )?;
            let en = e.energy()?;
            let counts = e.bond_counts();
            out.push(SpinRecord {
                time: en.time,
                bond_elastic: en.bond_elastic,
                kinetic: en.kinetic,
                remainder: e0.total() + en.external_work - en.total(),
                failed: counts,
            });
        }
        Ok(SpinRun {
            kinetic0: e0.kinetic,
            records: out,
            steps: e.stats().steps,
        })
    };
    run().map_err(|e| e.to_string())
}
