//! A circular cylinder (a splitting-test specimen, a pile): diameter D across body x and y,
//! length L along body z, centred at the origin.

use super::lattice::BodyGeometry;
use super::packing::Fill;

/// A cylinder of `diameter` and `length` \[m\] filled as `fill` asks at particle diameter `d`, or
/// with about `target` particles.
pub fn cylinder(
    diameter: f64,
    length: f64,
    d: Option<f64>,
    target: usize,
    fill: Fill,
) -> BodyGeometry {
    let (r, h) = (0.5 * diameter, 0.5 * length);
    // A tiny tolerance keeps lattice points that lie exactly on a face.
    let inside = move |p: [f64; 3]| {
        p[0] * p[0] + p[1] * p[1] <= r * r * (1.0 + 1e-9) && p[2].abs() <= h * (1.0 + 1e-9)
    };
    let vol = std::f64::consts::PI * r * r * length;
    BodyGeometry::fill_with(&inside, [-r, -r, -h], [r, r, h], d, target, vol, fill)
}
