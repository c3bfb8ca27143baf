//! The paper's Fig. 6 case at a coarse resolution: a 0.5t tetrapod hitting a rigid wall tip
//! first. Full-resolution figures: `breakwater sweep` (see the closing notes).

use breakwater::engine::BondMode;
use breakwater::studies::wall::{impact, power_law, Orientation};

/// With elastic bonds (contact stiffness alone), the peak force follows Hertz's v^(6/5) and the
/// magnitude of a Hertz sphere of the tip's radius (r1 = 0.135 m). Measured at this resolution
/// (200 particles, 2026-12-15): ratios 1.016, 0.961, 0.899 at 1, 2, 4 m/s, exponent 1.111. The
/// bounds hold these to 5 % (ratio 0.85-1.07, exponent 1.2 +- 0.1): the tip is a lattice face,
/// not one sphere, so the ratio falls with speed as more particles touch (VALIDATION.md).
#[test]
fn tip_impact_peak_force_follows_hertz() {
    let pts: Vec<(f64, f64)> = [1.0, 2.0, 4.0]
        .iter()
        .map(|&v| {
            let r = impact(v, 200, BondMode::Elastic, Orientation::Tip);
            eprintln!(
                "v {v} m/s: DEM {:.4e} N, Hertz (tip sphere) {:.4e} N, ratio {:.3}",
                r.peak_force,
                r.hertz_force,
                r.peak_force / r.hertz_force
            );
            let ratio = r.peak_force / r.hertz_force;
            assert!((0.85..1.07).contains(&ratio), "v {v}: ratio {ratio}");
            (v, r.peak_force)
        })
        .collect();
    let (_, b) = power_law(&pts);
    eprintln!("fitted exponent {b:.4}");
    assert!((b - 1.2).abs() < 0.1, "exponent {b}");
}

/// Side first: the standing block's flank meets the wall with two lower legs at once (their tip
/// faces' edges), symmetric about the block's plane y = 0; no particle of the upright leg leads.
#[test]
fn side_first_meets_the_wall_with_two_legs() {
    let s = breakwater::studies::wall::wall_scene(
        1.0,
        700,
        BondMode::Elastic,
        Orientation::Side,
        &Default::default(),
    );
    let b = breakwater::setup::build(&s, "<side>").unwrap();
    let ps = &b.model.particles;
    let lead = ps
        .iter()
        .map(|p| p.x[0] - p.radius)
        .fold(f64::INFINITY, f64::min);
    let d = 2.0 * ps[0].radius;
    let front: Vec<_> = ps
        .iter()
        .filter(|p| p.x[0] - p.radius < lead + 0.5 * d)
        .collect();
    let left = front.iter().filter(|p| p.x[1] < -0.1).count();
    let right = front.iter().filter(|p| p.x[1] > 0.1).count();
    eprintln!(
        "leading particles: {} ({left} at y < -0.1 m, {right} at y > 0.1 m)",
        front.len()
    );
    assert!(left > 0 && left == right, "{left} vs {right}");
    assert!(front.iter().all(|p| p.x[1].abs() > 0.1 && p.x[2] < 0.0));
}

#[test]
fn the_area_scaled_contact_gives_the_same_tip_force_at_700_and_1500_particles() {
    // Fig. 6's resolution study (VALIDATION.md): with elastic bonds the tip-first peak force at
    // 1 m/s grows by 11.7 % from 700 to 1500 particles with eq 1 per particle, by 3.9 % with
    // the area-scaled contact (reference: the block's 700-particle diameter).
    let variant = breakwater::studies::wall::WallVariant {
        contact_reference_diameter: Some(breakwater::studies::wall::paper_reference_diameter()),
        ..Default::default()
    };
    let f = |n: usize| {
        breakwater::studies::wall::impact_on(
            breakwater::engine::Backend::Cpu,
            1.0,
            n,
            BondMode::Elastic,
            Orientation::Tip,
            &variant,
        )
        .peak_force
    };
    let (coarse, fine) = (f(700), f(1500));
    eprintln!("peak force 700: {coarse:.5e} N, 1500: {fine:.5e} N");
    assert!((fine / coarse - 1.0).abs() < 0.06, "{coarse} vs {fine}");
}

/// `sweep --random-packing --seeds`: the block of a seed is one realisation of the random
/// packing, the same for the same seed and another for another seed, with about the particles
/// asked; the FCC block does not depend on the seed.
#[test]
fn the_wall_block_is_a_random_packing_of_its_seed() {
    use breakwater::scene::PackingKind;
    use breakwater::studies::wall::{wall_scene, WallVariant};
    let positions = |packing, seed| {
        let v = WallVariant {
            packing,
            seed,
            ..Default::default()
        };
        let s = wall_scene(1.0, 300, BondMode::Elastic, Orientation::Tip, &v);
        let b = breakwater::setup::build(&s, "<wall>").unwrap();
        b.model
            .particles
            .iter()
            .map(|p| (p.x, p.radius))
            .collect::<Vec<_>>()
    };
    let (a, a2, b) = (
        positions(PackingKind::Random, 1),
        positions(PackingKind::Random, 1),
        positions(PackingKind::Random, 2),
    );
    assert_eq!(a, a2);
    assert_ne!(a, b);
    assert!((240..360).contains(&a.len()), "{} particles", a.len());
    let radii = |v: &[([f64; 3], f64)]| v.iter().any(|p| p.1 != v[0].1);
    assert!(radii(&a), "a random packing is polydisperse");
    assert_eq!(
        positions(PackingKind::Fcc, 1),
        positions(PackingKind::Fcc, 2)
    );
}

/// More than one seed for the FCC block is refused with a message that names the options.
#[test]
fn sweep_refuses_seeds_without_the_random_packing() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .args(["sweep", "--velocities", "1", "--seeds", "1,2", "--out"])
        .arg(std::env::temp_dir().join(format!("bw-sweep-seeds-{}", std::process::id())))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("--seeds") && err.contains("--random-packing"),
        "{err}"
    );
}
