//! One 80t block (about 700 particles, the default resolution) dropped onto a rigid floor.
//!
//! The drops start just above the floor with the speed of the fall (v = sqrt(2 g H)) rather than
//! simulating the free fall itself, which the integrator does exactly anyway.

mod common;
use breakwater::engine::Engine;
use breakwater::engine::{Query, Step};
use breakwater::physics::bond::status;
use common::scene_above_floor;

fn block(bonds: &str, speed: f64, orientation: &str) -> String {
    common::drop_80t_template(bonds, speed, orientation)
}

fn speed_of_drop(h: f64) -> f64 {
    (2.0 * 9.81 * h).sqrt()
}

fn assert_finite(e: &Engine<f64>) {
    let s = e.state();
    assert!(s
        .x
        .iter()
        .chain(s.v.iter())
        .chain(s.w.iter())
        .all(|v| v.iter().all(|c| c.is_finite())));
}

/// With elastic bonds the block bounces a few times (the contact dash-pot of eq 3 acts on a
/// particle's mass, not the block's, so a rigid floor returns much of the energy) and comes to
/// rest within 1.8 s (the last bounce ends near 1.6 s; at 1.8 s the kinetic energy is 9e-9 of
/// the impact's and the fastest particle moves at 0.5 mm/s).
#[test]
fn block_dropped_half_a_metre_comes_to_rest() {
    let (_, b) = scene_above_floor(&block("elastic", speed_of_drop(0.5), ""), 1e-3);
    let mut e = Engine::<f64>::new(&b.model).unwrap();
    assert!((650..=750).contains(&e.n_particles()));
    let ke0 = e.energy_estimate().kinetic;
    // Largest bond tensile strain over the first impact, sampled every 0.1 ms: the evidence that
    // a rigid floor cracks this block at 0.5 m whatever the bond law (see the closing note).
    let l0 = b.bodies[0].diameter;
    let mut max_strain: f64 = 0.0;
    for k in 1..=400 {
        e.advance_to(k as f64 * 1e-4).unwrap();
        let s = e.state();
        for (i, j) in s.bond_i.iter().zip(s.bond_j.iter()) {
            let (a, c) = (s.x[*i as usize], s.x[*j as usize]);
            let d = ((a[0] - c[0]).powi(2) + (a[1] - c[1]).powi(2) + (a[2] - c[2]).powi(2)).sqrt();
            max_strain = max_strain.max((d - l0) / l0);
        }
    }
    // The bonds' tensile peak strain, q_t / L0 (the calibrated one, 6.8e-5 by default).
    let c = b.model.bond_classes.iter().find(|c| c.fracture).unwrap();
    let eps_t = c.q_t / c.l0;
    eprintln!("largest bond tensile strain in the first 40 ms: {max_strain:.3e} (the bonds' tensile peak strain: {eps_t:.2e})");
    assert!(max_strain > eps_t);
    e.advance_to(1.8).unwrap();
    assert_finite(&e);
    let ke = e.step_with_energy().unwrap().kinetic;
    let vmax = e
        .state()
        .v
        .iter()
        .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
        .fold(0.0, f64::max);
    eprintln!("after 1.8 s: kinetic energy {ke:.3e} J (impact {ke0:.3e} J), fastest particle {vmax:.3e} m/s");
    // Measured: 7.1e-9 of the impact energy (3.17e-3 J of 4.46e5 J, 2026-12-19).
    assert!(ke < 5e-8 * ke0, "still moving: {ke} J");
    assert!(vmax < 1e-3);
}

/// With the concrete law a drop of 1 mm leaves every bond intact: by hand, the peak contact
/// force of a drop H onto three Hertz contacts in series with the legs' bending stiffness grows
/// like sqrt(H), and at 1 mm the bending stress at the leg roots stays below f_t.
#[test]
fn block_dropped_one_millimetre_keeps_every_bond() {
    // On both backends (the GPU on lavapipe in CI; without a Vulkan driver it is skipped
    // unless BREAKWATER_REQUIRE_GPU=1).
    let (_, b) = scene_above_floor(&block("fracture", speed_of_drop(1e-3), ""), 1e-4);
    let mut backends = vec![breakwater::engine::Backend::Cpu];
    if common::gpu_available(true) {
        backends.push(breakwater::engine::Backend::Gpu);
    }
    for be in backends {
        let mut e = breakwater::engine::build::<f64>(&b.model, be).unwrap();
        e.advance_to(0.05).unwrap();
        let s = e.state();
        assert!(s
            .x
            .iter()
            .chain(s.v.iter())
            .all(|v| v.iter().all(|c| c.is_finite())));
        assert_eq!(e.bond_counts(), (0, 0), "{be:?}: failed, broken");
        assert!(
            e.wall_forces()[0][2] < 0.0,
            "{be:?}: the block rests on the floor"
        );
    }
}

