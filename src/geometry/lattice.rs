//! FCC lattice fill of a shape and neighbour pairs.

use std::collections::HashMap;

/// A body's particles in its own frame (origin at the body's reference point), before placement.
#[derive(Clone, Debug)]
pub struct BodyGeometry {
    /// Particle centres in the body frame \[m\].
    pub positions: Vec<[f64; 3]>,
    /// Particle diameter = lattice nearest-neighbour distance \[m\] (a random packing: the mean
    /// diameter).
    pub diameter: f64,
    /// Particle radii \[m\] (all d / 2 in a lattice).
    pub radii: Vec<f64>,
    /// Bonded pairs (i < j), indices into `positions`.
    pub bonds: Vec<(u32, u32)>,
    /// Each bond's cross-section \[m^2\] where the geometry gives it (a random packing's Laguerre
    /// faces); `None` for the lattice, whose bond area is the material's factor times d^2.
    pub bond_areas: Option<Vec<f64>>,
    /// Volume of the geometric shape [m^3] (what the particles' mass represents).
    pub shape_volume: f64,
}

/// Fills the shape `inside` (within the box `lo`..`hi`) with an FCC lattice of nearest-neighbour
/// distance `d`, one lattice point at the origin. Points are ordered by (z, y, x) so that
/// neighbours are near each other in memory.
pub fn fcc_fill(
    inside: &dyn Fn([f64; 3]) -> bool,
    lo: [f64; 3],
    hi: [f64; 3],
    d: f64,
) -> Vec<[f64; 3]> {
    let a = d * std::f64::consts::SQRT_2; // cube side
    let basis = [
        [0.0, 0.0, 0.0],
        [0.5, 0.5, 0.0],
        [0.5, 0.0, 0.5],
        [0.0, 0.5, 0.5],
    ];
    let range = |k: usize| {
        (
            (lo[k] / a).floor() as i64 - 1,
            (hi[k] / a).ceil() as i64 + 1,
        )
    };
    let (rx, ry, rz) = (range(0), range(1), range(2));
    let mut pts = Vec::new();
    for iz in rz.0..=rz.1 {
        for b_z in [0.0, 0.5] {
            for iy in ry.0..=ry.1 {
                for ix in rx.0..=rx.1 {
                    for b in &basis {
                        if b[2] != b_z {
                            continue;
                        }
                        let p = [
                            (ix as f64 + b[0]) * a,
                            (iy as f64 + b[1]) * a,
                            (iz as f64 + b[2]) * a,
                        ];
                        if inside(p) {
                            pts.push(p);
                        }
                    }
                }
            }
        }
    }
    // Stable order: by z, then y, then x.
    pts.sort_by(|p, q| {
        (p[2], p[1], p[0])
            .partial_cmp(&(q[2], q[1], q[0]))
            .expect("finite lattice points")
    });
    pts
}

/// All pairs (i < j) whose centre distance is below `cutoff`, sorted, found with a cell grid.
pub fn pairs_within(points: &[[f64; 3]], cutoff: f64) -> Vec<(u32, u32)> {
    let cell = |p: &[f64; 3]| {
        [
            (p[0] / cutoff).floor() as i64,
            (p[1] / cutoff).floor() as i64,
            (p[2] / cutoff).floor() as i64,
        ]
    };
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    for (i, p) in points.iter().enumerate() {
        grid.entry(cell(p)).or_default().push(i as u32);
    }
    let c2 = cutoff * cutoff;
    let mut pairs = Vec::new();
    for (i, p) in points.iter().enumerate() {
        let c = cell(p);
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    if let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                        for &j in list {
                            if (j as usize) <= i {
                                continue;
                            }
                            let q = points[j as usize];
                            let r2 = (p[0] - q[0]).powi(2)
                                + (p[1] - q[1]).powi(2)
                                + (p[2] - q[2]).powi(2);
                            if r2 < c2 {
                                pairs.push((i as u32, j));
                            }
                        }
                    }
                }
            }
        }
    }
    pairs.sort_unstable();
    pairs
}

/// The 12-neighbour bonds of an FCC lattice of spacing `d`.
pub fn lattice_bonds(points: &[[f64; 3]], d: f64) -> Vec<(u32, u32)> {
    pairs_within(points, 1.01 * d)
}

/// Volume of `inside` within `lo`..`hi` by the midpoint rule on an n^3 grid.
pub fn grid_volume(inside: &dyn Fn([f64; 3]) -> bool, lo: [f64; 3], hi: [f64; 3], n: usize) -> f64 {
    let h = [
        (hi[0] - lo[0]) / n as f64,
        (hi[1] - lo[1]) / n as f64,
        (hi[2] - lo[2]) / n as f64,
    ];
    let mut count = 0usize;
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let p = [
                    lo[0] + (i as f64 + 0.5) * h[0],
                    lo[1] + (j as f64 + 0.5) * h[1],
                    lo[2] + (k as f64 + 0.5) * h[2],
                ];
                if inside(p) {
                    count += 1;
                }
            }
        }
    }
    count as f64 * h[0] * h[1] * h[2]
}

/// Finds the lattice spacing whose FCC fill of the shape has the particle count closest to
/// `target` (a few secant-like refinements from the density estimate).
pub fn spacing_for_count(
    inside: &dyn Fn([f64; 3]) -> bool,
    lo: [f64; 3],
    hi: [f64; 3],
    volume: f64,
    target: usize,
) -> f64 {
    let mut d = (std::f64::consts::SQRT_2 * volume / target as f64).cbrt();
    let mut best = (usize::MAX, d);
    for _ in 0..12 {
        let n = fcc_fill(inside, lo, hi, d).len().max(1);
        let err = n.abs_diff(target);
        if err < best.0 {
            best = (err, d);
        }
        if err == 0 {
            break;
        }
        d *= (n as f64 / target as f64).cbrt().clamp(0.97, 1.03);
    }
    best.1
}

impl BodyGeometry {
    /// Builds the lattice fill and bonds of a shape at spacing `d`.
    pub fn fill(
        inside: &dyn Fn([f64; 3]) -> bool,
        lo: [f64; 3],
        hi: [f64; 3],
        d: f64,
        shape_volume: f64,
    ) -> Self {
        let positions = fcc_fill(inside, lo, hi, d);
        let bonds = lattice_bonds(&positions, d);
        BodyGeometry {
            radii: vec![0.5 * d; positions.len()],
            positions,
            diameter: d,
            bonds,
            bond_areas: None,
            shape_volume,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fcc_interior_particles_have_twelve_bonds() {
        let inside = |p: [f64; 3]| p.iter().all(|c| c.abs() <= 2.0);
        let g = BodyGeometry::fill(&inside, [-2.0; 3], [2.0; 3], 0.5, 64.0);
        let mut deg = vec![0; g.positions.len()];
        for &(i, j) in &g.bonds {
            deg[i as usize] += 1;
            deg[j as usize] += 1;
        }
        let centre = g
            .positions
            .iter()
            .position(|p| p.iter().all(|c| c.abs() < 1e-12))
            .unwrap();
        assert_eq!(deg[centre], 12);
        assert!(deg.iter().all(|&k| k <= 12));
        // Density of FCC: sqrt(2) / d^3 points per unit volume.
        let expect = 64.0 * std::f64::consts::SQRT_2 / 0.125;
        assert!((g.positions.len() as f64 / expect - 1.0).abs() < 0.15);
    }
}
