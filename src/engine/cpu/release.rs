//! Rigid until loaded: a clump with a release force turns into its bonded particles at the end
//! of the first step in which the contact and load forces on it exceed that force.
//!
//! The load measure is S = 1/2 sum_i |f_i - m_i g| over the clump's particles, f_i the force
//! ForceParticles gathered (contacts, walls, surface loads and plain external forces; its bonds
//! are dormant and give none). For forces in equilibrium, the force carried across any cut of the
//! body is at most the sum of the magnitudes on either side, so at most S: S bounds the force
//! through any section of the block, whatever the particle resolution. Gravity is left out: it
//! loads a free block uniformly and stresses nothing.
//!
//! At the release the particles already stand where the rigid body put them and move with its
//! velocities (v = V + omega x r, spin omega), so nothing jumps: linear momentum is unchanged to
//! rounding and the angular momentum differs only by the clump's mid-step rotation of its inertia
//! (second order in dt). The bonds start unstressed: their rest lengths are the model's initial
//! distances, which a rigid motion keeps, and their shear springs and damage memories are zero.
//! The static stress the block carried as a rigid body is therefore missing at the release and
//! builds up within the next few elastic transit times; that transient is the method's error,
//! measured against an all-deformable run (VALIDATION.md).

use super::super::state::NO_CLUMP;
use super::Engine;
use crate::physics::bond::status;
use crate::real::{norm, scale, sub, Real};

/// The load measure S of clump `k` from the last ForceParticles (see the module docs) \[N\].
pub fn load_measure<T: Real>(e: &Engine<T>, k: usize) -> f64 {
    let c = &e.clumps;
    let first = c.first[k] as usize;
    let end = first + c.count[k] as usize;
    let p = &e.p;
    let mut s = 0.0;
    for i in first..end {
        s += norm(sub(p.force[i], scale(e.gravity, p.mass[i]))).f64();
    }
    0.5 * s
}

/// Releases every rigid clump whose load measure exceeds its release force; returns how many
/// turned deformable now.
pub fn release_loaded<T: Real>(e: &mut Engine<T>) -> usize {
    let mut released = 0;
    for k in 0..e.clumps.len() {
        if !e.clumps.is_rigid(k) || !e.clumps.release_force[k].is_finite() {
            continue;
        }
        if load_measure(e, k) > e.clumps.release_force[k] {
            e.clumps.released_at[k] = Some(e.time);
            make_deformable(e, k, true);
            released += 1;
        }
    }
    if released > 0 {
        after_release(e);
    }
    released
}

/// Gives clump `k`'s particles their own mass and inertia back and takes them out of the
/// clump; with `wake_bonds`, clears the dormant bit of the bonds between them (a restore takes
/// the bonds' status from the checkpoint instead).
pub(crate) fn make_deformable<T: Real>(e: &mut Engine<T>, k: usize, wake_bonds: bool) {
    let first = e.clumps.first[k] as usize;
    let end = first + e.clumps.count[k] as usize;
    let p = &mut e.p;
    for i in first..end {
        p.clump[i] = NO_CLUMP;
        p.inv_mass[i] = T::one() / p.mass[i];
        p.inv_inertia[i] = T::one() / (T::c(0.4) * p.mass[i] * p.radius[i] * p.radius[i]);
        if wake_bonds {
            let b = &mut e.bonds;
            for &a in &b.adj[b.adj_start[i] as usize..b.adj_start[i + 1] as usize] {
                b.state[(a >> 1) as usize].status &= !status::DORMANT;
            }
        }
    }
}

/// Makes clump `k`'s particles members again (a restore of a checkpoint taken before its
/// release into an engine that has released it): the inverse of [`make_deformable`].
pub(crate) fn make_rigid<T: Real>(e: &mut Engine<T>, k: usize) {
    let c = &e.clumps;
    let first = c.first[k] as usize;
    let end = first + c.count[k] as usize;
    let mass = c.mass[k].f64();
    for i in first..end {
        let r = c.r_body[i];
        let r2 = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).f64();
        e.p.clump[i] = k as u32;
        e.p.inv_mass[i] = T::c(super::super::state::Clumps::<T>::member_inv_mass(
            mass, c.i_min[k], r2,
        ));
        e.p.inv_inertia[i] = T::zero();
    }
}

/// What a release changes engine-wide: the pairs inside the block become contact candidates (a
/// neighbour-list rebuild), and its particles' own masses enter the contact-duration limit.
pub(crate) fn after_release<T: Real>(e: &mut Engine<T>) {
    e.topology_changed = true;
    update_hertz_time(e);
}

/// The contact-duration constant from the particles' current (own or clump) masses.
pub(crate) fn update_hertz_time<T: Real>(e: &mut Engine<T>) {
    if e.effects.contacts {
        e.hertz_time = super::super::dt::hertz_time_constant(&e.p, &e.laws, &e.wall_laws);
    }
}
