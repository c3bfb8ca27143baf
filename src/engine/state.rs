//! Particle and bond state, one array per quantity (structure of arrays).

use super::model::Model;
use crate::real::{conv, Real, V3};

/// Particle state.
pub struct Particles<T> {
    /// Position x_n [m].
    pub x: Vec<V3<T>>,
    /// Velocity at the half step v_{n-1/2} [m/s].
    pub v: Vec<V3<T>>,
    /// Angular velocity at the half step [rad/s].
    pub w: Vec<V3<T>>,
    /// Force gathered by ForceParticles [N].
    pub force: Vec<V3<T>>,
    /// Torque gathered by ForceParticles [N m].
    pub torque: Vec<V3<T>>,
    /// External force set by the driver [N].
    pub f_ext: Vec<V3<T>>,
    /// Radius [m].
    pub radius: Vec<T>,
    /// Mass [kg].
    pub mass: Vec<T>,
    /// 1 / mass (0 for fixed particles).
    pub inv_mass: Vec<T>,
    /// 1 / moment of inertia (solid sphere, 2/5 m r^2; 0 for fixed particles).
    pub inv_inertia: Vec<T>,
    /// Body index.
    pub body: Vec<u32>,
    /// Material index.
    pub material: Vec<u32>,
    /// Sum of intact bond stiffnesses per particle (for DetermineDt).
    pub k_bond: Vec<T>,
    /// Sum of contact tangent stiffnesses per particle this step (for DetermineDt).
    pub k_contact: Vec<T>,
}

impl<T: Real> Particles<T> {
    /// From a model's initial particles.
    pub fn from_model(m: &Model) -> Self {
        let ps = &m.particles;
        let n = ps.len();
        Particles {
            x: ps.iter().map(|p| conv(p.x)).collect(),
            v: ps.iter().map(|p| conv(p.v)).collect(),
            w: ps.iter().map(|p| conv(p.w)).collect(),
            force: vec![[T::zero(); 3]; n],
            torque: vec![[T::zero(); 3]; n],
            f_ext: vec![[T::zero(); 3]; n],
            radius: ps.iter().map(|p| T::c(p.radius)).collect(),
            mass: ps.iter().map(|p| T::c(p.mass)).collect(),
            inv_mass: ps
                .iter()
                .map(|p| {
                    if p.fixed {
                        T::zero()
                    } else {
                        T::c(1.0 / p.mass)
                    }
                })
                .collect(),
            inv_inertia: ps
                .iter()
                .map(|p| {
                    if p.fixed {
                        T::zero()
                    } else {
                        T::c(1.0 / (0.4 * p.mass * p.radius * p.radius))
                    }
                })
                .collect(),
            body: ps.iter().map(|p| p.body).collect(),
            material: ps.iter().map(|p| p.material).collect(),
            k_bond: vec![T::zero(); n],
            k_contact: vec![T::zero(); n],
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
}

/// Mutable state of one bond.
#[derive(Clone, Copy, Debug, Default)]
pub struct BondState<T> {
    /// Elastic shear spring displacement (j relative to i) [m].
    pub q_e: V3<T>,
    /// Accumulated plastic shear slip q_sp [m] (eq 12).
    pub q_sp: T,
    /// Shear displacement at first yield q_sy [m].
    pub q_sy: T,
    /// Status bits (`physics::bond::status`).
    pub status: u8,
}

/// Bonds: endpoints and class (fixed), state (mutable), per-bond force output, and the
/// per-particle adjacency used to gather forces without atomics.
pub struct Bonds<T> {
    /// First particle.
    pub i: Vec<u32>,
    /// Second particle.
    pub j: Vec<u32>,
    /// Parameter class.
    pub class: Vec<u32>,
    /// State.
    pub state: Vec<BondState<T>>,
    /// Output of ForceParticles per bond: [force on i, (n x force) dist / (r_i + r_j)]; the
    /// torque on either end is its radius times the second vector.
    pub out: Vec<[V3<T>; 2]>,
    /// CSR offsets into `adj` per particle.
    pub adj_start: Vec<u32>,
    /// Bond index * 2 + side (0: the particle is i, 1: it is j), ascending per particle.
    pub adj: Vec<u32>,
}

impl<T: Real> Bonds<T> {
    /// From a model's bonds.
    pub fn from_model(m: &Model, n_particles: usize) -> Self {
        let nb = m.bonds.len();
        let mut deg = vec![0u32; n_particles + 1];
        for &(i, j, _) in &m.bonds {
            deg[i as usize + 1] += 1;
            deg[j as usize + 1] += 1;
        }
        for k in 0..n_particles {
            deg[k + 1] += deg[k];
        }
        let mut fill = deg.clone();
        let mut adj = vec![0u32; 2 * nb];
        for (b, &(i, j, _)) in m.bonds.iter().enumerate() {
            adj[fill[i as usize] as usize] = 2 * b as u32;
            fill[i as usize] += 1;
            adj[fill[j as usize] as usize] = 2 * b as u32 + 1;
            fill[j as usize] += 1;
        }
        Bonds {
            i: m.bonds.iter().map(|b| b.0).collect(),
            j: m.bonds.iter().map(|b| b.1).collect(),
            class: m.bonds.iter().map(|b| b.2).collect(),
            state: vec![BondState::default(); nb],
            out: vec![[[T::zero(); 3]; 2]; nb],
            adj_start: deg,
            adj,
        }
    }

    /// Number of bonds.
    pub fn len(&self) -> usize {
        self.i.len()
    }

    /// Whether there are no bonds.
    pub fn is_empty(&self) -> bool {
        self.i.is_empty()
    }
}

/// Read-only view of the engine state for outputs and co-simulation partners.
pub struct StateView<'a, T> {
    /// Positions [m].
    pub x: &'a [V3<T>],
    /// Velocities (half step) [m/s].
    pub v: &'a [V3<T>],
    /// Angular velocities [rad/s].
    pub w: &'a [V3<T>],
    /// Radii [m].
    pub radius: &'a [T],
    /// Masses [kg].
    pub mass: &'a [T],
    /// Body index per particle.
    pub body: &'a [u32],
    /// Last gathered force per particle [N].
    pub force: &'a [V3<T>],
    /// Bond first particles.
    pub bond_i: &'a [u32],
    /// Bond second particles.
    pub bond_j: &'a [u32],
    /// Bond states.
    pub bond_state: &'a [BondState<T>],
}
