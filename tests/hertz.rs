//! Two spheres head-on with the eq 1 stiffness: Hertz theory without damping, and the rebound
//! with eq 3 damping against an independent RK4 integration of the same law.

mod common;
use breakwater::engine::Simulator;
use breakwater::engine::{BondMode, DtControl, Effects, Engine};
use breakwater::physics::contact::{hertz_kn, normal_damping, ContactLaw};
use common::*;

const E: f64 = 90e9;
const NU: f64 = 0.2;
const R: f64 = 0.1;
const M: f64 = 10.0;
const V: f64 = 2.0; // closing speed

fn law(zeta: f64) -> ContactLaw<f64> {
    ContactLaw {
        e: E,
        nu: NU,
        mu: 0.0,
        zeta,
    }
}

/// Hertz: m* = m/2, R* = r/2, E* = E / (2 (1 - nu^2)).
fn hertz() -> (f64, f64, f64) {
    let (m_s, r_s, e_s) = (M / 2.0, R / 2.0, E / (2.0 * (1.0 - NU * NU)));
    let d_max = (15.0 * m_s * V * V / (16.0 * e_s * r_s.sqrt())).powf(0.4);
    let f_max = 4.0 / 3.0 * e_s * r_s.sqrt() * d_max.powf(1.5);
    // t_c = 2 (d_max / v) * integral_0^1 dx / sqrt(1 - x^(5/2)) = 2.94327 d_max / v, the integral
    // being sqrt(pi) Gamma(7/5) / Gamma(9/10) = 1.471636.
    let t_c = 2.0 * 1.471636 * d_max / V;
    (d_max, f_max, t_c)
}

/// Runs the collision; returns (peak force, contact duration, rebound speed ratio).
fn collide(zeta: f64, dt: f64) -> (f64, f64, f64) {
    let gap = 1e-6;
    let p0 = particle([-R - gap, 0.0, 0.0], [V / 2.0, 0.0, 0.0], R, M);
    let p1 = particle([R + gap, 0.0, 0.0], [-V / 2.0, 0.0, 0.0], R, M);
    let m = model(
        vec![p0, p1],
        law(zeta),
        Effects {
            gravity: false,
            contacts: true,
            bonds: BondMode::None,
        },
        DtControl::Fixed(dt),
    );
    let mut e = Engine::<f64>::new(&m).unwrap();
    let (mut f_peak, mut steps_in_contact, mut touched) = (0.0f64, 0u64, false);
    for _ in 0..200_000 {
        e.step().unwrap();
        let f = e.state().force[0][0].abs();
        if f > 0.0 {
            touched = true;
            steps_in_contact += 1;
            f_peak = f_peak.max(f);
        } else if touched {
            break;
        }
    }
    assert!(touched, "the spheres never met");
    let s = e.state();
    let rebound = (s.v[1][0] - s.v[0][0]) / V;
    (f_peak, steps_in_contact as f64 * dt, rebound)
}

#[test]
fn undamped_head_on_matches_hertz_peak_force_and_duration_within_0_1_percent() {
    let (_, f_max, t_c) = hertz();
    let (f, t, e) = collide(0.0, t_c / 4000.0);
    eprintln!(
        "peak force {f:.6e} N (Hertz {f_max:.6e}), duration {t:.6e} s (Hertz {t_c:.6e}), e {e:.6}"
    );
    assert!(
        (f / f_max - 1.0).abs() < 1e-3,
        "peak force {f} vs Hertz {f_max}"
    );
    assert!((t / t_c - 1.0).abs() < 1e-3, "duration {t} vs Hertz {t_c}");
    // Elastic: they leave as fast as they came.
    assert!((e - 1.0).abs() < 1e-3, "restitution {e}");
}

/// Independent reference: RK4 on m* d'' = -(k_n(d) d + c_n(d) d'), force clamped at zero, from
/// d = 0, d' = V until d returns to 0; returns the rebound speed ratio.
fn rk4_restitution(zeta: f64) -> f64 {
    let m_s = M / 2.0;
    let r_s = R / 2.0;
    let acc = |d: f64, v: f64| -> f64 {
        if d <= 0.0 {
            return 0.0;
        }
        let k = hertz_kn(E, NU, d, r_s);
        let f = (k * d + normal_damping(zeta, m_s, k) * v).max(0.0);
        -f / m_s
    };
    let (_, _, t_c) = hertz();
    let h = t_c / 200_000.0;
    let (mut d, mut v) = (0.0f64, V);
    loop {
        let (k1d, k1v) = (v, acc(d, v));
        let (k2d, k2v) = (v + 0.5 * h * k1v, acc(d + 0.5 * h * k1d, v + 0.5 * h * k1v));
        let (k3d, k3v) = (v + 0.5 * h * k2v, acc(d + 0.5 * h * k2d, v + 0.5 * h * k2v));
        let (k4d, k4v) = (v + h * k3v, acc(d + h * k3d, v + h * k3v));
        d += h / 6.0 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d);
        v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if d <= 0.0 && v < 0.0 {
            return -v / V;
        }
    }
}

#[test]
fn damped_rebound_matches_the_damping_ratio() {
    let (_, _, t_c) = hertz();
    let mut last = 1.0;
    for zeta in [0.05, 0.2, 0.5, 1.0] {
        let (_, _, e) = collide(zeta, t_c / 4000.0);
        let e_ref = rk4_restitution(zeta);
        eprintln!("zeta {zeta}: restitution engine {e:.5}, RK4 {e_ref:.5}");
        assert!(e < last, "restitution must fall as damping rises");
        last = e;
        assert!(
            (e - e_ref).abs() < 0.01 * e_ref.max(0.05),
            "zeta {zeta}: engine {e}, RK4 {e_ref}"
        );
    }
}
