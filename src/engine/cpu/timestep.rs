//! DetermineDt: the next time step from the elastic stability limit and the tensile-displacement
//! accuracy limit (DESIGN.md section 2).
//!
//! Elastic limit: dt_e = safety * min_i sqrt(m_i / K_i), K_i the sum of the particle's spring
//! stiffnesses (normal + shear of intact bonds at their tangent maximum, eq 5 at q_n = 0, and
//! the tangent stiffness of its contacts). By Gershgorin's bound the highest lattice frequency is
//! below sqrt(2 K_i / m_i), and leapfrog is stable for omega dt < 2, so safety < sqrt(2) is
//! stable; damping lowers the limit by sqrt(1 + zeta^2) - zeta, applied to each spring's share.
//! Tensile limit: dt_t = fraction * min over intact bonds of q_t / |v_rel|, v_rel the relative
//! velocity of the two particles' material points at the bond's contact point (translation and
//! spin; zero for a rigid motion of the pair).

use super::super::model::{BondMode, DtControl};
use super::super::state::{Bonds, Particles};
use super::super::{DtLimit, Engine};
use crate::physics::bond::{status, BondParams};
use crate::real::{add, cross, dot, scale, sub, Real};
use rayon::prelude::*;

/// Per-particle sum of the intact bonds' initial normal and shear stiffness.
pub fn bond_stiffness<T: Real>(p: &Particles<T>, bonds: &Bonds<T>, classes: &[BondParams<T>]) -> Vec<T> {
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            let mut k = T::zero();
            for &a in &bonds.adj[bonds.adj_start[i] as usize..bonds.adj_start[i + 1] as usize] {
                let b = (a >> 1) as usize;
                if bonds.state[b].status & status::BROKEN == 0 {
                    let c = &classes[bonds.class[b] as usize];
                    k += c.k_n0() + c.k_s;
                }
            }
            k
        })
        .collect()
}

fn damping_factor(zeta: f64) -> f64 {
    (1.0 + zeta * zeta).sqrt() - zeta
}

/// The elastic limit with the given safety factor.
pub fn elastic_limit<T: Real>(e: &Engine<T>, safety: f64) -> f64 {
    let gb = T::c(damping_factor(e.classes.iter().map(|c| c.zeta.f64()).fold(0.0, f64::max)));
    let gc = T::c(damping_factor(e.laws.iter().map(|l| l.zeta.f64()).fold(0.0, f64::max)));
    let bonds_on = e.effects.bonds != BondMode::None;
    let p = &e.p;
    let min_ratio = (0..p.len())
        .into_par_iter()
        .with_min_len(512)
        .map(|i| {
            if p.inv_mass[i] == T::zero() {
                return f64::INFINITY;
            }
            let mut k = p.k_contact[i] / (gc * gc);
            if bonds_on {
                k += p.k_bond[i] / (gb * gb);
            }
            if k == T::zero() {
                f64::INFINITY
            } else {
                (p.mass[i] / k).f64()
            }
        })
        .reduce(|| f64::INFINITY, f64::min);
    safety * min_ratio.sqrt()
}

/// The DetermineDt stage: the next dt and what limits it.
pub fn determine_dt<T: Real>(e: &Engine<T>) -> (T, DtLimit) {
    match e.dt_control {
        DtControl::Fixed(dt) => (T::c(dt), DtLimit::Fixed),
        DtControl::Adaptive {
            elastic_safety,
            tensile_fraction,
            dt_max,
        } => {
            let dt_e = elastic_limit(e, elastic_safety);
            let mut best = (dt_max, DtLimit::Maximum);
            if dt_e < best.0 {
                best = (dt_e, DtLimit::Elastic);
            }
            if e.effects.bonds == BondMode::Fracture && !e.bonds.is_empty() {
                let dt_t = tensile_limit(e, tensile_fraction);
                if dt_t < best.0 {
                    best = (dt_t, DtLimit::Tensile);
                }
            }
            (T::c(best.0), best.1)
        }
    }
}

fn tensile_limit<T: Real>(e: &Engine<T>, fraction: f64) -> f64 {
    let p = &e.p;
    let b = &e.bonds;
    let classes = &e.classes;
    // Per bond: q_t / |v_rel| with v_rel the relative velocity at the bond's contact point, which
    // is zero for any rigid motion of the pair; the smallest ratio wins (an exact min).
    let min_ratio = (0..b.len())
        .into_par_iter()
        .with_min_len(1024)
        .map(|k| {
            if b.state[k].status & status::BROKEN != 0 {
                return f64::INFINITY;
            }
            let (i, j) = (b.i[k] as usize, b.j[k] as usize);
            let d = sub(p.x[j], p.x[i]);
            let (ri, rj) = (p.radius[i], p.radius[j]);
            let share = ri / (ri + rj);
            let ci = add(p.v[i], cross(p.w[i], scale(d, share)));
            let cj = add(p.v[j], cross(p.w[j], scale(d, share - T::one())));
            let dv = sub(cj, ci);
            let v_rel = dot(dv, dv).sqrt();
            if v_rel == T::zero() {
                f64::INFINITY
            } else {
                (classes[b.class[k] as usize].q_t / v_rel).f64()
            }
        })
        .reduce(|| f64::INFINITY, f64::min);
    fraction * min_ratio
}
