//! f32 against f64 on the same cases, with the tolerances f32 can hold.
//!
//! f32 has a 6e-8 unit roundoff. Positions of a few metres then resolve about 2e-7 m, which is
//! 0.7 % of the tensile peak displacement q_t = 2.9e-5 m of an 80t block's bonds: f32 follows
//! the rigid motion and the contact response closely but resolves bond strains only to a few
//! parts in a thousand of q_t, so failure sets differ at the margin. Worse, a drift v dt below
//! half an ulp of the position is rounded away (or up) every step: f32 cannot follow motions
//! slower than about ulp(x) / dt. The bond test shows both regimes.

use crate::common;
use breakwater::engine::{BondMode, DtControl, Effects, Engine, Model};
use breakwater::engine::{Query, Step};
use breakwater::physics::bond::BondParams;
use breakwater::physics::contact::ContactLaw;
use breakwater::real::Real;
use common::*;

fn centroid<T: Real>(e: &Engine<T>) -> [f64; 3] {
    let s = e.state();
    let mut c = [0.0; 3];
    let mut m = 0.0;
    for i in 0..s.x.len() {
        for (ck, xk) in c.iter_mut().zip(s.x[i]) {
            *ck += s.mass[i].f64() * xk.f64();
        }
        m += s.mass[i].f64();
    }
    c.map(|x| x / m)
}

fn hertz_model() -> Model {
    let law = ContactLaw {
        e: 90e9,
        nu: 0.2,
        mu: 0.0,
        zeta: 0.2,
        r_ref: 0.0,
    };
    let p0 = particle([-0.1 - 1e-6, 0.0, 0.0], [1.0, 0.0, 0.0], 0.1, 10.0);
    let p1 = particle([0.1 + 1e-6, 0.0, 0.0], [-1.0, 0.0, 0.0], 0.1, 10.0);
    model(
        vec![p0, p1],
        law,
        Effects {
            gravity: false,
            contacts: true,
            bonds: BondMode::None,
        },
        DtControl::Fixed(1e-7),
    )
}

fn peak_and_rebound<T: Real>(m: &Model) -> (f64, f64) {
    let mut e = Engine::<T>::new(m).unwrap();
    let mut peak = 0.0f64;
    for _ in 0..20_000 {
        e.step().unwrap();
        peak = peak.max(e.state().force[0][0].f64().abs());
    }
    let s = e.state();
    (peak, (s.v[1][0] - s.v[0][0]).f64() / 2.0)
}

#[test]
fn hertz_collision_f32_within_1e_3_of_f64() {
    let m = hertz_model();
    let (f64p, f64e) = peak_and_rebound::<f64>(&m);
    let (f32p, f32e) = peak_and_rebound::<f32>(&m);
    eprintln!("peak force f64 {f64p:.7e} f32 {f32p:.7e}; rebound f64 {f64e:.7} f32 {f32e:.7}");
    // Each drift (1e-7 m) is 13 ulps of x = 0.1 m in f32: a few per cent roundoff per drift.
    assert!((f32p / f64p - 1.0).abs() < 1e-3);
    assert!((f32e - f64e).abs() < 1e-3);
}

fn bond_force_difference(u: f64) -> f64 {
    let (m, _) = bond_pair([u, 0.0, 0.0], 1.0);
    let p: BondParams<f64> = m.bond_classes[0];
    let mut a = Engine::<f64>::new(&m).unwrap();
    let mut b = Engine::<f32>::new(&m).unwrap();
    let mut worst = 0.0f64;
    // Pull to 2 q_t (1e-6 s steps).
    let steps = (2.0 * p.q_t / (u * 1e-6)) as usize;
    for _ in 0..steps {
        a.step().unwrap();
        b.step().unwrap();
        let (fa, fb) = (a.state().force[0][0], b.state().force[0][0].f64());
        worst = worst.max((fa - fb).abs() / p.f_t);
    }
    worst
}

#[test]
fn bond_law_f32_within_5_percent_of_f_t_when_steps_span_many_ulps() {
    // 5e-7 m per step: 17 ulps of x = 0.4 m in f32.
    let fast = bond_force_difference(0.5);
    // 2e-8 m per step: below one ulp (3e-8 m); f32 rounds every drift up to a whole ulp.
    let slow = bond_force_difference(0.02);
    eprintln!("bond force f32 vs f64, worst difference: {fast:.3e} f_t at 17 ulp/step, {slow:.3e} f_t at 0.7 ulp/step");
    // Rounding each drift to whole ulps biases the motion by up to 0.5 / 17 = 3 %.
    assert!(fast < 5e-2);
    assert!(slow > fast, "sub-ulp drifts are where f32 fails");
}

fn drop_scene(bonds: &str) -> breakwater::setup::Built {
    scene_above_floor(&drop_80t_template(bonds, 3.132, ""), 1e-3).1
}

#[test]
fn drop_trajectory_f32_within_1_mm_of_f64() {
    let b = drop_scene("elastic");
    let mut a = Engine::<f64>::new(&b.model).unwrap();
    let mut c = Engine::<f32>::new(&b.model).unwrap();
    let mut worst = 0.0f64;
    for k in 1..=50 {
        let t = k as f64 * 0.004;
        a.advance_to(t).unwrap();
        c.advance_to(t).unwrap();
        let (x, y) = (centroid(&a), centroid(&c));
        let d = ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2)).sqrt();
        worst = worst.max(d);
    }
    eprintln!(
        "elastic drop over 0.2 s (impact and bounce): centroid f32 vs f64 worst {worst:.3e} m"
    );
    assert!(worst < 1e-3);
}

/// The failed sets differ at the margin: f32 fails 12.5 % more bonds than f64 here and breaks
/// 10.4 % more (with the fracture-energy softening; 11 % and 1 % with eq 5 as printed): its
/// rounding noise in the bond displacements pushes bonds near the envelope over it, and a bond
/// on the softening branch no longer recovers. Bound: 15 % for both.
#[test]
fn fracture_drop_f32_failures_within_15_percent_of_f64() {
    let b = drop_scene("fracture");
    let mut a = Engine::<f64>::new(&b.model).unwrap();
    let mut c = Engine::<f32>::new(&b.model).unwrap();
    a.advance_to(0.01).unwrap();
    c.advance_to(0.01).unwrap();
    let (fa, ba) = a.bond_counts();
    let (fc, bc) = c.bond_counts();
    let (x, y) = (centroid(&a), centroid(&c));
    let d = ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2)).sqrt();
    eprintln!("fracture drop to 10 ms: failed f64 {fa} f32 {fc}, broken f64 {ba} f32 {bc}, centroid difference {d:.3e} m");
    assert!(fa > 0);
    assert!((fa as f64 - fc as f64).abs() <= 0.15 * fa as f64);
    assert!((ba as f64 - bc as f64).abs() <= 0.15 * ba.max(10) as f64);
    assert!(d < 1e-3);
}
