//! Conservation, on both backends: an undamped elastic bonded block bouncing off the floor keeps
//! its total energy, and a spinning block in free flight keeps its linear and angular momentum;
//! the CPU's bond energy summed in its force pass is the separate pass's, bit for bit.
//! The GPU runs on lavapipe in CI; without a Vulkan driver its cases print why and pass, unless
//! BREAKWATER_REQUIRE_GPU=1.

use crate::common;
use breakwater::engine::{self, Backend};
use breakwater::engine::{Query, Step};
use common::{scene, scene_above_floor};

fn backends() -> Vec<Backend> {
    let mut b = vec![Backend::Cpu];
    if common::gpu_available(true) {
        b.push(Backend::Gpu);
    }
    b
}

/// A 5t tetrapod of about 150 particles with every dissipation switched off: elastic bonds
/// without dash-pots, undamped frictionless contacts.
fn undamped_block(extra: &str, gravity: bool, planes: bool) -> String {
    format!(
        r#"
[effects]
gravity = {gravity}
bonds = "elastic"
[materials.concrete]
damping_ratio = 0.0
bond_damping_ratio = 0.0
friction = 0.0
[[bodies]]
shape = "tetrapod"
type = "5t"
particles = 150
{extra}
{}
"#,
        if planes {
            "[[planes]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]"
        } else {
            ""
        }
    )
}

#[test]
fn undamped_elastic_block_bouncing_keeps_energy_within_0_1_percent_over_10k_steps() {
    // Start 1 mm above the floor at 1 m/s, sliding sideways a little.
    let (_, b) = scene_above_floor(
        &undamped_block(
            "position = [0.0, 0.0, {z}]\nvelocity = [0.3, 0.0, -1.0]",
            true,
            true,
        ),
        1e-3,
    );
    for be in backends() {
        let mut e = engine::build::<f64>(&b.model, be).unwrap();
        let e0 = e.energy().unwrap();
        let mut worst = 0.0f64;
        let mut max_contact = 0.0f64;
        let mut min_vz = 0.0f64;
        for _ in 0..100 {
            e.steps(100).unwrap();
            let en = e.energy().unwrap();
            worst = worst.max((en.total() - e0.total()).abs());
            max_contact = max_contact.max(en.contact_elastic);
            let s = e.state();
            let vz: f64 =
                s.v.iter()
                    .zip(s.mass.iter())
                    .map(|(v, m)| v[2] * m)
                    .sum::<f64>()
                    / s.mass.iter().sum::<f64>();
            min_vz = min_vz.max(vz);
        }
        assert_eq!(e.stats().steps, 10_000);
        assert!(
            max_contact > 0.0 && min_vz > 0.0,
            "{be:?}: the block must hit the floor and bounce"
        );
        let rel = worst / e0.kinetic;
        eprintln!("{be:?}: energy drift over 10^4 steps: {worst:.4e} J = {rel:.3e} of the initial kinetic energy (total {:.4e} J)", e0.total());
        assert!(rel < 1e-3, "{be:?}: energy drift {rel}");
    }
}

#[test]
fn free_flight_conserves_linear_and_angular_momentum_to_1e_12() {
    // Concrete law with dash-pots on (internal dissipation does not change momentum).
    let text = r#"
[effects]
gravity = false
[[bodies]]
shape = "tetrapod"
type = "5t"
particles = 150
position = [10.0, -5.0, 3.0]
velocity = [1.0, -2.0, 0.5]
angular_velocity = [0.3, -0.2, 0.5]
"#;
    let (_, b) = scene(text);
    for be in backends() {
        let mut e = engine::build::<f64>(&b.model, be).unwrap();
        let (p0, l0) = e.momentum();
        e.steps(10_000).unwrap();
        let (p1, l1) = e.momentum();
        let n = |a: [f64; 3]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        let dp = n([p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]]) / n(p0);
        let dl = n([l1[0] - l0[0], l1[1] - l0[1], l1[2] - l0[2]]) / n(l0);
        eprintln!("{be:?}: after 10^4 steps: |dP|/|P| = {dp:.3e}, |dL|/|L| = {dl:.3e}");
        assert!(dp < 1e-12, "{be:?}: linear momentum {dp}");
        assert!(dl < 1e-12, "{be:?}: angular momentum {dl}");
    }
}

/// A 0.5t block torn apart along x and crushed along z (a velocity field of 20/s each way),
/// so that its bonds pass through compression, tension, the softening past the tensile
/// peak, shear failure and breaking.
fn torn_block<T: breakwater::real::Real>() -> breakwater::engine::Engine<T> {
    let (_, mut b) = scene(
        r#"
[time]
fixed_dt = 1e-6
[effects]
gravity = false
[[bodies]]
shape = "tetrapod"
type = "0.5t"
particles = 100
position = [0.0, 0.0, 0.0]
"#,
    );
    for p in &mut b.model.particles {
        p.v = [20.0 * p.x[0], 0.0, -20.0 * p.x[2]];
    }
    breakwater::engine::Engine::new(&b.model).unwrap()
}

/// The bond energy summed inside the CPU's bond pass (a record's) equals the separate pass of
/// `potential_energy` after the same update: bitwise in f64, where the pass reuses the force's
/// power of eq 5, and in f32, where it does not. Checked at every step of a tearing that takes
/// bonds through every branch of the law.
fn fused_energy_is_the_separate_pass<T: breakwater::real::Real>() {
    use breakwater::engine::cpu::forces::{force_particles, potential_energy};

    let mut e = torn_block::<T>();
    for _ in 0..3000 {
        let (mut one, mut other) = (e.clone(), e.clone());
        let fused = force_particles(&mut one, true).bond_elastic.unwrap();
        force_particles(&mut other, false);
        let separate = potential_energy(&other).bond_elastic;
        assert_eq!(fused.to_bits(), separate.to_bits(), "{fused} vs {separate}");
        e.step().unwrap();
    }
    // The tearing reached the law's failure branches, not only its elastic start.
    let (failed, broken) = e.bond_counts();
    assert!(
        failed > 10 && broken > 0,
        "{failed} failed, {broken} broken"
    );
}

#[test]
fn fused_bond_energy_is_the_separate_pass_in_f64() {
    fused_energy_is_the_separate_pass::<f64>();
}

#[test]
fn fused_bond_energy_is_the_separate_pass_in_f32() {
    fused_energy_is_the_separate_pass::<f32>();
}
