//! Random dense packing of polydisperse spheres inside a shape, deterministic from a seed.
//!
//! Algorithm (a growth-and-relaxation packing in the spirit of Lubachevsky-Stillinger, with
//! overlap removal by displacements instead of event-driven dynamics):
//! 1. radii drawn uniformly between r_min and `size_ratio` r_min, then scaled together so that
//!    the spheres' volume is `SOLID_FRACTION` of the shape's (the centres stay inside the shape,
//!    so the spheres of the surface layer stick out of it, as in the FCC fill);
//! 2. centres drawn uniformly inside the shape (rejection from the bounding box);
//! 3. `ITERATIONS` Jacobi sweeps: each overlapping pair is pushed apart along its line of
//!    centres by half its overlap each; a move that would leave the shape is halved (up to three
//!    times) or dropped. Over the first half the radii grow from `START_SCALE` of their size to
//!    their full size, which lets the packing rearrange before it jams. A move into the surface
//!    slides along it (its part along an estimated outward normal removed);
//! 4. the few particles still jammed (overlap above `DROP_OVERLAP`, at corners and edges) are
//!    removed, the smaller of each pair.
//!
//! The random numbers are SplitMix64 from the seed, the sweeps run per particle in a fixed
//! order, so a seed gives the same packing on every machine and thread count.

use super::laguerre::laguerre_faces;
use super::lattice::{pairs_within, BodyGeometry};
use crate::real::{add, dot, norm, scale, sub};
use rayon::prelude::*;

/// Volume of the spheres as a fraction of the shape's volume. A random close packing of equal
/// spheres holds 0.64; with the surface layer sticking out and polydispersity this relaxes to
/// small overlaps (below 1 % of a radius) in a few hundred sweeps.
pub const SOLID_FRACTION: f64 = 0.60;
/// Overlap (in radii of the smaller particle) above which a jammed particle is removed at the
/// end.
pub const DROP_OVERLAP: f64 = 0.05;
/// Relaxation sweeps.
pub const ITERATIONS: usize = 400;
/// Radius scale at the first sweep.
pub const START_SCALE: f64 = 0.8;

/// SplitMix64 (Steele, Lea and Flood 2014): a small, fast generator with good statistics,
/// enough for placing particles and drawing strengths.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// A random packing: centres and radii.
#[derive(Clone, Debug)]
pub struct RandomPacking {
    /// Centres \[m\].
    pub positions: Vec<[f64; 3]>,
    /// Radii \[m\].
    pub radii: Vec<f64>,
    /// Largest remaining overlap as a fraction of the smaller radius.
    pub max_overlap: f64,
}

/// The particle count of a random packing whose mean diameter is `d` in a shape of `volume`,
/// radii uniform in [r, `size_ratio` r] (so that counts match the FCC fill's rule of thumb).
pub fn count_for_diameter(volume: f64, d: f64, size_ratio: f64) -> usize {
    let mean_r = 0.5 * d;
    let r_min = 2.0 * mean_r / (1.0 + size_ratio);
    let e_r3 = mean_cube(r_min, size_ratio * r_min);
    ((SOLID_FRACTION * volume / (4.0 / 3.0 * std::f64::consts::PI * e_r3)).round() as usize).max(1)
}

/// E[r^3] for r uniform in [a, b].
fn mean_cube(a: f64, b: f64) -> f64 {
    if b > a {
        (b.powi(4) - a.powi(4)) / (4.0 * (b - a))
    } else {
        a * a * a
    }
}

/// The outward normal of the shape near `p`, estimated as the mean direction of those of 14
/// probes at distance `h` (the 6 axes and the 8 cube diagonals) that fall outside; zero if none.
fn outward_normal(inside: &dyn Fn([f64; 3]) -> bool, p: [f64; 3], h: f64) -> [f64; 3] {
    let c = 1.0 / 3f64.sqrt();
    let mut dirs = vec![
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
    ];
    for sx in [-c, c] {
        for sy in [-c, c] {
            for sz in [-c, c] {
                dirs.push([sx, sy, sz]);
            }
        }
    }
    let mut n = [0.0; 3];
    for u in dirs {
        if !inside([p[0] + h * u[0], p[1] + h * u[1], p[2] + h * u[2]]) {
            n = [n[0] + u[0], n[1] + u[1], n[2] + u[2]];
        }
    }
    let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if l > 0.0 {
        [n[0] / l, n[1] / l, n[2] / l]
    } else {
        n
    }
}

