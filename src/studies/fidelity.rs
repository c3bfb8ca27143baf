//! Rigid until loaded against deformable throughout: the differences between two realisations
//! of one breakwater scene and seed (the same packing), one with `breakwater.deform_at`, and the
//! tolerances that make the cheaper one acceptable.
//!
//! Tolerances (each "a or b": the larger of an absolute and a relative bound):
//! - failed bonds, per block and summed over the blocks, and in the caisson wall: within 5 bonds
//!   or 20 % of the deformable run's count (a released block misses the static stress it carried
//!   as a rigid body for a few elastic transit times, which shifts which bonds fail first);
//! - each block's largest displacement: within 5 mm or 10 %; its largest rotation and its
//!   rocking amplitude: within 0.05 degree or 10 %;
//! - the peak caisson reaction and the peak load on the wall: within 5 %.

use super::breakwater::Realisation;

/// A difference beyond its tolerance.
#[derive(Clone, Debug, PartialEq)]
pub struct Excess {
    /// What differs (a block's name and the measure).
    pub what: String,
    /// The deformable run's value.
    pub reference: f64,
    /// The rigid-until-loaded run's value.
    pub adaptive: f64,
    /// The tolerance it exceeds.
    pub tolerance: f64,
}

/// The tolerance max(abs, rel |reference|).
fn tolerance(reference: f64, abs: f64, rel: f64) -> f64 {
    abs.max(rel * reference.abs())
}

/// The comparison of a deformable run (`reference`) and a rigid-until-loaded one of the same
/// scene and seed.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// Every measure compared: (what, reference, adaptive, tolerance).
    pub rows: Vec<(String, f64, f64, f64)>,
    /// Blocks that turned deformable in the adaptive run, of all blocks.
    pub released: (usize, usize),
}

impl Comparison {
    /// Compares two realisations (their blocks matched by name).
    pub fn of(reference: &Realisation, adaptive: &Realisation) -> Result<Self, String> {
        if reference.seed != adaptive.seed || reference.blocks.len() != adaptive.blocks.len() {
            return Err("the two realisations are not of the same scene and seed".into());
        }
        let mut rows = Vec::new();
        let mut push = |what: String, r: f64, a: f64, abs: f64, rel: f64| {
            rows.push((what, r, a, tolerance(r, abs, rel)));
        };
        for (r, a) in reference.blocks.iter().zip(&adaptive.blocks) {
            if r.name != a.name {
                return Err(format!("block {} against {}", r.name, a.name));
            }
            push(
                format!("{} failed bonds", r.name),
                r.failed as f64,
                a.failed as f64,
                5.0,
                0.2,
            );
            push(
                format!("{} max displacement [m]", r.name),
                r.max_displacement,
                a.max_displacement,
                5e-3,
                0.1,
            );
            push(
                format!("{} max rotation [deg]", r.name),
                r.max_rotation_deg,
                a.max_rotation_deg,
                0.05,
                0.1,
            );
            push(
                format!("{} rocking [deg]", r.name),
                r.rocking_deg,
                a.rocking_deg,
                0.05,
                0.1,
            );
        }
        let total = |x: &Realisation| x.blocks.iter().map(|b| b.failed as f64).sum::<f64>();
        push(
            "failed bonds in the blocks".into(),
            total(reference),
            total(adaptive),
            5.0,
            0.2,
        );
        push(
            "failed bonds in the caisson wall".into(),
            reference.wall_failed as f64,
            adaptive.wall_failed as f64,
            5.0,
            0.2,
        );
        push(
            "peak caisson reaction [N]".into(),
            reference.peak_caisson_reaction,
            adaptive.peak_caisson_reaction,
            0.0,
            0.05,
        );
        push(
            "peak load on the wall [N]".into(),
            reference.peak_wall_force,
            adaptive.peak_wall_force,
            0.0,
            0.05,
        );
        let released = adaptive
            .blocks
            .iter()
            .filter(|b| b.deformable_from.is_some())
            .count();
        Ok(Comparison {
            rows,
            released: (released, adaptive.blocks.len()),
        })
    }

    /// The measures that differ by more than their tolerance.
    pub fn excesses(&self) -> Vec<Excess> {
        self.rows
            .iter()
            .filter(|(_, r, a, t)| (a - r).abs() > *t)
            .map(|(w, r, a, t)| Excess {
                what: w.clone(),
                reference: *r,
                adaptive: *a,
                tolerance: *t,
            })
            .collect()
    }

    /// A table of every measure, its two values and its tolerance.
    pub fn table(&self) -> String {
        let mut s = format!(
            "{:<44} {:>14} {:>14} {:>12} {:>4}\n",
            "measure", "deformable", "rigid-until", "tolerance", "ok"
        );
        for (w, r, a, t) in &self.rows {
            s += &format!(
                "{w:<44} {r:>14.6} {a:>14.6} {t:>12.4} {:>4}\n",
                if (a - r).abs() <= *t { "yes" } else { "NO" }
            );
        }
        s
    }
}
