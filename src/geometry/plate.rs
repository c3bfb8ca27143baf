//! Rectangular concrete plate (or any box-shaped body).

use super::lattice::{spacing_for_count, BodyGeometry};

/// A box of size `size` [m] centred at the origin, filled at spacing `d`, or at the spacing that
/// gives about `target` particles.
pub fn plate(size: [f64; 3], d: Option<f64>, target: usize) -> BodyGeometry {
    let h = [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0];
    // A tiny tolerance keeps lattice points that lie exactly on a face.
    let inside = move |p: [f64; 3]| (0..3).all(|k| p[k].abs() <= h[k] * (1.0 + 1e-9));
    let (lo, hi) = ([-h[0], -h[1], -h[2]], h);
    let vol = size[0] * size[1] * size[2];
    let d = d.unwrap_or_else(|| spacing_for_count(&inside, lo, hi, vol, target));
    BodyGeometry::fill(&inside, lo, hi, d, vol)
}
