//! Rectangular concrete plate (or any box-shaped body).

use super::lattice::{spacing_for_count, BodyGeometry};
use super::packing::Fill;

/// A box of size `size` \[m\] centred at the origin, filled at spacing `d`, or at the spacing that
/// gives about `target` particles, with the FCC lattice turned by `lattice_angle_deg` about the
/// body z axis (the plate's normal). At 0 the in-plane bonds of each (001) layer run along the
/// plate's diagonals (+-45 degrees); at 45 along its edges.
pub fn plate(
    size: [f64; 3],
    d: Option<f64>,
    target: usize,
    lattice_angle_deg: f64,
) -> BodyGeometry {
    plate_with(size, d, target, lattice_angle_deg, Fill::Fcc)
}

/// [`plate`] filled as `fill` asks; a random packing ignores the lattice angle.
pub fn plate_with(
    size: [f64; 3],
    d: Option<f64>,
    target: usize,
    lattice_angle_deg: f64,
    fill: Fill,
) -> BodyGeometry {
    if let Fill::Random(_) = fill {
        let h = [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0];
        let inside = move |p: [f64; 3]| (0..3).all(|k| p[k].abs() <= h[k]);
        let vol = size[0] * size[1] * size[2];
        return BodyGeometry::fill_with(&inside, [-h[0], -h[1], -h[2]], h, d, target, vol, fill);
    }
    let h = [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0];
    let (sin, cos) = lattice_angle_deg.to_radians().sin_cos();
    // Lattice coordinates q, body coordinates p = R_z q.
    let to_body = move |q: [f64; 3]| [cos * q[0] - sin * q[1], sin * q[0] + cos * q[1], q[2]];
    // A tiny tolerance keeps lattice points that lie exactly on a face.
    let inside = move |q: [f64; 3]| {
        let p = to_body(q);
        (0..3).all(|k| p[k].abs() <= h[k] * (1.0 + 1e-9))
    };
    // The box's bounds in lattice coordinates.
    let (ex, ey) = (
        cos.abs() * h[0] + sin.abs() * h[1],
        sin.abs() * h[0] + cos.abs() * h[1],
    );
    let (lo, hi) = ([-ex, -ey, -h[2]], [ex, ey, h[2]]);
    let vol = size[0] * size[1] * size[2];
    let d = d.unwrap_or_else(|| spacing_for_count(&inside, lo, hi, vol, target));
    let mut g = BodyGeometry::fill(&inside, lo, hi, d, vol);
    if lattice_angle_deg != 0.0 {
        for p in &mut g.positions {
            *p = to_body(*p);
        }
    }
    g
}

/// Which pairs of edges [`support_mask`] holds: body x edges, body y edges.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Edges {
    /// The edges at x = +-size\[0\]/2.
    pub x: bool,
    /// The edges at y = +-size\[1\]/2.
    pub y: bool,
}

/// The particles of the back-face layer (the lowest body-z layer) that lie within `width` of a
/// supported edge of a plate of `size`: the plate's line supports.
pub fn support_mask(g: &BodyGeometry, size: [f64; 3], edges: Edges, width: f64) -> Vec<bool> {
    let z_back = g
        .positions
        .iter()
        .map(|p| p[2])
        .fold(f64::INFINITY, f64::min);
    let tol = 0.25 * g.diameter;
    g.positions
        .iter()
        .map(|p| {
            let near = |k: usize| p[k].abs() >= 0.5 * size[k] - width;
            (p[2] - z_back).abs() < tol && ((edges.x && near(0)) || (edges.y && near(1)))
        })
        .collect()
}

/// The body-z coordinates of the lattice layers that carry a plate's reinforcement, for a plate
/// of thickness `thickness`: without `cover`, the layer nearest to mid-thickness (the paper's
/// single layer "on the center of plate"); with `cover` \[m\], two layers, the one nearest to
/// `cover` below the front face and the one nearest to `cover` above the back face (the two
/// mats of a plate reinforced as built). One layer if both picks coincide.
pub fn rebar_layers(g: &BodyGeometry, thickness: f64, cover: Option<f64>) -> Vec<f64> {
    let mut layers: Vec<f64> = Vec::new();
    for p in &g.positions {
        if !layers.iter().any(|z| (z - p[2]).abs() < 0.25 * g.diameter) {
            layers.push(p[2]);
        }
    }
    let nearest = |target: f64| {
        layers
            .iter()
            .copied()
            .min_by(|a, b| (a - target).abs().total_cmp(&(b - target).abs()))
            .unwrap_or(0.0)
    };
    let mut picked = match cover {
        None => vec![nearest(0.0)],
        Some(c) => vec![nearest(-0.5 * thickness + c), nearest(0.5 * thickness - c)],
    };
    picked.dedup_by(|a, b| (*a - *b).abs() < 0.25 * g.diameter);
    picked
}

