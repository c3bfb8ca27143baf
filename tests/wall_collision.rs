//! The paper's Fig. 6 case at a coarse resolution: a 0.5t tetrapod hitting a rigid wall tip
//! first. Full-resolution figures: `breakwater sweep` (see the closing notes).

use breakwater::engine::BondMode;
use breakwater::validation::wall::{impact, power_law};

/// With elastic bonds (contact stiffness alone), the peak force follows Hertz's v^(6/5) and the
/// magnitude of a Hertz sphere of the tip's radius (r1 = 0.135 m) within 30 %.
#[test]
fn tip_impact_peak_force_follows_hertz() {
    let pts: Vec<(f64, f64)> = [1.0, 2.0, 4.0]
        .iter()
        .map(|&v| {
            let r = impact(v, 200, BondMode::Elastic);
            eprintln!(
                "v {v} m/s: DEM {:.4e} N, Hertz (tip sphere) {:.4e} N, ratio {:.3}",
                r.peak_force,
                r.hertz_force,
                r.peak_force / r.hertz_force
            );
            assert!((r.peak_force / r.hertz_force - 1.0).abs() < 0.3);
            (v, r.peak_force)
        })
        .collect();
    let (_, b) = power_law(&pts);
    eprintln!("fitted exponent {b:.4}");
    assert!((b - 1.2).abs() < 0.1, "exponent {b}");
}
