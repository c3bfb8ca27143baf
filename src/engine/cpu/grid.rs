//! UpdateGrid: a hashed cell grid with counting sort, turned into a Verlet list of candidate
//! contact pairs (within the sum of radii plus a skin, excluding intact bonds). The list is
//! rebuilt only when a particle has moved more than half the skin since the last build or a bond
//! broke; with concrete's micrometre steps that is rare. Tangential contact history lives in the
//! list and is carried over from one build to the next for pairs that persist.

use super::super::state::{pair_adjacency, Bonds, Particles, NO_CLUMP};
use crate::physics::bond::status;
use crate::real::{Real, V3};
use rayon::prelude::*;

/// Candidate contact pairs with their history and per-step outputs.
#[derive(Clone)]
pub struct NeighbourList<T> {
    /// Skin as a fraction of the largest diameter.
    pub skin_factor: f64,
    /// Skin \[m\] of the current build.
    pub skin: T,
    /// Candidate pairs (i < j), sorted.
    pub pairs: Vec<(u32, u32)>,
    /// Tangential spring per pair.
    pub xi: Vec<V3<T>>,
    /// Output per pair: [force on i, (n x force) scaled like bonds' output].
    pub out: Vec<[V3<T>; 2]>,
    /// Tangent stiffness per pair this step (0 when not touching).
    pub k: Vec<T>,
    /// CSR offsets per particle into `adj`.
    pub adj_start: Vec<u32>,
    /// Pair index * 2 + side.
    pub adj: Vec<u32>,
    /// Positions at the last build.
    pub x_ref: Vec<V3<T>>,
    /// Largest squared displacement since the last build (set by MoveParticles).
    pub max_disp2: T,
    built: bool,
}

impl<T: Real> NeighbourList<T> {
    /// An empty list.
    pub fn new(skin_factor: f64) -> Self {
        NeighbourList {
            skin_factor,
            skin: T::zero(),
            pairs: Vec::new(),
            xi: Vec::new(),
            out: Vec::new(),
            k: Vec::new(),
            adj_start: Vec::new(),
            adj: Vec::new(),
            x_ref: Vec::new(),
            max_disp2: T::zero(),
            built: false,
        }
    }

    /// Whether a list has been built.
    pub fn is_built(&self) -> bool {
        self.built
    }

    /// Puts back a list saved in a checkpoint; outputs and adjacency are recomputed from the
    /// pairs (they are per-step scratch).
    #[allow(clippy::too_many_arguments)]
    pub fn restore(
        &mut self,
        pairs: Vec<(u32, u32)>,
        xi: Vec<V3<T>>,
        x_ref: Vec<V3<T>>,
        skin: T,
        max_disp2: T,
        built: bool,
        n: usize,
    ) {
        let (adj_start, adj) = pair_adjacency(n, pairs.iter().copied());
        self.out = vec![[[T::zero(); 3]; 2]; pairs.len()];
        self.k = vec![T::zero(); pairs.len()];
        self.pairs = pairs;
        self.xi = xi;
        self.x_ref = x_ref;
        self.skin = skin;
        self.max_disp2 = max_disp2;
        self.adj_start = if built { adj_start } else { Vec::new() };
        self.adj = adj;
        self.built = built;
    }

