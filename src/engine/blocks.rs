//! Per-block reductions of a state: centroid, velocity, orientation, kinetic energy, failed
//! and broken bonds. Written once against [`StateView`], so both backends report the same.

use super::state::StateView;
use super::Model;
use crate::physics::bond::status;
use crate::real::Real;

/// What the reductions need from the model: each block's particles, their offsets from the
/// block's initial centre of mass, and their masses (for the best-fit orientation).
#[derive(Clone, Debug)]
pub struct BlockFrame {
    /// Per block: particle indices.
    pub particles: Vec<Vec<usize>>,
    /// Per block: initial offsets from the initial centre of mass \[m\].
    pub offsets: Vec<Vec<[f64; 3]>>,
    /// Per block: particle masses \[kg\].
    pub masses: Vec<Vec<f64>>,
}

impl BlockFrame {
    /// The frame of every block (body index) of a model; `n_blocks` at least one more than the
    /// largest body index.
    pub fn new(model: &Model, n_blocks: usize) -> Self {
        let nb = model
            .particles
            .iter()
            .map(|p| p.body as usize + 1)
            .max()
            .unwrap_or(0)
            .max(n_blocks);
        let mut f = BlockFrame {
            particles: vec![vec![]; nb],
            offsets: vec![vec![]; nb],
            masses: vec![vec![]; nb],
        };
        for (i, p) in model.particles.iter().enumerate() {
            let b = p.body as usize;
            f.particles[b].push(i);
            f.offsets[b].push(p.x);
            f.masses[b].push(p.mass);
        }
        for (xs, ms) in f.offsets.iter_mut().zip(&f.masses) {
            let c = centre_of_mass(xs, ms);
            for x in xs.iter_mut() {
                for k in 0..3 {
                    x[k] -= c[k];
                }
            }
        }
        f
    }

    /// Number of blocks.
    pub fn len(&self) -> usize {
        self.particles.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.particles.is_empty()
    }
}

fn centre_of_mass(x: &[[f64; 3]], m: &[f64]) -> [f64; 3] {
    let total: f64 = m.iter().sum();
    let mut c = [0.0; 3];
    for (xi, mi) in x.iter().zip(m) {
        for k in 0..3 {
            c[k] += mi * xi[k] / total;
        }
    }
    c
}

/// One block's state.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BlockState {
    /// Centre of mass \[m\].
    pub centroid: [f64; 3],
    /// Velocity of the centre of mass (half-step velocities) [m/s].
    pub velocity: [f64; 3],
    /// Rotation from the initial orientation, unit quaternion (w, x, y, z), mass-weighted best
    /// fit of its particles.
    pub orientation: [f64; 4],
    /// Kinetic energy, translation and particle spin (half-step velocities) \[J\].
    pub kinetic: f64,
    /// Failed bonds (broken ones included), counted at the bond's first particle's block.
    pub failed: u32,
    /// Broken bonds.
    pub broken: u32,
    /// The contact force the block takes from other blocks \[N\] (walls not included: see
    /// the wall forces).
    pub contact_force: [f64; 3],
}

/// Per-block reductions of a state.
pub fn reduce<T: Real>(s: &StateView<'_, T>, frame: &BlockFrame) -> Vec<BlockState> {
    let mut out = vec![BlockState::default(); frame.len()];
    for (b, idx) in frame.particles.iter().enumerate() {
        if idx.is_empty() {
            continue;
        }
        let o = &mut out[b];
        let mut m = 0.0;
        for &i in idx {
            let mi = s.mass[i].f64();
            let r = s.radius[i].f64();
            m += mi;
            let (mut v2, mut w2) = (0.0, 0.0);
            for k in 0..3 {
                o.centroid[k] += mi * s.x[i][k].f64();
                o.velocity[k] += mi * s.v[i][k].f64();
                v2 += s.v[i][k].f64().powi(2);
                w2 += s.w[i][k].f64().powi(2);
            }
            o.kinetic += 0.5 * mi * v2 + 0.5 * 0.4 * mi * r * r * w2;
        }
        o.centroid = o.centroid.map(|c| c / m);
        o.velocity = o.velocity.map(|c| c / m);
        let now: Vec<[f64; 3]> = idx
            .iter()
            .map(|&i| [0, 1, 2].map(|k| s.x[i][k].f64() - o.centroid[k]))
            .collect();
        o.orientation =
            crate::geometry::fit::best_rotation(&frame.offsets[b], &now, &frame.masses[b]);
    }
    for (k, st) in s.bond_state.iter().enumerate() {
        let b = s.body[s.bond_i[k] as usize] as usize;
        if b < out.len() {
            out[b].failed += (st.status & status::FAILED != 0) as u32;
            out[b].broken += (st.status & status::BROKEN != 0) as u32;
        }
    }
    out
}

/// Per particle: whether any of its bonds has failed, and how many of its bonds are broken.
pub fn particle_damage<T: Real>(s: &StateView<'_, T>) -> (Vec<u8>, Vec<u32>) {
    let n = s.x.len();
    let (mut failed, mut broken) = (vec![0u8; n], vec![0u32; n]);
    for (k, st) in s.bond_state.iter().enumerate() {
        for end in [s.bond_i[k] as usize, s.bond_j[k] as usize] {
            if st.status & status::FAILED != 0 {
                failed[end] = 1;
            }
            if st.status & status::BROKEN != 0 {
                broken[end] += 1;
            }
        }
    }
    (failed, broken)
}

/// Linear momentum and angular momentum about the origin of loose or bonded particles (spin
/// included, solid spheres); rigid clumps need their own (see the CPU engine).
pub fn momentum<T: Real>(s: &StateView<'_, T>) -> ([f64; 3], [f64; 3]) {
    let (mut p, mut l) = ([0.0; 3], [0.0; 3]);
    for i in 0..s.x.len() {
        let m = s.mass[i].f64();
        let x = s.x[i].map(|c| c.f64());
        let mv = s.v[i].map(|c| m * c.f64());
        let spin = 0.4 * m * s.radius[i].f64().powi(2);
        let xv = crate::real::cross(x, mv);
        for k in 0..3 {
            p[k] += mv[k];
            l[k] += xv[k] + spin * s.w[i][k].f64();
        }
    }
    (p, l)
}
