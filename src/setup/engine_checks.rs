//! Checks of the CPU force pass on engines built from scenes (here, not in `engine`, because the
//! engine does not know scenes).

use crate::engine::cpu::forces::{force_particles, potential_energy};
use crate::engine::Engine;
use crate::real::Real;

/// A 0.5t block torn apart along x and crushed along z (a velocity field of 20/s each way),
/// so that its bonds pass through compression, tension, the softening past the tensile
/// peak, shear failure and breaking.
fn torn_block<T: Real>() -> Engine<T> {
    let text = r#"
[time]
fixed_dt = 1e-6
[effects]
gravity = false
[[bodies]]
shape = "tetrapod"
type = "0.5t"
particles = 100
position = [0.0, 0.0, 0.0]
"#;
    let s = crate::scene::parse(text, "test.toml").unwrap();
    let b = super::build(&s, "test.toml").unwrap();
    let mut e = Engine::new(&b.model).unwrap();
    for k in 0..e.p.len() {
        let x = e.p.x[k];
        e.p.v[k] = [T::c(20.0) * x[0], T::zero(), T::c(-20.0) * x[2]];
    }
    e
}

/// The bond energy summed inside the bond pass (a record's) equals the separate pass of
/// `potential_energy` after the same update: bitwise in f64, where the pass reuses the
/// force's power of eq 5, and in f32, where it does not. Checked at every step of a tearing
/// that takes bonds through every branch of the law.
fn fused_energy_is_the_separate_pass<T: Real>() {
    let mut e = torn_block::<T>();
    let (mut failed, mut broken) = (0, 0);
    for _ in 0..3000 {
        let (mut one, mut other) = (e.clone(), e.clone());
        let fused = force_particles(&mut one, true).bond_elastic.unwrap();
        force_particles(&mut other, false);
        let separate = potential_energy(&other).bond_elastic;
        assert_eq!(fused.to_bits(), separate.to_bits(), "{fused} vs {separate}");
        e.step_inner(None, false).unwrap();
        failed = e.n_failed;
        broken = e.n_broken;
    }
    // The tearing reached the law's failure branches, not only its elastic start.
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