/// Packs `n` spheres (radii ratio `size_ratio` >= 1) into the shape `inside` within `lo`..`hi`
/// of volume `volume`, from `seed`.
pub fn random_packing(
    inside: &dyn Fn([f64; 3]) -> bool,
    lo: [f64; 3],
    hi: [f64; 3],
    volume: f64,
    n: usize,
    size_ratio: f64,
    seed: u64,
) -> RandomPacking {
    let mut rng = SplitMix64::new(seed ^ 0x005E_ED0F_9ACC_1E55);
    let mut radii: Vec<f64> = (0..n)
        .map(|_| 1.0 + (size_ratio - 1.0) * rng.uniform())
        .collect();
    let v: f64 = radii.iter().map(|r| r * r * r).sum::<f64>() * 4.0 / 3.0 * std::f64::consts::PI;
    let size_scale = (SOLID_FRACTION * volume / v).cbrt();
    for r in &mut radii {
        *r *= size_scale;
    }
    let mut x: Vec<[f64; 3]> = Vec::with_capacity(n);
    let mut tries = 0u64;
    while x.len() < n {
        let p = [
            lo[0] + (hi[0] - lo[0]) * rng.uniform(),
            lo[1] + (hi[1] - lo[1]) * rng.uniform(),
            lo[2] + (hi[2] - lo[2]) * rng.uniform(),
        ];
        tries += 1;
        if inside(p) {
            x.push(p);
        }
        assert!(
            tries < 1000 * n as u64 + 1_000_000,
            "the shape holds no points"
        );
    }
    let r_max = radii.iter().fold(0.0, |a: f64, &b| a.max(b));
    // Particles whose last move was cut short by the surface.
    let mut blocked = vec![false; n];
    for it in 0..ITERATIONS {
        let grow =
            (START_SCALE + (1.0 - START_SCALE) * it as f64 / (0.5 * ITERATIONS as f64)).min(1.0);
        let pairs = pairs_within(&x, 2.0 * r_max * grow);
        let mut near: Vec<Vec<u32>> = vec![Vec::new(); n];
        for &(i, j) in &pairs {
            near[i as usize].push(j);
            near[j as usize].push(i);
        }
        let moves: Vec<([f64; 3], f64)> = (0..n)
            .into_par_iter()
            .map(|i| {
                let mut d = [0.0; 3];
                let mut worst = 0.0f64;
                for &j in &near[i] {
                    let j = j as usize;
                    let e = sub(x[i], x[j]);
                    let dist = norm(e);
                    let o = grow * (radii[i] + radii[j]) - dist;
                    if o > 0.0 && dist > 0.0 {
                        // A partner held at the surface cannot give way: take all of it.
                        let share = if blocked[j] && !blocked[i] { 1.0 } else { 0.5 };
                        let s = share * o / dist;
                        d = add(d, scale(e, s));
                        worst = worst.max(o / (grow * radii[i].min(radii[j])));
                    }
                }
                (d, worst)
            })
            .collect();
        let worst = moves.iter().map(|m| m.1).fold(0.0, f64::max);
        for (i, (p, (d, _))) in x.iter_mut().zip(&moves).enumerate() {
            blocked[i] = false;
            if d.iter().all(|c| *c == 0.0) {
                continue;
            }
            let step = |p: [f64; 3], d: [f64; 3], f: f64| add(p, scale(d, f));
            if inside(step(*p, *d, 1.0)) {
                *p = step(*p, *d, 1.0);
                continue;
            }
            // At the surface: slide along it (the move less its part along the outward normal,
            // estimated from which of 14 probes one radius away fall outside), else a shorter
            // move, else stay.
            blocked[i] = true;
            let n_out = outward_normal(inside, *p, radii[i]);
            let dn = dot(*d, n_out);
            let slide = if dn > 0.0 { step(*d, n_out, -dn) } else { *d };
            for q in [
                step(*p, slide, 1.0),
                step(*p, slide, 0.5),
                step(*p, *d, 0.5),
                step(*p, *d, 0.25),
            ] {
                if inside(q) {
                    *p = q;
                    break;
                }
            }
        }
        if grow >= 1.0 && worst < 1e-3 {
            break;
        }
    }
    // A few particles stay jammed where surfaces meet (corners, edges): the smaller of a pair
    // that still overlaps by more than `DROP_OVERLAP` of its radius is removed.
    let mut keep = vec![true; n];
    for (i, j) in pairs_within(&x, 2.0 * r_max) {
        let (i, j) = (i as usize, j as usize);
        let dist = norm(sub(x[i], x[j]));
        let r_small = radii[i].min(radii[j]);
        if keep[i] && keep[j] && radii[i] + radii[j] - dist > DROP_OVERLAP * r_small {
            keep[if radii[i] < radii[j] { i } else { j }] = false;
        }
    }
    let mut max_overlap = 0.0;
    for (i, j) in pairs_within(&x, 2.0 * r_max) {
        let (i, j) = (i as usize, j as usize);
        if keep[i] && keep[j] {
            let dist = norm(sub(x[i], x[j]));
            max_overlap = f64::max(
                max_overlap,
                (radii[i] + radii[j] - dist) / radii[i].min(radii[j]),
            );
        }
    }
    // Memory order as the FCC fill's: by z, then y, then x.
    let mut order: Vec<usize> = (0..n).filter(|&i| keep[i]).collect();
    order.sort_by(|&a, &b| {
        (x[a][2], x[a][1], x[a][0])
            .partial_cmp(&(x[b][2], x[b][1], x[b][0]))
            .expect("finite")
    });
    RandomPacking {
        positions: order.iter().map(|&i| x[i]).collect(),
        radii: order.iter().map(|&i| radii[i]).collect(),
        max_overlap,
    }
}

