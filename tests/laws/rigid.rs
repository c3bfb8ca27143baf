//! Rigid blocks (clumps): conservation in free flight, and a drop that comes to rest with a time
//! step far larger than a bonded block's.

use crate::common;
use breakwater::engine::Engine;
use breakwater::engine::{Query, Step};
use common::{scene, scene_above_floor};

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// A rigid plate tumbling about a non-principal axis (its inertia is far from isotropic) keeps
/// its momentum to rounding and its kinetic energy to the accuracy of the rotation update.
#[test]
fn tumbling_rigid_plate_conserves_momentum_and_energy() {
    let text = r#"
[effects]
gravity = false
[[bodies]]
shape = "plate"
size = [2.0, 1.0, 0.3]
particles = 200
rigid = true
position = [5.0, -2.0, 1.0]
velocity = [1.0, 0.5, -0.2]
angular_velocity = [1.0, 2.0, 3.0]
"#;
    let (_, b) = scene(text);
    let mut e = Engine::<f64>::new(&b.model).unwrap();
    let (p0, l0) = e.momentum();
    let e0 = e.step_with_energy().unwrap().kinetic;
    for _ in 0..9_999 {
        e.step().unwrap();
    }
    let e1 = e.step_with_energy().unwrap().kinetic;
    let (p1, l1) = e.momentum();
    let dp = norm([p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]]) / norm(p0);
    let dl = norm([l1[0] - l0[0], l1[1] - l0[1], l1[2] - l0[2]]) / norm(l0);
    let de = (e1 - e0).abs() / e0;
    let (dt, _) = e.last_dt();
    eprintln!("rigid plate, 10^4 steps of {dt:.1e} s (omega dt = {:.1e}): |dP|/|P| {dp:.2e}, |dL|/|L| {dl:.2e}, |dE|/E {de:.2e}", 3.74 * dt);
    assert!(dp < 1e-12 && dl < 1e-12);
    assert!(de < 1e-4, "kinetic energy drift {de}");
}

/// A rigid block in free fall from rest for 0.1 s: its kinetic energy is the potential energy
/// it lost, (1/2) M g^2 t^2, counted once (before 2026-12-24 the CPU counted a clump's members
/// as free particles too: 196.3 J for the 98.6 J lost here), and the energy balance closes.
#[test]
fn a_falling_rigid_block_gains_the_energy_it_loses_once() {
    let text = r#"
[[bodies]]
shape = "plate"
size = [1.0, 0.5, 0.3]
particles = 60
rigid = true
position = [0.0, 0.0, 10.0]
"#;
    let (_, b) = scene(text);
    let mass: f64 = b.model.particles.iter().map(|p| p.mass).sum();
    let mut e = Engine::<f64>::new(&b.model).unwrap();
    let start = e.step_with_energy().unwrap();
    while e.time() < 0.1 {
        e.step().unwrap();
    }
    let en = e.step_with_energy().unwrap();
    let (t, dt) = (en.time, e.last_dt().0);
    assert!(en.external_work == 0.0 && start.bond_elastic == 0.0);
    let g = 9.81;
    // The leapfrog's kinetic energy at t_n, (1/2) M v_- . v_+, with v_+- = g (t_n +- dt/2).
    let hand = 0.5 * mass * g * g * (t * t - 0.25 * dt * dt);
    let lost = start.gravity - en.gravity;
    eprintln!(
        "rigid block falling {t:.4} s: kinetic {:.6} J, by hand {hand:.6} J, potential lost {lost:.6} J",
        en.kinetic
    );
    assert!(
        (en.kinetic / hand - 1.0).abs() < 1e-9,
        "{} vs {hand}",
        en.kinetic
    );
    // The potential energy lost is (1/2) M g^2 t_n^2 (the leapfrog's positions are exact in
    // uniform gravity); it exceeds the synchronised kinetic energy by M g^2 dt^2 / 8.
    let fall = 0.5 * mass * g * g * t * t;
    assert!((lost / fall - 1.0).abs() < 1e-9, "{lost} vs {fall}");
}

fn drop(rigid: bool) -> (f64, f64, f64, u64) {
    let t = format!(
        r#"
[effects]
bonds = "elastic"
[[bodies]]
shape = "tetrapod"
type = "80t"
rigid = {rigid}
position = [0.0, 0.0, {{z}}]
velocity = [0.0, 0.0, -3.132]
[[planes]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
"#
    );
    let (_, b) = scene_above_floor(&t, 1e-3);
    let mut e = Engine::<f64>::new(&b.model).unwrap();
    let ke0 = e.energy_estimate().kinetic;
    e.advance_to(1.0).unwrap();
    let ke = e.step_with_energy().unwrap().kinetic;
    let s = e.stats();
    (ke0, ke, s.dt_max, s.steps)
}

#[test]
fn rigid_block_dropped_half_a_metre_comes_to_rest_with_far_fewer_steps() {
    let (ke0, ke, dt_max, steps) = drop(true);
    eprintln!("rigid 80t block: {steps} steps to 1 s (largest dt {dt_max:.2e} s), kinetic energy {ke:.3e} J of {ke0:.3e} J");
    assert!(ke < 1e-6 * ke0, "still moving: {ke} J");
    // A bonded 80t block of the same resolution steps at about 1.3e-5 s (elastic limit of its
    // bonds); the rigid one only has to resolve its contacts.
    assert!(steps < 20_000, "{steps} steps");
    assert!(dt_max > 10.0 * 1.3e-5);
}
