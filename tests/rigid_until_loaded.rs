//! Rigid until loaded (`deform_at`): a block is a rigid clump with dormant bonds until the
//! contact and load forces on it exceed a fraction of the force that cracks a leg, then bonded
//! concrete starting unstressed from where the rigid body put it.
//!
//! Checked against the same block deformable throughout: in free fall the two are the same
//! motion (uniform gravity stresses nothing), so they must agree to rounding up to the first
//! contact; through an impact the released block must bounce, rotate and crack as the
//! deformable one does within stated tolerances. And after many revolutions as a rigid body
//! the bonds must start unstressed (a spinning block released late neither gains energy nor
//! cracks).

mod common;
use breakwater::engine::Engine;
use breakwater::engine::{Mutate, Query, Step};
use common::{scene, scene_above_floor};

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// An 80t tetrapod of `particles` particles landing on the floor at 3.15 m/s (a 0.5 m drop),
/// full concrete law, tilted so that one leg tip lands first.
fn drop_template(deform_at: Option<f64>) -> String {
    let extra = deform_at.map_or(String::new(), |f| format!("deform_at = {f}\n"));
    format!(
        "[effects]\nbonds = \"fracture\"\n[[bodies]]\nshape = \"tetrapod\"\ntype = \"80t\"\nparticles = 120\n\
         axis = [1.0, 0.3, 0.0]\nangle_deg = 25.0\nposition = [0.0, 0.0, {{z}}]\nvelocity = [0.0, 0.0, -3.132]\n{extra}\
         [[planes]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n"
    )
}

struct DropRun {
    engine: Engine<f64>,
    /// Positions at 0.2 ms (before any contact).
    x_early: Vec<[f64; 3]>,
    /// The block's rotation from its start (best fit of its particles), unit quaternion.
    rotation: [f64; 4],
    wall: f64,
}

fn run_drop(deform_at: Option<f64>, end: f64) -> DropRun {
    let (_, b) = scene_above_floor(&drop_template(deform_at), 2e-3);
    let mut e = Engine::<f64>::new(&b.model).unwrap();
    let t0 = std::time::Instant::now();
    e.advance_to(2e-4).unwrap();
    let x_early = e.view().x.to_vec();
    e.advance_to(end).unwrap();
    let frame = breakwater::engine::BlockFrame::new(&b.model, 1);
    let rotation = e.blocks(&frame)[0].orientation;
    DropRun {
        engine: e,
        x_early,
        rotation,
        wall: t0.elapsed().as_secs_f64(),
    }
}

fn centroid_and_velocity(e: &Engine<f64>) -> ([f64; 3], [f64; 3]) {
    let s = e.view();
    let (mut c, mut v, mut m) = ([0.0; 3], [0.0; 3], 0.0);
    for i in 0..s.x.len() {
        m += s.mass[i];
        for k in 0..3 {
            c[k] += s.mass[i] * s.x[i][k];
            v[k] += s.mass[i] * s.v[i][k];
        }
    }
    (c.map(|a| a / m), v.map(|a| a / m))
}

/// The drop: rigid until the landing loads it, against deformable throughout.
#[test]
fn a_block_released_at_landing_bounces_and_cracks_like_a_deformable_one() {
    let end = 0.1;
    let a = run_drop(Some(0.05), end);
    let d = run_drop(None, end);
    let released = a.engine.clump_releases();
    assert_eq!(released.len(), 1);
    let t_rel = released[0].expect("the landing loads the block past 5 % of its crack force");
    // Free fall is the same motion either way: agreement to rounding before the contact.
    let dx = a
        .x_early
        .iter()
        .zip(&d.x_early)
        .map(|(p, q)| norm([p[0] - q[0], p[1] - q[1], p[2] - q[2]]))
        .fold(0.0, f64::max);
    let (ca, va) = centroid_and_velocity(&a.engine);
    let (cd, vd) = centroid_and_velocity(&d.engine);
    let (fa, fd) = (a.engine.bond_counts().0, d.engine.bond_counts().0);
    let dz = (ca[2] - cd[2]).abs();
    let dv = norm([va[0] - vd[0], va[1] - vd[1], va[2] - vd[2]]);
    // Angles of the two rotations and of the one between them.
    let angle = |q: [f64; 4]| 2.0 * q[0].abs().min(1.0).acos();
    let (qa, qd) = (a.rotation, d.rotation);
    let between = qa[0] * qd[0] + qa[1] * qd[1] + qa[2] * qd[2] + qa[3] * qd[3];
    let d_angle = angle([between, 0.0, 0.0, 0.0]);
    eprintln!(
        "released at {t_rel:.5} s; before contact max |dx| {dx:.2e} m; at {end} s: centroid z {:.5} vs {:.5} m (|d| {dz:.2e}), velocity {va:.4?} vs {vd:.4?} m/s (|d| {dv:.3e}), rotated {:.3} vs {:.3} deg (apart {:.3} deg), failed bonds {fa} vs {fd}; steps {} vs {} (dt limited by {:?} vs {:?}), wall {:.2} vs {:.2} s",
        ca[2], cd[2], angle(qa).to_degrees(), angle(qd).to_degrees(), d_angle.to_degrees(), a.engine.stats().steps, d.engine.stats().steps,
        a.engine.stats().limited_by, d.engine.stats().limited_by, a.wall, d.wall
    );
    assert!(dx < 1e-9, "free fall differs by {dx} m");
    assert!(t_rel > 2e-4 && t_rel < 2e-3, "released at {t_rel} s");
    // Through the impact: the block's velocity within 2 % of the landing speed, its centroid
    // within 1 mm, its rotation within 0.1 degree, failed bonds within 20 % (or 3).
    assert!(dv < 0.02 * 3.15, "velocity differs by {dv} m/s");
    assert!(dz < 1e-3, "centroid differs by {dz} m");
    assert!(
        d_angle.to_degrees() < 0.1,
        "rotations differ by {d_angle} rad"
    );
    let tol = (0.2 * fd as f64).max(3.0);
    assert!(
        (fa as f64 - fd as f64).abs() <= tol,
        "failed bonds {fa} vs {fd}"
    );
}