/// Half-width of the cube that bounds each Laguerre cell, in radii (see `laguerre`): interior
/// cells of the packing end well within it; surface cells end there.
pub const CELL_BOUND: f64 = 1.5;
/// Largest centre distance of a bond, in sums of radii: Laguerre neighbours farther apart (across
/// a pore or a concave part of the surface) are not bonded.
pub const BOND_REACH: f64 = 1.5;

/// What a random packing is made from (the scene's `resolution` keys).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RandomSpec {
    /// Largest over smallest radius (>= 1).
    pub size_ratio: f64,
    /// Seed.
    pub seed: u64,
    /// Bonds also join particles closer than this many sums of radii (1: the Laguerre
    /// neighbours alone; see `Material::bond_interaction_range`).
    pub interaction_range: f64,
}

/// How a body is filled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fill {
    /// The FCC lattice.
    Fcc,
    /// A random packing.
    Random(RandomSpec),
}

impl BodyGeometry {
    /// Fills the shape: an FCC lattice at spacing `d` (or the spacing for about `target`
    /// particles), or a random packing of mean diameter `d` (or exactly `target` particles, less
    /// the few removed where surfaces meet).
    pub fn fill_with(
        inside: &dyn Fn([f64; 3]) -> bool,
        lo: [f64; 3],
        hi: [f64; 3],
        d: Option<f64>,
        target: usize,
        shape_volume: f64,
        fill: Fill,
    ) -> Self {
        match fill {
            Fill::Fcc => {
                let d = d.unwrap_or_else(|| {
                    super::lattice::spacing_for_count(inside, lo, hi, shape_volume, target)
                });
                BodyGeometry::fill(inside, lo, hi, d, shape_volume)
            }
            Fill::Random(spec) => {
                let n = d.map_or(target, |d| {
                    count_for_diameter(shape_volume, d, spec.size_ratio)
                });
                BodyGeometry::random(inside, lo, hi, n, shape_volume, spec)
            }
        }
    }

