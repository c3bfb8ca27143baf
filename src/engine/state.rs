//! Particle and bond state, one array per quantity (structure of arrays).

use super::model::Model;
use crate::real::{conv, cross, m3_inverse, m3_min_eigenvalue, Quat, Real, M3, V3};
use std::borrow::Cow;

/// Particle state.
#[derive(Clone)]
pub struct Particles<T> {
    /// Position x_n \[m\].
    pub x: Vec<V3<T>>,
    /// Velocity at the half step v_{n-1/2} [m/s].
    pub v: Vec<V3<T>>,
    /// Angular velocity at the half step [rad/s].
    pub w: Vec<V3<T>>,
    /// Force gathered by ForceParticles \[N\].
    pub force: Vec<V3<T>>,
    /// Torque gathered by ForceParticles [N m].
    pub torque: Vec<V3<T>>,
    /// External force set by the driver \[N\].
    pub f_ext: Vec<V3<T>>,
    /// External force applied this step: `f_ext` plus the loads at x_n \[N\] (zero while
    /// there are neither).
    pub f_app: Vec<V3<T>>,
    /// Radius \[m\].
    pub radius: Vec<T>,
    /// Mass \[kg\].
    pub mass: Vec<T>,
    /// 1 / mass (0 for fixed particles).
    pub inv_mass: Vec<T>,
    /// 1 / moment of inertia (solid sphere, 2/5 m r^2; 0 for fixed particles).
    pub inv_inertia: Vec<T>,
    /// Body index.
    pub body: Vec<u32>,
    /// Material index.
    pub material: Vec<u32>,
    /// Clump index, or [`NO_CLUMP`].
    pub clump: Vec<u32>,
    /// Sum of the initial bond stiffnesses per particle (the fixed-dt check before the first
    /// step; during the run the gather recomputes it from the intact bonds).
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
            f_app: vec![[T::zero(); 3]; n],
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
            clump: vec![NO_CLUMP; n],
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

/// Per-particle adjacency (CSR) of a list of pairs: offsets per particle, and per entry
/// `pair index * 2 + side` (side 0: the particle is the pair's first, 1: its second), in pair
/// order, so each particle's entries are in ascending pair index.
pub fn pair_adjacency(
    n: usize,
    pairs: impl Iterator<Item = (u32, u32)> + Clone,
) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; n + 1];
    let mut count = 0usize;
    for (i, j) in pairs.clone() {
        start[i as usize + 1] += 1;
        start[j as usize + 1] += 1;
        count += 1;
    }
    for k in 0..n {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut adj = vec![0u32; 2 * count];
    for (c, (i, j)) in pairs.enumerate() {
        adj[fill[i as usize] as usize] = 2 * c as u32;
        fill[i as usize] += 1;
        adj[fill[j as usize] as usize] = 2 * c as u32 + 1;
        fill[j as usize] += 1;
    }
    (start, adj)
}

/// Marks a particle that belongs to no clump.
pub const NO_CLUMP: u32 = u32::MAX;

/// Rigid bodies (clumps), one entry per clump. The body frame is the world frame at the start,
/// with its origin at the centre of mass.
#[derive(Clone)]
pub struct Clumps<T> {
    /// First member particle.
    pub first: Vec<u32>,
    /// Member count.
    pub count: Vec<u32>,
    /// Mass \[kg\].
    pub mass: Vec<T>,
    /// Inverse inertia tensor about the centre of mass in the body frame [1/(kg m^2)].
    pub inv_inertia: Vec<M3<T>>,
    /// Centre of mass x_n \[m\].
    pub x: Vec<V3<T>>,
    /// Velocity at the half step [m/s].
    pub v: Vec<V3<T>>,
    /// Orientation (body to world) at x_n's time.
    pub q: Vec<Quat<T>>,
    /// Angular momentum about the centre of mass at the half step (world) [kg m^2/s].
    pub l: Vec<V3<T>>,
    /// Angular velocity at the half step (world) [rad/s].
    pub w: Vec<V3<T>>,
    /// Member offsets from the centre of mass in the body frame, per particle (zero for
    /// particles outside clumps).
    pub r_body: Vec<V3<T>>,
    /// Smallest principal moment of inertia \[kg m^2\] (for the members' effective inverse
    /// mass, [`Clumps::member_inv_mass`]).
    pub i_min: Vec<f64>,
    /// The load measure at which the clump turns deformable \[N\] (infinite: never).
    pub release_force: Vec<f64>,
    /// When the clump turned deformable \[s\]; None while it is rigid. A released clump's
    /// entries stay (so indices do not move) but it no longer moves its members.
    pub released_at: Vec<Option<f64>>,
}

