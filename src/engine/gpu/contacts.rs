//! The contact forces between bodies, summed on the host over the contact slots read back from
//! the GPU with the pure laws the CPU backend uses (`engine::interact`). (The energy terms and
//! the wall forces are the kernels' own: `energy_terms`, `wall_force_terms`, `reduce_columns`.)

use super::super::interact::{contact_point, pair_force_now, sum_body_contacts};
use super::super::prepared::Prepared;
use crate::real::{Real, V3};

/// Contact slots read back: partner ids and springs of both parities, counts per particle.
pub(super) struct Slots<T> {
    pub sid: Vec<u32>,
    pub sxi: Vec<V3<T>>,
    pub scount: Vec<u32>,
    /// The parity to read.
    pub parity: usize,
    /// Slots per particle.
    pub slots: usize,
}

/// The contact forces between bodies at the state read back (the CPU's
/// `forces::body_contacts`, from the slots of the last step; each pair at its lower index).
pub(super) fn body_contacts<T: Real>(
    h: &Prepared<T>,
    x: &[V3<T>],
    v: &[V3<T>],
    w: &[V3<T>],
    s: &Slots<T>,
) -> Vec<crate::engine::BodyContact> {
    let p = &h.p;
    let n = p.len();
    let base = s.parity * n * s.slots;
    let mut pairs = Vec::new();
    for i in 0..n {
        for q in 0..s.scount[s.parity * n + i] as usize {
            let slot = base + i * s.slots + q;
            let j = s.sid[slot] as usize;
            if j < i || p.body[i] == p.body[j] {
                continue;
            }
            let law = &h.laws[h.law_index(p.material[i], p.material[j])];
            if let Some(f) = pair_force_now(
                law,
                [x[i], x[j]],
                [v[i], v[j]],
                [w[i], w[j]],
                [p.radius[i], p.radius[j]],
                [p.inv_mass[i], p.inv_mass[j]],
                s.sxi[slot],
            ) {
                let at = contact_point([x[i], x[j]], [p.radius[i], p.radius[j]]);
                pairs.push((i, j, f.map(|c| c.f64()), at));
            }
        }
    }
    sum_body_contacts(&p.body, pairs.into_iter())
}