    /// A random packing of the shape with `n` particles, bonded to its Laguerre neighbours
    /// (within [`BOND_REACH`]) with the faces' areas as bond areas, and, for an interaction
    /// range gamma > 1, to every other particle closer than gamma (r_i + r_j), with the area
    /// rho pi min(r_i, r_j)^2: rho is the Laguerre bonds' sum of areas over their sum of
    /// pi min(r)^2, so that such a bond is as strong as a Laguerre bond of its size on average.
    pub fn random(
        inside: &dyn Fn([f64; 3]) -> bool,
        lo: [f64; 3],
        hi: [f64; 3],
        n: usize,
        shape_volume: f64,
        spec: RandomSpec,
    ) -> Self {
        let p = random_packing(inside, lo, hi, shape_volume, n, spec.size_ratio, spec.seed);
        let faces = laguerre_faces(&p.positions, &p.radii, CELL_BOUND);
        let (mut bonds, mut areas) = (Vec::new(), Vec::new());
        for (i, j, a) in faces {
            let (xi, xj) = (p.positions[i as usize], p.positions[j as usize]);
            let d = norm(sub(xi, xj));
            if a > 0.0 && d < BOND_REACH * (p.radii[i as usize] + p.radii[j as usize]) {
                bonds.push((i, j));
                areas.push(a);
            }
        }
        if spec.interaction_range > 1.0 {
            add_range_bonds(&p, spec.interaction_range, &mut bonds, &mut areas);
        }
        let mean_d = 2.0 * p.radii.iter().sum::<f64>() / n as f64;
        BodyGeometry {
            positions: p.positions,
            diameter: mean_d,
            radii: p.radii,
            bonds,
            bond_areas: Some(areas),
            shape_volume,
        }
    }
}

