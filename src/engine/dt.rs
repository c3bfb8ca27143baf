//! The time-step constants of a model that both backends prepare once: the per-particle bond
//! stiffness of the elastic limit, the damping factor, and the Hertz contact-duration constant
//! (the limits themselves are described in `cpu::timestep`, which applies them per step on the
//! CPU; the GPU's kernels apply the same).

use super::state::{Bonds, Particles};
use crate::physics::bond::{status, BondParams};
use crate::physics::contact::{contact_radius, ContactLaw};
use crate::real::Real;
use rayon::prelude::*;

/// Per-particle sum of the intact bonds' initial normal and shear stiffness.
pub fn bond_stiffness<T: Real>(
    p: &Particles<T>,
    bonds: &Bonds<T>,
    classes: &[BondParams<T>],
) -> Vec<T> {
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            let mut k = T::zero();
            for &a in &bonds.adj[bonds.adj_start[i] as usize..bonds.adj_start[i + 1] as usize] {
                let b = (a >> 1) as usize;
                if bonds.state[b].status & status::INACTIVE == 0 {
                    let c = &classes[bonds.class[b] as usize];
                    k += c.k_n0() + c.k_s;
                }
            }
            k
        })
        .collect()
}

/// The factor sqrt(1 + zeta^2) - zeta by which a dash-pot of damping ratio zeta lowers the
/// leapfrog stability limit of its spring.
pub fn damping_factor(zeta: f64) -> f64 {
    (1.0 + zeta * zeta).sqrt() - zeta
}

/// The constant C of t_c = C v^(-1/5) (see the module docs), from the lightest effective mass,
/// the smallest radius and the stiffest contact law: the pair laws with R* of two of the smallest
/// particles, the wall laws with R* of one against a plane when they are area-scaled (an
/// unscaled wall keeps the pair's R*, as before, which is conservative). The eq 1 radius is the
/// area-scaled one ([`contact_radius`]) where a law asks for it.
pub fn hertz_time_constant<T: Real>(
    p: &Particles<T>,
    pair_laws: &[ContactLaw<T>],
    wall_laws: &[ContactLaw<T>],
) -> f64 {
    let mut m_min = f64::INFINITY;
    let mut r_min = f64::INFINITY;
    for i in 0..p.len() {
        if p.inv_mass[i] != T::zero() {
            m_min = m_min.min(1.0 / p.inv_mass[i].f64());
            r_min = r_min.min(p.radius[i].f64());
        }
    }
    if !m_min.is_finite() {
        return f64::INFINITY;
    }
    let m_s = 0.5 * m_min;
    let c = |l: &ContactLaw<T>, wall: bool| {
        let e_star = l.e.f64() / (2.0 * (1.0 - l.nu.f64() * l.nu.f64()));
        let r_ref = l.r_ref.f64();
        let r_s = if wall && r_ref > 0.0 {
            r_min
        } else {
            0.5 * r_min
        };
        let r_s = contact_radius(r_s, r_ref);
        if e_star == 0.0 {
            f64::INFINITY
        } else {
            2.868 * (m_s * m_s / (r_s * e_star * e_star)).powf(0.2)
        }
    };
    pair_laws
        .iter()
        .map(|l| c(l, false))
        .chain(wall_laws.iter().map(|l| c(l, true)))
        .fold(f64::INFINITY, f64::min)
}