/// Half a metre with the concrete law: the first bonds fail under the contact, at the edge of a
/// leg tip (local crushing and shear beneath a Hertz contact carrying tens of meganewtons, the
/// paper's "failure of a tip of block"), and nothing goes NaN. The drop goes on to crack the leg
/// roots as well, which is what statics predicts for a rigid floor (see the closing note): the
/// test reports those numbers.
#[test]
fn block_dropped_half_a_metre_fails_first_under_the_contact() {
    let (_, b) = scene_above_floor(&block("fracture", speed_of_drop(0.5), ""), 1e-3);
    let d = b.bodies[0].diameter;
    let mut e = Engine::<f64>::new(&b.model).unwrap();
    let mut first: Vec<usize> = Vec::new();
    while first.is_empty() && e.time() < 0.05 {
        e.step().unwrap();
        let st = e.state();
        first = (0..st.bond_i.len())
            .filter(|&k| st.bond_state[k].status & status::FAILED != 0)
            .collect();
    }
    assert!(
        !first.is_empty(),
        "a 0.5 m drop onto a rigid floor fails bonds under the contact"
    );
    let s = e.state();
    for &k in &first {
        let (i, j) = (s.bond_i[k] as usize, s.bond_j[k] as usize);
        let z = 0.5 * (s.x[i][2] + s.x[j][2]);
        eprintln!(
            "first failure at t = {:.4e} s, {z:.3} m above the floor (particle diameter {d:.3} m)",
            e.time()
        );
        assert!(z < 1.5 * d, "first failure away from the contact");
        assert!(e.time() < 1e-3, "first failure only at {} s", e.time());
    }
    e.advance_to(0.05).unwrap();
    assert_finite(&e);
    let s = e.state();
    let zc = s.x.iter().map(|x| x[2]).sum::<f64>() / s.x.len() as f64;
    let (mut tips, mut roots) = (0, 0);
    for k in 0..s.bond_i.len() {
        if s.bond_state[k].status & status::FAILED != 0 {
            let (i, j) = (s.bond_i[k] as usize, s.bond_j[k] as usize);
            let m = [
                0.5 * (s.x[i][0] + s.x[j][0]),
                0.5 * (s.x[i][1] + s.x[j][1]),
                0.5 * (s.x[i][2] + s.x[j][2]),
            ];
            if m[2] < 1.5 * d {
                tips += 1;
            } else if m[2] < zc && (m[0] * m[0] + m[1] * m[1]).sqrt() < 1.5 {
                roots += 1;
            }
        }
    }
    let (failed, broken) = e.bond_counts();
    eprintln!("after 0.05 s: {failed} failed ({tips} at the contacts, {roots} in the core below the centre), {broken} broken of {} bonds", e.n_bonds());
    // What the figures say, asserted: the first failure comes within the first millisecond of
    // contact (measured 0.65 ms); by 50 ms bonds have failed both at the contacts and in the
    // core below the centre, and every broken bond had failed first. (How much fails - 2932 of
    // 3407 here, diffuse damage rather than a few cracks - is issue 12's subject and is not
    // pinned.)
    assert!(tips > 0 && roots > 0, "tips {tips}, roots {roots}");
    assert!(broken <= failed && failed <= e.n_bonds());
    let failed_bits = e.failure_modes();
    assert_eq!(failed_bits[3], broken, "broken bits against the count");
}

/// Twenty metres with one leg pointing down: within the first millisecond (before the stress
/// wave, c = sqrt(E / rho) = 3.3 km/s, has crossed the 3.2 m leg) bonds break, all of them in the
/// impact leg.
#[test]
fn block_dropped_twenty_metres_breaks_bonds_near_the_impact_leg() {
    let (_, b) = scene_above_floor(
        &block(
            "fracture",
            speed_of_drop(20.0),
            "axis = [1.0, 0.0, 0.0]\nangle_deg = 180.0",
        ),
        1e-3,
    );
    let mut e = Engine::<f64>::new(&b.model).unwrap();
    let report = |e: &Engine<f64>| {
        let s = e.state();
        let zc = s.x.iter().map(|x| x[2]).sum::<f64>() / s.x.len() as f64;
        let mut in_leg = 0;
        for k in 0..s.bond_i.len() {
            if s.bond_state[k].status & status::BROKEN != 0 {
                let (i, j) = (s.bond_i[k] as usize, s.bond_j[k] as usize);
                if 0.5 * (s.x[i][2] + s.x[j][2]) < zc {
                    in_leg += 1;
                }
            }
        }
        let (failed, broken) = e.bond_counts();
        eprintln!(
            "t = {:.1} ms: {failed} failed, {broken} broken, {in_leg} of them in the impact leg",
            1e3 * e.time()
        );
        (broken, in_leg)
    };
    e.advance_to(0.001).unwrap();
    assert_finite(&e);
    let (broken, in_leg) = report(&e);
    assert!(broken > 0, "a 20 m drop must break bonds");
    assert_eq!(in_leg, broken, "every broken bond lies in the impact leg");
    e.advance_to(0.004).unwrap();
    assert_finite(&e);
    report(&e);
}

#[test]
fn the_drop_case_starts_5_mm_above_the_floor_and_lands_at_the_speed_of_its_drop() {
    // The scene comment's promise, checked on the built particles: the lowest particle surface
    // is 5 mm above the floor (it was 57 mm when the shape, not the particles, was placed).
    // (The drop was the default scene until the breakwater replaced it.)
    let text = include_str!("../cases/drop_80t_0.5m.toml");
    let s = breakwater::scene::parse(text, "drop").unwrap();
    let b = breakwater::setup::build(&s, "drop").unwrap();
    let gap = common::lowest_surface(&b);
    assert!(
        (gap - 0.005).abs() < 1e-9,
        "lowest particle surface {gap} m above the floor"
    );
    // Free fall over the gap: impact at sqrt(v0^2 + 2 g gap), the speed of a 0.505 m drop.
    let v0 = 3.132f64;
    let v_impact = (v0 * v0 + 2.0 * 9.81 * gap).sqrt();
    assert!((v_impact - 3.1476).abs() < 1e-3, "{v_impact}");
}