/// Per bond of `g`: whether it belongs to a reinforcement bar. Bars lie in the lattice layers at
/// body z in `layers` (see [`rebar_layers`]) along x and y, one through the centre and the others
/// `spacing` apart. A bar along x takes the in-layer bonds that run within 60 degrees of x and
/// whose midpoints lie on the line of such midpoints nearest to the bar (likewise along y). With
/// the lattice unturned the in-layer bonds run along the diagonals with their midpoints on lines
/// (n + 1/2) a/2 apart (a = sqrt(2) d, the cube side; the same in every layer), and a bar is a
/// zigzag chain; with the lattice at 45 degrees it is a straight chain. At other lattice angles the
/// midpoints do not line up; the scene refuses rebar there.
pub fn rebar_bonds(g: &BodyGeometry, spacing: f64, layers: &[f64]) -> Vec<bool> {
    let d = g.diameter;
    let in_layer = |p: &[f64; 3], z: f64| (p[2] - z).abs() < 0.25 * d;
    let mut bar = vec![false; g.bonds.len()];
    for axis in 0..2 {
        let across = 1 - axis;
        // Candidate bonds: in a layer, within 60 degrees of the bar's direction; keyed by the
        // midpoint's coordinate across the bar.
        let cand: Vec<(usize, f64)> = g
            .bonds
            .iter()
            .enumerate()
            .filter_map(|(k, &(i, j))| {
                let (a, b) = (&g.positions[i as usize], &g.positions[j as usize]);
                let along = (b[axis] - a[axis]).abs() >= 0.5 * d;
                let layered = layers.iter().any(|&z| in_layer(a, z) && in_layer(b, z));
                (along && layered).then(|| (k, 0.5 * (a[across] + b[across])))
            })
            .collect();
        // The distinct midpoint lines (to 0.1 d).
        let mut lines: Vec<f64> = cand.iter().map(|c| c.1).collect();
        lines.sort_by(f64::total_cmp);
        lines.dedup_by(|x, y| (*x - *y).abs() < 0.1 * d);
        let gap = lines
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        // Each bond goes with the bar nearest to it; it is part of that bar if it lies on the
        // midpoint line nearest to the bar, and that line is within half a line spacing of the
        // bar (a bar beyond the outermost line, at the plate's edge, has no bonds).
        for &(k, m) in &cand {
            let c = (m / spacing).round() * spacing;
            let line = lines
                .iter()
                .copied()
                .min_by(|x, y| (x - c).abs().total_cmp(&(y - c).abs()))
                .expect("a candidate has a line");
            if (m - line).abs() < 0.1 * d && (line - c).abs() <= 0.5 * gap + 0.1 * d {
                bar[k] = true;
            }
        }
    }
    bar
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rebar_bars_are_connected_chains() {
        let g = plate([1.0, 1.0, 0.2], Some(0.05), 0, 0.0);
        let rebar = rebar_bonds(&g, 0.25, &rebar_layers(&g, 0.2, None));
        // The bar along x through the centre (midpoints with |y| < 0.4 d): its bonds must join
        // particles into one chain spanning the plate.
        let mut xs: Vec<f64> = Vec::new();
        for (k, &(i, j)) in g.bonds.iter().enumerate() {
            let (a, b) = (g.positions[i as usize], g.positions[j as usize]);
            if rebar[k] && (0.5 * (a[1] + b[1])).abs() < 0.05 {
                xs.push(0.5 * (a[0] + b[0]));
                assert!(a[2].abs() < 1e-9 && b[2].abs() < 1e-9);
            }
        }
        xs.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert!(xs.len() > 20, "{} bonds", xs.len());
        // Consecutive midpoints along a zigzag chain are d / sqrt(2) apart in x.
        for w in xs.windows(2) {
            assert!(w[1] - w[0] < 0.05, "gap {} in the bar", w[1] - w[0]);
        }
        assert!(xs[0] < -0.45 && *xs.last().unwrap() > 0.45);
        // Five bars each way (0, +-0.25, +-0.5 minus the edge ones that fall outside).
        let n = rebar.iter().filter(|r| **r).count();
        assert!(n > 4 * xs.len() && n < 12 * xs.len(), "{n} rebar bonds");
    }

    #[test]
    fn face_rebar_takes_the_layers_nearest_the_cover() {
        // Layers of a 0.2 m plate at d = 0.05: z = 0, +-0.0354, +-0.0707.
        let g = plate([1.0, 1.0, 0.2], Some(0.05), 0, 0.0);
        let mid = rebar_layers(&g, 0.2, None);
        assert_eq!(mid.len(), 1);
        assert!(mid[0].abs() < 1e-9);
        let faces = rebar_layers(&g, 0.2, Some(0.03));
        assert_eq!(faces.len(), 2);
        let h = 0.05 / std::f64::consts::SQRT_2;
        assert!((faces[0] + 2.0 * h).abs() < 1e-9 && (faces[1] - 2.0 * h).abs() < 1e-9);
        // A cover of 0.06 m is nearer to the second layer from each face.
        let deep = rebar_layers(&g, 0.2, Some(0.06));
        assert!((deep[0] + h).abs() < 1e-9 && (deep[1] - h).abs() < 1e-9);
        // Both mats are bars: as many bonds in each as in the single middle mat (the in-layer
        // midpoint lines are the same in every layer), each with both ends in its layer.
        let n_mid = rebar_bonds(&g, 0.25, &mid).iter().filter(|r| **r).count();
        let face = rebar_bonds(&g, 0.25, &faces);
        let mut per_layer = [0usize; 2];
        for (k, &(i, j)) in g.bonds.iter().enumerate() {
            if face[k] {
                let (a, b) = (g.positions[i as usize][2], g.positions[j as usize][2]);
                assert!((a - b).abs() < 1e-9, "a bar bond leaves its layer");
                per_layer[usize::from(a > 0.0)] += 1;
            }
        }
        assert!(n_mid > 0);
        let close = |n: usize| (n as f64 - n_mid as f64).abs() <= 0.1 * n_mid as f64;
        assert!(
            close(per_layer[0]) && close(per_layer[1]),
            "{per_layer:?} vs {n_mid}"
        );
    }

    #[test]
    fn a_turned_lattice_fills_the_same_box_and_its_bars_are_straight() {
        let size = [1.0, 1.0, 0.2];
        let g0 = plate(size, Some(0.05), 0, 0.0);
        let g = plate(size, Some(0.05), 0, 45.0);
        // Inside the box, and as dense as the unturned fill (FCC: sqrt 2 / d^3) to the edges'
        // staircase.
        for p in &g.positions {
            assert!((0..3).all(|k| p[k].abs() <= 0.5 * size[k] + 1e-9), "{p:?}");
        }
        let ratio = g.positions.len() as f64 / g0.positions.len() as f64;
        assert!((ratio - 1.0).abs() < 0.05, "{ratio}");
        // The in-layer bonds now run along x and y.
        let bars = rebar_bonds(&g, 0.25, &rebar_layers(&g, 0.2, None));
        let mut along_x: Vec<f64> = Vec::new();
        for (k, &(i, j)) in g.bonds.iter().enumerate() {
            if bars[k] {
                let (a, b) = (g.positions[i as usize], g.positions[j as usize]);
                let (dx, dy) = ((b[0] - a[0]).abs(), (b[1] - a[1]).abs());
                assert!(
                    dx < 1e-9 || dy < 1e-9,
                    "a bar bond off the axes: {a:?} {b:?}"
                );
                if dy < 1e-9 && a[1].abs() < 1e-9 {
                    along_x.push(0.5 * (a[0] + b[0]));
                }
            }
        }
        // The bar along x through the centre: one straight chain, particle to particle (d apart),
        // across the plate.
        along_x.sort_by(f64::total_cmp);
        assert!(along_x.len() >= 18, "{}", along_x.len());
        for w in along_x.windows(2) {
            assert!((w[1] - w[0] - 0.05).abs() < 1e-9, "gap {}", w[1] - w[0]);
        }
        assert!(along_x[0] < -0.45 && *along_x.last().unwrap() > 0.45);
    }

    #[test]
    fn supports_are_back_face_strips() {
        let size = [1.0, 0.6, 0.2];
        let g = plate(size, Some(0.05), 0, 0.0);
        let m = support_mask(&g, size, Edges { x: true, y: false }, 0.1);
        let z_back = g
            .positions
            .iter()
            .map(|p| p[2])
            .fold(f64::INFINITY, f64::min);
        let mut n = 0;
        for (p, s) in g.positions.iter().zip(&m) {
            if *s {
                n += 1;
                assert!((p[2] - z_back).abs() < 1e-9 && p[0].abs() >= 0.4);
            }
        }
        assert!(n > 10);
    }
}