/// Bonds `p`'s particles closer than `gamma` (r_i + r_j) that `bonds` does not join yet (see
/// [`BodyGeometry::random`]); the list stays sorted by pair.
fn add_range_bonds(
    p: &RandomPacking,
    gamma: f64,
    bonds: &mut Vec<(u32, u32)>,
    areas: &mut Vec<f64>,
) {
    use std::f64::consts::PI;
    let r_min = |(i, j): (u32, u32)| p.radii[i as usize].min(p.radii[j as usize]);
    let (sum_a, sum_r2) = bonds
        .iter()
        .zip(areas.iter())
        .fold((0.0, 0.0), |(a, r2), (&b, &ab)| {
            (a + ab, r2 + PI * r_min(b).powi(2))
        });
    if sum_r2 <= 0.0 {
        return;
    }
    let rho = sum_a / sum_r2;
    let r_max = p.radii.iter().fold(0.0_f64, |a, &b| a.max(b));
    let have: std::collections::HashSet<(u32, u32)> = bonds.iter().copied().collect();
    let mut all: Vec<((u32, u32), f64)> =
        bonds.iter().copied().zip(areas.iter().copied()).collect();
    for (i, j) in super::lattice::pairs_within(&p.positions, 2.0 * gamma * r_max) {
        let (xi, xj) = (p.positions[i as usize], p.positions[j as usize]);
        let reach = gamma * (p.radii[i as usize] + p.radii[j as usize]);
        if norm(sub(xi, xj)) < reach && !have.contains(&(i, j)) {
            all.push(((i, j), rho * PI * r_min((i, j)).powi(2)));
        }
    }
    all.sort_by_key(|&(b, _)| b);
    (*bonds, *areas) = all.into_iter().unzip();
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube_packing(seed: u64) -> RandomPacking {
        let inside = |p: [f64; 3]| p.iter().all(|c| c.abs() <= 0.5);
        random_packing(&inside, [-0.5; 3], [0.5; 3], 1.0, 1500, 1.5, seed)
    }

    #[test]
    fn an_interaction_range_adds_only_the_pairs_within_it() {
        let inside = |p: [f64; 3]| p.iter().all(|c| c.abs() <= 0.25);
        let body = |gamma| {
            let spec = RandomSpec {
                size_ratio: 1.5,
                seed: 5,
                interaction_range: gamma,
            };
            BodyGeometry::random(&inside, [-0.25; 3], [0.25; 3], 600, 0.125, spec)
        };
        let (base, wide) = (body(1.0), body(1.6));
        assert_eq!(base.positions, wide.positions);
        let (ba, wa) = (base.bond_areas.unwrap(), wide.bond_areas.unwrap());
        // The Laguerre bonds stay, with their areas; the list stays sorted by pair.
        for (b, a) in base.bonds.iter().zip(&ba) {
            let k = wide.bonds.binary_search(b).expect("a Laguerre bond kept");
            assert_eq!(wa[k], *a);
        }
        assert!(wide.bonds.windows(2).all(|w| w[0] < w[1]));
        // Every added bond joins particles closer than 1.6 (r_i + r_j), and every such pair is
        // bonded; its area is rho pi min(r)^2 with the Laguerre bonds' rho.
        let r = &wide.radii;
        let dist =
            |(i, j): (u32, u32)| norm(sub(wide.positions[i as usize], wide.positions[j as usize]));
        let r_min = |(i, j): (u32, u32)| r[i as usize].min(r[j as usize]);
        let pi = std::f64::consts::PI;
        let rho = ba.iter().sum::<f64>()
            / base
                .bonds
                .iter()
                .map(|&b| pi * r_min(b).powi(2))
                .sum::<f64>();
        let added: Vec<usize> = (0..wide.bonds.len())
            .filter(|&k| base.bonds.binary_search(&wide.bonds[k]).is_err())
            .collect();
        assert!(!added.is_empty());
        for &k in &added {
            let b = wide.bonds[k];
            assert!(dist(b) < 1.6 * (r[b.0 as usize] + r[b.1 as usize]));
            assert!((wa[k] - rho * pi * r_min(b).powi(2)).abs() < 1e-12 * wa[k]);
        }
        let within = crate::geometry::lattice::pairs_within(&wide.positions, 0.2)
            .into_iter()
            .filter(|&b| dist(b) < 1.6 * (r[b.0 as usize] + r[b.1 as usize]))
            .count();
        assert_eq!(
            within,
            added.len()
                + base
                    .bonds
                    .iter()
                    .filter(|&&b| dist(b) < 1.6 * (r[b.0 as usize] + r[b.1 as usize]))
                    .count()
        );
        eprintln!(
            "{} Laguerre bonds, {} with the range 1.6 (rho {rho:.3})",
            base.bonds.len(),
            wide.bonds.len()
        );
    }

    #[test]
    fn a_seed_gives_one_packing_with_small_overlaps_inside_the_shape() {
        let a = cube_packing(7);
        let b = cube_packing(7);
        let c = cube_packing(8);
        assert_eq!(a.positions, b.positions);
        assert_eq!(a.radii, b.radii);
        assert_ne!(a.positions, c.positions);
        assert!(a.max_overlap < DROP_OVERLAP, "overlap {}", a.max_overlap);
        // Only a handful removed.
        assert!(a.positions.len() >= 1490, "{}", a.positions.len());
        assert!(a.positions.iter().all(|p| p.iter().all(|c| c.abs() <= 0.5)));
        let (lo, hi) = a
            .radii
            .iter()
            .fold((f64::MAX, 0.0f64), |(l, h), &r| (l.min(r), h.max(r)));
        assert!(hi / lo <= 1.5 + 1e-12 && hi / lo > 1.4, "{lo} {hi}");
        let v: f64 =
            a.radii.iter().map(|r| r.powi(3)).sum::<f64>() * 4.0 / 3.0 * std::f64::consts::PI;
        assert!(
            v <= SOLID_FRACTION + 1e-9 && v > 0.99 * SOLID_FRACTION,
            "{v}"
        );
    }

    #[test]
    fn the_packing_fills_the_shape_evenly() {
        // The interior is as dense in each octant: counts within 15 % of the mean.
        let a = cube_packing(3);
        let mut oct = [0usize; 8];
        for p in &a.positions {
            let k = (p[0] > 0.0) as usize + 2 * (p[1] > 0.0) as usize + 4 * (p[2] > 0.0) as usize;
            oct[k] += 1;
        }
        let mean = a.positions.len() as f64 / 8.0;
        for c in oct {
            assert!((c as f64 / mean - 1.0).abs() < 0.15, "{oct:?}");
        }
    }
}