    /// Rebuilds the candidate list, carrying tangential history over.
    pub fn rebuild(&mut self, p: &Particles<T>, bonds: &Bonds<T>) {
        let n = p.len();
        let r_max = p.radius.iter().fold(T::zero(), |a, &b| a.max(b));
        self.skin = T::c(self.skin_factor) * T::c(2.0) * r_max;
        let cell = T::c(2.0) * r_max + self.skin;
        let inv_cell = T::one() / cell;
        // Hashed cell of each particle; table of 2n buckets, counting sort by bucket.
        let coords: Vec<[i64; 3]> =
            p.x.par_iter()
                .map(|x| {
                    [
                        (x[0] * inv_cell).floor().to_i64().unwrap_or(0),
                        (x[1] * inv_cell).floor().to_i64().unwrap_or(0),
                        (x[2] * inv_cell).floor().to_i64().unwrap_or(0),
                    ]
                })
                .collect();
        let n_buckets = (2 * n).max(1);
        let bucket = |c: [i64; 3]| -> usize {
            let h = (c[0].wrapping_mul(73_856_093))
                ^ (c[1].wrapping_mul(19_349_663))
                ^ (c[2].wrapping_mul(83_492_791));
            (h.rem_euclid(n_buckets as i64)) as usize
        };
        let mut start = vec![0u32; n_buckets + 1];
        for c in &coords {
            start[bucket(*c) + 1] += 1;
        }
        for b in 0..n_buckets {
            start[b + 1] += start[b];
        }
        let mut fill = start.clone();
        let mut sorted = vec![0u32; n];
        for (i, c) in coords.iter().enumerate() {
            let b = bucket(*c);
            sorted[fill[b] as usize] = i as u32;
            fill[b] += 1;
        }
        let skin = self.skin;
        // Candidates per particle i: j > i in the 27 neighbouring cells, not bonded, both not fixed.
        let per_particle: Vec<Vec<u32>> = (0..n)
            .into_par_iter()
            .map(|i| {
                let ci = coords[i];
                let xi = p.x[i];
                let mut bonded: [u32; 32] = [u32::MAX; 32];
                let mut nb = 0;
                let (s, e) = (bonds.adj_start[i] as usize, bonds.adj_start[i + 1] as usize);
                let mut bonded_vec = Vec::new();
                for &a in &bonds.adj[s..e] {
                    let b = (a >> 1) as usize;
                    if bonds.state[b].status & status::BROKEN != 0 {
                        continue;
                    }
                    let other = if a & 1 == 0 { bonds.j[b] } else { bonds.i[b] };
                    if nb < 32 {
                        bonded[nb] = other;
                        nb += 1;
                    } else {
                        bonded_vec.push(other);
                    }
                }
                let mut out = Vec::new();
                for dz in -1..=1 {
                    for dy in -1..=1 {
                        for dx in -1..=1 {
                            let c = [ci[0] + dx, ci[1] + dy, ci[2] + dz];
                            let b = bucket(c);
                            for &j in &sorted[start[b] as usize..start[b + 1] as usize] {
                                let ju = j as usize;
                                // The bucket may hold other cells (hash collisions): keep only cell c.
                                if ju <= i || coords[ju] != c {
                                    continue;
                                }
                                if p.inv_mass[i] == T::zero() && p.inv_mass[ju] == T::zero() {
                                    continue;
                                }
                                // Members of one rigid body do not interact.
                                if p.clump[i] != NO_CLUMP && p.clump[i] == p.clump[ju] {
                                    continue;
                                }
                                let d =
                                    [p.x[ju][0] - xi[0], p.x[ju][1] - xi[1], p.x[ju][2] - xi[2]];
                                let reach = p.radius[i] + p.radius[ju] + skin;
                                if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] >= reach * reach {
                                    continue;
                                }
                                if bonded[..nb].contains(&j) || bonded_vec.contains(&j) {
                                    continue;
                                }
                                out.push(j);
                            }
                        }
                    }
                }
                out.sort_unstable();
                out
            })
            .collect();
        let mut pairs = Vec::with_capacity(per_particle.iter().map(|v| v.len()).sum());
        for (i, js) in per_particle.iter().enumerate() {
            pairs.extend(js.iter().map(|&j| (i as u32, j)));
        }
        // Carry history over: both lists are sorted by (i, j).
        let mut xi = vec![[T::zero(); 3]; pairs.len()];
        let mut k = 0;
        for (new_idx, pr) in pairs.iter().enumerate() {
            while k < self.pairs.len() && self.pairs[k] < *pr {
                k += 1;
            }
            if k < self.pairs.len() && self.pairs[k] == *pr {
                xi[new_idx] = self.xi[k];
            }
        }
        // Per-particle adjacency for the gather.
        let (adj_start, adj) = pair_adjacency(n, pairs.iter().copied());
        self.out = vec![[[T::zero(); 3]; 2]; pairs.len()];
        self.k = vec![T::zero(); pairs.len()];
        self.pairs = pairs;
        self.xi = xi;
        self.adj_start = adj_start;
        self.adj = adj;
        self.x_ref = p.x.clone();
        self.max_disp2 = T::zero();
        self.built = true;
    }
}

/// Whether the list must be rebuilt before this step: when a bond broke, or when a particle has
/// moved a quarter of the skin since the last build. A quarter (not the usual half) keeps every
/// pair now within r_i + r_j + skin/2 in the list, so that "a contact is near" (a pair within
/// half a skin, see `forces::ForceReport::contact_possible`) depends on the positions only and
/// the GPU backend, which searches its grid every step, decides it the same way.
pub fn needs_rebuild<T: Real>(g: &NeighbourList<T>, topology_changed: bool) -> bool {
    if !g.built || topology_changed {
        return true;
    }
    let quarter = g.skin * T::c(0.25);
    g.max_disp2 > quarter * quarter
}