/// Many revolutions as a rigid body, then a release: the bonds start unstressed, and the block
/// spins on deformable without gaining energy or cracking.
#[test]
fn a_block_released_after_ten_revolutions_starts_unstressed() {
    let text = r#"
[effects]
gravity = false
contacts = false
bonds = "fracture"
[time]
dt_max = 2e-4
[[bodies]]
shape = "tetrapod"
type = "80t"
particles = 120
deform_at = 1e-6
position = [1.0, 2.0, 3.0]
velocity = [0.5, 0.0, 0.0]
angular_velocity = [1.0, 2.0, 3.0]
"#;
    let (_, b) = scene(text);
    let mut e = Engine::<f64>::new(&b.model).unwrap();
    // Ten revolutions about the tumbling axis (|omega| = 3.74 rad/s).
    let t_rigid = 10.0 * 2.0 * std::f64::consts::PI / 3.742;
    e.advance_to(t_rigid).unwrap();
    assert_eq!(e.clump_releases(), vec![None], "nothing loads it");
    let before = e.step_with_energy().unwrap();
    let (p0, l0) = e.momentum();
    // A push of 17 N (the release force is about 2 N) on one particle releases it at the end
    // of the next step; the push is taken away at once.
    let n = e.n_particles();
    let mut f = vec![[0.0; 3]; n];
    f[0] = [10.0, 10.0, 10.0];
    e.set_external_forces(&f).unwrap();
    e.step().unwrap();
    e.set_external_forces(&vec![[0.0; 3]; n]).unwrap();
    let t_rel = e.clump_releases()[0].expect("released by the push");
    let after = e.step_with_energy().unwrap();
    let (p1, l1) = e.momentum();
    // One more revolution deformable.
    e.advance_to(t_rel + 2.0 * std::f64::consts::PI / 3.742)
        .unwrap();
    let end = e.step_with_energy().unwrap();
    let ke = before.kinetic;
    let dp = norm([p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]]) / norm(p0);
    let dl = norm([l1[0] - l0[0], l1[1] - l0[1], l1[2] - l0[2]]) / norm(l0);
    let drift = (end.total() - end.external_work - (after.total() - after.external_work)) / ke;
    eprintln!(
        "after {:.1} s rigid (dt {:.1e}): released at {t_rel:.4} s; bond energy just after {:.3e} J of kinetic {ke:.4e} J; |dP|/P {dp:.1e}, |dL|/L {dl:.1e}; one revolution deformable: energy drift {drift:.2e} of E_k, failed bonds {}; {} steps",
        t_rigid,
        e.stats().dt_max,
        after.bond_elastic,
        e.bond_counts().0,
        e.stats().steps
    );
    // Unstressed: the centrifugal stretch of a spinning block is what bond energy there is.
    assert!(after.bond_elastic < 1e-6 * ke, "bonds stressed at release");
    // The push's impulse (17 N for one step) is below 1e-7 of either.
    assert!(dp < 1e-6 && dl < 1e-5);
    assert!(drift.abs() < 1e-4, "energy drift {drift}");
    assert!(end.bond_elastic < 1e-4 * ke);
    assert_eq!(e.bond_counts().0, 0);
}

