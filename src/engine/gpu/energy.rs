//! Host-side sums over state read back from the GPU: the energy terms and the wall forces,
//! with the same pure laws the CPU backend uses (`physics`, `engine::interact`).

use super::super::interact::{
    bond_elastic_energy, pair_force_now, sum_body_contacts, wall_energy, wall_forces_at,
};
use super::super::model::BondMode;
use super::super::prepared::Prepared;
use super::super::state::BondState;
use super::super::Energy;
use crate::physics::bond::status;
use crate::physics::contact::{contact_energy, pair_radius};
use crate::real::{dot, norm, sub, Real, V3};

/// The state at t_n, before the probe step.
pub(super) struct Before<T> {
    pub x: Vec<V3<T>>,
    pub v: Vec<V3<T>>,
    pub w: Vec<V3<T>>,
    pub wext: Vec<T>,
}

/// What the probe step's ForceParticles and MoveParticles wrote.
pub(super) struct After<T> {
    /// v_{n+1/2}.
    pub v: Vec<V3<T>>,
    pub w: Vec<V3<T>>,
    /// Bond states evaluated at x_n.
    pub bonds: Vec<BondState<T>>,
    /// Contact slots (both parities) and their springs.
    pub sid: Vec<u32>,
    pub sxi: Vec<V3<T>>,
    pub scount: Vec<u32>,
    pub wall_xi: Vec<V3<T>>,
    /// The parity the probe step wrote its contact slots in.
    pub parity: usize,
    /// Slots per particle.
    pub slots: usize,
}

/// The energy terms at t_n, as the CPU's `step_with_energy` defines them.
pub(super) fn energy<T: Real>(h: &Prepared<T>, b: &Before<T>, a: &After<T>, time: f64) -> Energy {
    let p = &h.p;
    let n = p.len();
    let (mut kinetic, mut gravity, mut external_work) = (0.0, 0.0, 0.0);
    for i in 0..n {
        external_work += b.wext[i].f64();
        if p.inv_mass[i] == T::zero() {
            continue;
        }
        let inertia = T::c(0.4) * p.mass[i] * p.radius[i] * p.radius[i];
        kinetic += 0.5 * (p.mass[i] * dot(b.v[i], a.v[i]) + inertia * dot(b.w[i], a.w[i])).f64();
        gravity -= p.mass[i].f64() * dot(h.gravity, b.x[i]).f64();
    }
    let mut bond_elastic = 0.0;
    if h.effects.bonds != BondMode::None {
        let fracture = h.effects.bonds == BondMode::Fracture;
        for (k, st) in a.bonds.iter().enumerate() {
            if st.status & status::BROKEN != 0 {
                continue;
            }
            let (i, j) = (h.bonds.i[k] as usize, h.bonds.j[k] as usize);
            let prm = &h.classes[h.bonds.class[k] as usize];
            bond_elastic += bond_elastic_energy(prm, b.x[i], b.x[j], st, fracture);
        }
    }
    let mut contact_elastic = 0.0;
    if h.effects.contacts {
        let base = a.parity * n * a.slots;
        for i in 0..n {
            for q in 0..a.scount[a.parity * n + i] as usize {
                let slot = base + i * a.slots + q;
                let j = a.sid[slot] as usize;
                // Each pair is stored at both particles; count it at the lower index, whose
                // spring has the CPU pair list's orientation.
                if j < i {
                    continue;
                }
                let delta = p.radius[i] + p.radius[j] - norm(sub(b.x[j], b.x[i]));
                if delta > T::zero() {
                    let law = &h.laws[h.law_index(p.material[i], p.material[j])];
                    let r_eff = pair_radius(T::c(2.0) * p.radius[i], T::c(2.0) * p.radius[j]);
                    contact_elastic += contact_energy(law, delta, r_eff, a.sxi[slot]).f64();
                }
            }
        }
        contact_elastic += wall_energy(
            &h.walls,
            &h.wall_laws,
            h.n_materials,
            &b.x,
            &p.radius,
            &p.material,
            &a.wall_xi,
        );
    }
    Energy {
        time,
        kinetic,
        gravity,
        bond_elastic,
        contact_elastic,
        external_work,
    }
}

/// The force every wall takes from the particles at the state read back (the CPU's
/// `forces::wall_forces`).
pub(super) fn wall_forces<T: Real>(
    h: &Prepared<T>,
    x: &[V3<T>],
    v: &[V3<T>],
    w: &[V3<T>],
    wall_xi: &[V3<T>],
) -> Vec<[f64; 3]> {
    let p = &h.p;
    wall_forces_at(
        &h.walls,
        &h.wall_laws,
        h.n_materials,
        [x, v, w],
        &p.radius,
        &p.inv_mass,
        &p.material,
        wall_xi,
    )
}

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
                pairs.push((i, j, f.map(|c| c.f64())));
            }
        }
    }
    sum_body_contacts(&p.body, pairs.into_iter())
}