impl<T: Real> Clumps<T> {
    /// Builds the clumps of a model and gives their particles the clump's effective inverse
    /// mass (for contact damping and the time step): 1/M + |r|^2 / I_min, an upper bound of the
    /// inverse mass a contact at the particle feels in any direction.
    pub fn from_model(m: &Model, p: &mut Particles<T>) -> Self {
        let mut c = Clumps {
            first: vec![],
            count: vec![],
            mass: vec![],
            inv_inertia: vec![],
            x: vec![],
            v: vec![],
            q: vec![],
            l: vec![],
            w: vec![],
            r_body: vec![[T::zero(); 3]; p.len()],
            i_min: vec![],
            release_force: vec![],
            released_at: vec![],
        };
        for (k, cl) in m.clumps.iter().enumerate() {
            let range = cl.first as usize..(cl.first + cl.count) as usize;
            let ps = &m.particles[range.clone()];
            let mass: f64 = ps.iter().map(|q| q.mass).sum();
            let mut com = [0.0; 3];
            let mut mom = [0.0; 3];
            for q in ps {
                for a in 0..3 {
                    com[a] += q.mass * q.x[a] / mass;
                    mom[a] += q.mass * q.v[a];
                }
            }
            let vel = mom.map(|x| x / mass);
            let mut inertia = [[0.0; 3]; 3];
            let mut l = [0.0; 3];
            for q in ps {
                let r = [q.x[0] - com[0], q.x[1] - com[1], q.x[2] - com[2]];
                let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
                let own = 0.4 * q.mass * q.radius * q.radius;
                for a in 0..3 {
                    for b in 0..3 {
                        let delta = if a == b { 1.0 } else { 0.0 };
                        inertia[a][b] += q.mass * (r2 * delta - r[a] * r[b]) + own * delta;
                    }
                }
                let dv = [q.v[0] - vel[0], q.v[1] - vel[1], q.v[2] - vel[2]];
                let rxv = cross(r, dv);
                for a in 0..3 {
                    l[a] += q.mass * rxv[a] + own * q.w[a];
                }
            }
            let inv = m3_inverse(&inertia);
            let i_min = m3_min_eigenvalue(&inertia);
            let w = crate::real::mat_vec(&inv, l);
            for (i, q) in range.clone().zip(ps) {
                let r = [q.x[0] - com[0], q.x[1] - com[1], q.x[2] - com[2]];
                c.r_body[i] = conv(r);
                let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
                p.inv_mass[i] = T::c(Self::member_inv_mass(mass, i_min, r2));
                p.inv_inertia[i] = T::zero();
                p.clump[i] = k as u32;
            }
            c.first.push(cl.first);
            c.count.push(cl.count);
            c.mass.push(T::c(mass));
            c.inv_inertia.push(inv.map(|row| row.map(T::c)));
            c.x.push(conv(com));
            c.v.push(conv(vel));
            c.q.push([T::one(), T::zero(), T::zero(), T::zero()]);
            c.l.push(conv(l));
            c.w.push(conv(w));
            c.i_min.push(i_min);
            c.release_force
                .push(cl.release_force.unwrap_or(f64::INFINITY));
            c.released_at.push(None);
        }
        c
    }

    /// The effective inverse mass of a member at squared distance `r2` from the centre of mass
    /// of a clump of mass `mass` and smallest principal moment `i_min`: 1/M + r^2 / I_min, an
    /// upper bound of the inverse mass a contact there feels in any direction.
    pub fn member_inv_mass(mass: f64, i_min: f64, r2: f64) -> f64 {
        1.0 / mass + r2 / i_min
    }

    /// Whether clump `k` still moves as a rigid body.
    pub fn is_rigid(&self, k: usize) -> bool {
        self.released_at[k].is_none()
    }

    /// Number of clumps.
    pub fn len(&self) -> usize {
        self.first.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.first.is_empty()
    }
}

/// Mutable state of one bond.
#[derive(Clone, Copy, Debug, Default)]
pub struct BondState<T> {
    /// Elastic shear spring displacement (j relative to i) \[m\].
    pub q_e: V3<T>,
    /// Accumulated plastic shear slip q_sp \[m\] (eq 12).
    pub q_sp: T,
    /// Shear displacement at first yield q_sy \[m\].
    pub q_sy: T,
    /// Largest tensile opening so far, max(-q_n) \[m\] (the softening's damage memory).
    pub q_tmax: T,
    /// Largest strain rate while intact [1/s] (the rate effect's memory; 0 without it).
    pub rate_max: T,
    /// Status bits (`physics::bond::status`).
    pub status: u8,
}

/// Bonds: endpoints and class (fixed), state (mutable), per-bond force output, and the
/// per-particle adjacency used to gather forces without atomics.
#[derive(Clone)]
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
        let (adj_start, adj) = pair_adjacency(n_particles, m.bonds.iter().map(|b| (b.0, b.1)));
        Bonds {
            i: m.bonds.iter().map(|b| b.0).collect(),
            j: m.bonds.iter().map(|b| b.1).collect(),
            class: m.bonds.iter().map(|b| b.2).collect(),
            state: vec![BondState::default(); nb],
            out: vec![[[T::zero(); 3]; 2]; nb],
            adj_start,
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

/// Read-only view of the engine state for outputs and co-simulation partners: borrowed from
/// the CPU engine's arrays, or owned after a read-back from the GPU.
pub struct StateView<'a, T: Clone> {
    /// Positions x(t) \[m\].
    pub x: Cow<'a, [V3<T>]>,
    /// Velocities (half step) [m/s].
    pub v: Cow<'a, [V3<T>]>,
    /// Angular velocities (half step) [rad/s].
    pub w: Cow<'a, [V3<T>]>,
    /// Radii \[m\].
    pub radius: Cow<'a, [T]>,
    /// Masses \[kg\].
    pub mass: Cow<'a, [T]>,
    /// Body index per particle.
    pub body: Cow<'a, [u32]>,
    /// Last gathered force per particle \[N\].
    pub force: Cow<'a, [V3<T>]>,
    /// Bond first particles.
    pub bond_i: Cow<'a, [u32]>,
    /// Bond second particles.
    pub bond_j: Cow<'a, [u32]>,
    /// Bond states.
    pub bond_state: Cow<'a, [BondState<T>]>,
}