/// Checkpoints carry the release: a snapshot from before the release, restored into the engine
/// that has since released the block, and one from after it, restored into a fresh engine, both
/// continue bit for bit.
#[test]
fn checkpoints_before_and_after_the_release_continue_bit_for_bit() {
    let (_, b) = scene_above_floor(&drop_template(Some(0.05)), 2e-3);
    let mut e = Engine::<f64>::new(&b.model).unwrap();
    e.advance_to(5e-4).unwrap();
    assert_eq!(e.clump_releases(), vec![None]);
    let before = e.snapshot();
    e.advance_to(2e-3).unwrap();
    assert!(e.clump_releases()[0].is_some());
    let after = e.snapshot();
    e.advance_to(4e-3).unwrap();
    let reference = e.view().x.to_vec();
    let failed = e.bond_counts();
    // Back to before the release, in the released engine.
    e.restore(before).unwrap();
    assert_eq!(e.clump_releases(), vec![None]);
    // The same landing times as the reference (a landing shortens a step).
    e.advance_to(2e-3).unwrap();
    e.advance_to(4e-3).unwrap();
    assert_eq!(e.view().x.to_vec(), reference);
    assert_eq!(e.bond_counts(), failed);
    // After the release, in a fresh engine.
    let mut f = Engine::<f64>::new(&b.model).unwrap();
    f.restore(after).unwrap();
    assert!(f.clump_releases()[0].is_some());
    f.advance_to(4e-3).unwrap();
    assert_eq!(f.view().x.to_vec(), reference);
    assert_eq!(f.bond_counts(), failed);
}

/// A small breakwater (three 5t blocks of 40 particles before a wall of 599 particles) under
/// the first 0.25 s of a 0.5 s Goda pulse of H = 4 m on the blocks at full pressure
/// (armour_factor 1; H = 3 m and a 1 s pulse before 2026-12-24: since a rigid clump's kinetic
/// energy is counted once, the packing settles them into a layer that wave moves by 0.034
/// deg, under the comparison's 0.05 deg tolerance, where this one turns them 0.8 deg): with
/// `deform_at = 0.5` the blocks start rigid (the packed layer loads none past half its leg's
/// crack force) and the wave releases them; failed bonds, every block's motion, the caisson's
/// reaction and the wall's load agree with the all-deformable run within the tolerances of
/// `studies::fidelity`.
#[test]
fn a_small_breakwater_rigid_until_loaded_moves_like_the_deformable_one() {
    let text = r#"
title = "small breakwater: rigid until loaded against deformable"
seed = 3
[time]
end = 0.25
output_interval = 0.05
[effects]
gravity = true
contacts = true
bonds = "fracture"
[breakwater]
block_type = "5t"
block_particles = 40
tiers = 2
crown_columns = 1
width = 4.5
wall_thickness = 0.6
wall_diameter = 0.3
support_width = 0.3
[wave]
armour_factor = 1.0
loading = 0.5
[wave.goda]
hd = 4.0
t = 8.0
h = 5.0
h_prime = 3.0
d = 2.5
hc = 1.5
"#;
    let scene = breakwater::scene::parse(text, "small.toml").unwrap();
    let raw = breakwater::studies::breakwater::unexpanded(&scene);
    let dir = std::env::temp_dir().join(format!("bw-fidelity-test-{}", std::process::id()));
    let opts = breakwater::driver::RunOptions {
        precision: breakwater::driver::Precision::F64,
        threads: 2,
        out: None,
        progress: false,
        backend: breakwater::engine::Backend::Cpu,
        checkpoint_every: None,
        stop: None,
        scene_text: text.into(),
        scene_file: "small.toml".into(),
        overwrite: false,
    };
    let run = |deform_at: Option<f64>, name: &str| {
        let mut s = raw.clone();
        s.breakwater.as_mut().unwrap().deform_at = deform_at;
        breakwater::studies::breakwater::realisation(&s, "small.toml", 3, &dir.join(name), &opts)
            .unwrap()
    };
    let reference = run(None, "deformable");
    let adaptive = run(Some(0.5), "adaptive");
    let cmp = breakwater::studies::fidelity::Comparison::of(&reference, &adaptive).unwrap();
    eprint!("{}", cmp.table());
    let when: Vec<Option<f64>> = adaptive.blocks.iter().map(|b| b.deformable_from).collect();
    eprintln!(
        "released at {when:?}; run {:.1} s deformable, {:.1} s rigid until loaded",
        reference.seconds.1, adaptive.seconds.1
    );
    // Every block starts rigid; the wave releases at least two within the 0.25 s.
    assert!(when.iter().all(|t| t.is_none_or(|t| t > 0.01)), "{when:?}");
    assert!(when.iter().filter(|t| t.is_some()).count() >= 2, "{when:?}");
    assert!(
        reference
            .blocks
            .iter()
            .all(|b| b.deformable_from == Some(0.0)),
        "the reference is deformable throughout"
    );
    assert_eq!(cmp.excesses(), vec![], "beyond tolerance");
    // The blocks did move: the comparison is not of two states at rest.
    assert!(reference.blocks.iter().any(|b| b.max_rotation_deg > 0.2));
    // Neither run creates energy.
    assert!(reference.energy_dissipated > 0.0 && adaptive.energy_dissipated > 0.0);
    std::fs::remove_dir_all(&dir).ok();
}
