//! One bond pulled, pushed and sheared: eqs 5-13 evaluated by hand in the test against the
//! physics functions and against the engine (two kinematic particles, displacement control).

use crate::common;
use breakwater::engine::Engine;
use breakwater::engine::{Query, Step};
use breakwater::physics::bond::{bond_force, status, BondParams};
use breakwater::physics::concrete::{Material, TensionSoftening};
use common::*;

/// The paper's law: eq 5 as printed in tension too.
fn params() -> (BondParams<f64>, Material) {
    let m = Material {
        bond_damping_ratio: 0.0,
        tension_softening: TensionSoftening::Popovics,
        ..Material::default()
    };
    (m.bond_params(0.4, 0.4, 100.0), m)
}

/// Eq 5 written out independently.
fn eq5(q: f64, p: &BondParams<f64>) -> f64 {
    let (fm, qm, n) = if q >= 0.0 {
        (p.f_c, p.q_c, p.n_c)
    } else {
        (p.f_t, p.q_t, p.n_t)
    };
    let x = q / qm;
    fm * x * n / (n - 1.0 + x.abs().powf(n))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Drives the normal displacement from 0 to `q_end` and checks eq 5, the failure and the break.
fn normal_path(q_end: f64) {
    let (p, mat) = params();
    let (q_peak, f_peak, x_break) = if q_end > 0.0 {
        (p.q_c, p.f_c, p.x_break_c)
    } else {
        (p.q_t, p.f_t, p.x_break_t)
    };
    if q_end < 0.0 {
        // In tension the break point is where eq 5 has fallen to break_ratio of the peak.
        assert!(rel(eq5(-x_break * q_peak, &p).abs(), mat.break_ratio * f_peak) < 1e-9);
    } else {
        // In compression it is where the contact's Hertz force (eq 1, two particles of
        // diameter 0.4 m) meets eq 5: a continuous handover to the contact law, past the peak.
        let q = x_break * q_peak;
        let hertz =
            2.0 / 3.0 * mat.contact_e / (1.0 - mat.contact_nu.powi(2)) * (q * 0.1).sqrt() * q;
        assert!(
            rel(hertz, eq5(q, &p)) < 1e-9,
            "Hertz {hertz} vs eq 5 {}",
            eq5(q, &p)
        );
        assert!(x_break > 1.0);
    }
    let (mut qe, mut qsp, mut qsy, mut qtm, mut st) = ([0.0; 3], 0.0, 0.0, 0.0, 0u8);
    let n = 20_000;
    let mut broke_at = None;
    for k in 1..=n {
        let q = q_end * k as f64 / n as f64;
        let f = bond_force(
            &p, q, 0.0, [0.0; 3], &mut qe, &mut qsp, &mut qsy, &mut qtm, &mut 0.0, &mut st,
        );
        let x = q.abs() / q_peak;
        if st & status::BROKEN != 0 {
            broke_at.get_or_insert(x);
            assert_eq!(f.f_n, 0.0);
            continue;
        }
        assert!(
            rel(f.f_n, eq5(q, &p)) < 1e-9,
            "q = {q}: {} vs eq 5 {}",
            f.f_n,
            eq5(q, &p)
        );
        let failed = st & (status::FAILED_TENSION | status::FAILED_COMPRESSION) != 0;
        assert_eq!(
            failed,
            x > 1.0,
            "failure must start exactly past the peak (x = {x})"
        );
        // The force peaks at f_max at the peak displacement.
        assert!(f.f_n.abs() <= f_peak * (1.0 + 1e-12));
    }
    let x = broke_at.expect("the bond must break");
    let step = q_end.abs() / n as f64 / q_peak;
    assert!(
        x >= x_break && x <= x_break + step,
        "broke at {x}, threshold {x_break}"
    );
    eprintln!("{}: peak {f_peak:.4e} N at {q_peak:.4e} m, broken at |q|/q_max = {x:.4} (threshold {x_break:.4})", if q_end > 0.0 { "compression" } else { "tension" });
}

#[test]
fn pulled_bond_follows_eq5_fails_at_qt_and_breaks_at_threshold() {
    let (p, _) = params();
    normal_path(-5.0 * p.q_t);
}

#[test]
fn pushed_bond_follows_eq5_fails_at_qc_and_breaks_at_threshold() {
    let (p, _) = params();
    normal_path(1.2 * p.x_break_c * p.q_c);
}

#[test]
fn eq5_initial_slope_is_the_concrete_modulus() {
    let (p, m) = params();
    let k = m.young * m.bond_area_factor() * 0.4 * 0.4 / 0.4;
    for q in [1e-12, -1e-12] {
        assert!(rel(eq5(q, &p) / q, k) < 1e-6);
    }
    assert!(rel(p.k_n0(), k) < 1e-12);
}

/// Eqs 8-13 written out for a monotonic shear displacement q_s under a constant normal force.
fn eq8_13(q_s: f64, f_n: f64, p: &BondParams<f64>) -> f64 {
    let cap0 = p.c0 + f_n * p.tan_phi0; // alpha = 1
    let q_sy = cap0 / p.k_s;
    if q_s <= q_sy {
        return p.k_s * q_s;
    }
    let alpha = if q_s >= p.q_sf {
        p.alpha_y
    } else {
        1.0 - (1.0 - p.alpha_y) * (q_s - q_sy) / (p.q_sf - q_sy)
    };
    alpha * (p.c0 + f_n * p.tan_phi0)
}

#[test]
fn sheared_bond_follows_eqs_8_to_13_down_to_alpha_y() {
    let (p, _) = params();
    for q_n in [0.0, 0.5 * p.q_c] {
        let f_n = eq5(q_n, &p);
        let (mut qe, mut qsp, mut qsy, mut qtm, mut st) = ([0.0; 3], 0.0, 0.0, 0.0, 0u8);
        let q_end = 1.5 * p.q_sf;
        let n = 50_000;
        let mut reached_residual = false;
        for k in 1..=n {
            let q_s = q_end * k as f64 / n as f64;
            qe[1] += q_end / n as f64; // this step's tangential displacement along y
            let f = bond_force(
                &p, q_n, 0.0, [0.0; 3], &mut qe, &mut qsp, &mut qsy, &mut qtm, &mut 0.0, &mut st,
            );
            assert_eq!(
                st & status::BROKEN,
                0,
                "shear softening leaves the residual, it does not break"
            );
            let expect = eq8_13(q_s, f_n, &p);
            assert!(
                rel(f.f_s[1], expect) < 1e-9,
                "q_s = {q_s}: {} vs eqs 8-13 {expect}",
                f.f_s[1]
            );
            assert_eq!(
                st & status::FAILED_SHEAR != 0,
                q_s > (p.c0 + f_n * p.tan_phi0) / p.k_s
            );
            if q_s >= p.q_sf.max((p.c0 + f_n * p.tan_phi0) / p.k_s) {
                reached_residual = true;
                assert!(rel(f.f_s[1], p.alpha_y * (p.c0 + f_n * p.tan_phi0)) < 1e-9);
            }
        }
        assert!(reached_residual);
    }
}

/// The same laws through the engine: particle 1 driven away from fixed particle 0.
#[test]
fn engine_bond_force_follows_eq5_under_displacement_control() {
    let u = 0.02; // m/s
    let (m, _) = bond_pair([u, 0.0, 0.0], 1.0);
    let p: BondParams<f64> = m.bond_classes[0];
    let mut e = Engine::<f64>::new(&m).unwrap();
    let mut checked = 0;
    while e.state().x[1][0] - 0.4 < 4.0 * p.q_t {
        e.step().unwrap();
        let s = e.state();
        // The force gathered this step was computed at the positions before the move.
        let q = 0.4 - (s.x[1][0] - u * 1e-6);
        if e.is_broken(0) {
            break;
        }
        // Force on the fixed particle 0 is the bond's pull towards 1: -eq5 along +x.
        assert!(
            rel(s.force[0][0], -eq5(q, &p)) < 1e-9,
            "q {q}: {} vs {}",
            s.force[0][0],
            -eq5(q, &p)
        );
        checked += 1;
    }
    assert!(checked > 100);
    assert!(e.is_broken(0), "the bond must break when pulled to 4 q_t");
    let (failed, broken) = e.bond_counts();
    assert_eq!((failed, broken), (1, 1));
}

/// Shear through the engine, particle 1 driven sideways: eqs 8-13 to theta^2 relative. The path
/// differs from the hand formula only by second-order geometry: the bond axis turns by
/// theta = q_s / L, so the spring accumulates u cos(theta) per step (its projection on y is
/// taken out exactly).
#[test]
fn engine_bond_shear_follows_eqs_8_to_13() {
    let u = 0.02;
    // Cohesion only (tan phi_0 = 0): the stretch y^2 / 2L of a sideways move would otherwise
    // shift the Mohr-Coulomb cap; the friction term is checked on the law itself above.
    let (m, _) = bond_pair([0.0, u, 0.0], 0.0);
    let p: BondParams<f64> = m.bond_classes[0];
    let mut e = Engine::<f64>::new(&m).unwrap();
    let mut residual = false;
    for _ in 0..((1.3 * p.q_sf / (u * 1e-6)) as usize) {
        e.step().unwrap();
        let s = e.state();
        let y = s.x[1][1] - u * 1e-6; // position at which the force was computed
        let q_s = y; // the spring holds every drift up to the positions the force used
        let dist = (0.16 + y * y).sqrt();
        let f_n = eq5(0.4 - dist, &p);
        let expect = eq8_13(q_s, f_n, &p);
        let f_y = s.force[0][1];
        // Projected on y the normal force -f_n n adds -f_n y / dist (small): take it out; the
        // shear force, normal to the axis, projects on y with cos(theta) = 0.4 / dist.
        let got = (f_y + f_n * y / dist) * dist / 0.4;
        // The engine's effective shear displacement lies within q_s (1 +- theta^2).
        let theta2 = (q_s / 0.4).powi(2);
        let (a, b) = (
            eq8_13(q_s * (1.0 - theta2), f_n, &p),
            eq8_13(q_s * (1.0 + theta2), f_n, &p),
        );
        let (lo, hi) = (a.min(b).min(expect), a.max(b).max(expect));
        let slack = 1e-9 * expect.abs();
        assert!(
            got >= lo - slack && got <= hi + slack,
            "q_s {q_s}: {got} vs {expect} ({lo}..{hi})"
        );
        residual |= q_s > p.q_sf;
    }
    assert!(residual);
}

/// The default concrete's Mohr-Coulomb envelope, by hand: f'c = 24 MPa, f_t = 0.30 (24 - 8)^(2/3)
/// = 1.905 MPa; sin(phi) = (f'c - f_t) / (f'c + f_t), c = sqrt(f'c f_t) / 2. The envelope
/// reproduces both uniaxial strengths, and at the tension cut-off keeps shear capacity.
#[test]
fn the_default_envelope_passes_through_both_uniaxial_strengths() {
    let m = Material::default();
    let (fc, ft) = (24e6, 0.30 * 16f64.powf(2.0 / 3.0) * 1e6);
    assert!(rel(m.tensile_strength(), ft) < 1e-12 && rel(ft, 1.9049e6) < 1e-4);
    let (c, tan) = (m.cohesion(), m.tan_phi());
    assert!(rel(c, 3.3808e6) < 1e-4, "{c}");
    assert!(rel(tan, 1.6339) < 1e-4, "{tan}");
    let phi = tan.atan();
    assert!(rel(2.0 * c * phi.cos() / (1.0 - phi.sin()), fc) < 1e-12);
    assert!(rel(2.0 * c * phi.cos() / (1.0 + phi.sin()), ft) < 1e-12);
    // 0.27 MPa, 8 % of c.
    assert!(
        rel(c - ft * tan, 0.268e6) < 0.01,
        "shear capacity at the cut-off"
    );
    // fib MC2010 fracture energy 73 f_cm^0.18.
    assert!(rel(m.fracture_energy(), 73.0 * 24f64.powf(0.18)) < 1e-12);
}

/// The fracture-energy softening (the default): eq 5 up to the peak, then a straight line to
/// zero force at q_u, where the bond breaks; the work done on the bond past the peak is
/// f_t (q_u - q_t) / 2, the bond's share g G_f A of the fracture energy, whatever the particle
/// size (bonds of 0.1 and 0.4 m).
#[test]
fn the_softening_dissipates_the_bonds_share_of_g_f_at_any_size() {
    let m = Material {
        bond_damping_ratio: 0.0,
        ..Material::default()
    };
    let share = m.bond_fracture_factor() * m.fracture_energy();
    for d in [0.1, 0.4] {
        let p = m.bond_params(d, d, 100.0);
        let area = m.bond_area_factor() * d * d;
        assert!(rel(p.area, area) < 1e-12);
        let (mut qe, mut qsp, mut qsy, mut qtm, mut st) = ([0.0; 3], 0.0, 0.0, 0.0, 0u8);
        let n = 200_000;
        let q_end = -1.1 * p.q_u;
        let (mut work, mut f_prev, mut broke) = (0.0, 0.0, None);
        for k in 1..=n {
            let q = q_end * k as f64 / n as f64;
            let f = bond_force(
                &p, q, 0.0, [0.0; 3], &mut qe, &mut qsp, &mut qsy, &mut qtm, &mut 0.0, &mut st,
            );
            let u = -q;
            // Trapezoidal work past the peak (tension force is -f_n).
            if u > p.q_t {
                work += 0.5 * (-f.f_n + f_prev) * (-q_end / n as f64);
            }
            f_prev = -f.f_n;
            let want = if u <= p.q_t {
                -eq5(q, &p)
            } else {
                (p.f_t * (p.q_u - u) / (p.q_u - p.q_t)).max(0.0)
            };
            if st & status::BROKEN != 0 {
                broke.get_or_insert(u);
                assert_eq!(f.f_n, 0.0);
                continue;
            }
            assert!(
                (-f.f_n - want).abs() <= 1e-9 * p.f_t,
                "u = {u}: {} vs {want}",
                -f.f_n
            );
        }
        let u_b = broke.expect("breaks at q_u");
        assert!(
            u_b >= p.q_u && u_b <= p.q_u * (1.0 + 2e-5),
            "{u_b} vs {}",
            p.q_u
        );
        assert!(rel(0.5 * p.f_t * (p.q_u - p.q_t), share * area) < 1e-9);
        assert!(
            rel(work, share * area) < 1e-3,
            "work {work} vs {}",
            share * area
        );
    }
}

/// Past the peak a bond unloads along its secant and reloads along it back to the envelope; the
/// energy it holds there is f u / 2 (what it gives back), and its cohesion has fallen with its
/// tensile capacity.
#[test]
fn a_cracked_bond_unloads_along_its_secant_and_loses_cohesion() {
    use breakwater::physics::bond::{bond_energy, cohesion_factor, normal_force};
    let m = Material::default();
    let p = m.bond_params(0.2, 0.2, 10.0);
    let u_max = 0.5 * (p.q_t + p.q_u);
    let f_env = 0.5 * p.f_t;
    for u in [0.0, 0.25 * u_max, 0.9 * u_max] {
        let f = -normal_force(&p, -u, u_max);
        assert!(rel(f, f_env * u / u_max) < 1e-12 || (u == 0.0 && f == 0.0));
        if u > 0.0 {
            assert!(rel(bond_energy(&p, -u, [0.0; 3], u_max, 0.0), 0.5 * f * u) < 1e-12);
        }
    }
    // On the envelope beyond u_max, and compression is unharmed by the crack.
    let u = 0.8 * p.q_u;
    assert!(
        rel(
            -normal_force(&p, -u, u_max),
            p.f_t * (p.q_u - u) / (p.q_u - p.q_t)
        ) < 1e-12
    );
    assert_eq!(normal_force(&p, 1e-5, u_max), normal_force(&p, 1e-5, 0.0));
    assert!(rel(cohesion_factor(u_max, p.q_t, p.q_u), 0.5) < 1e-12);
    assert_eq!(cohesion_factor(0.9 * p.q_t, p.q_t, p.q_u), 1.0);
    // The law itself: a bond opened to u_max, then sheared, yields at half its cohesion plus
    // the friction of its (tensile) normal force.
    let (mut qe, mut qsp, mut qsy, mut qtm, mut st) = ([0.0; 3], 0.0, 0.0, u_max, 0u8);
    qe[1] = 1.0; // far past any capacity: the corrector caps it
    let f = bond_force(
        &p, -u_max, 0.0, [0.0; 3], &mut qe, &mut qsp, &mut qsy, &mut qtm, &mut 0.0, &mut st,
    );
    let cap = 0.5 * p.c0 + f.f_n * p.tan_phi0;
    assert!(st & status::FAILED_SHEAR != 0);
    // The first-yield capacity, before softening by the slip of this step.
    assert!(
        rel(qsy * p.k_s, cap.max(0.0)) < 1e-9,
        "{} vs {cap}",
        qsy * p.k_s
    );
}

/// The strain-rate effect: a bond opened at a constant rate peaks at f_t k_t(rate) at
/// q_t k_t(rate), k_t fib MC2010's tensile dynamic increase factor at the bond's strain rate
/// (opening speed over L0); without the effect it peaks at f_t.
#[test]
fn a_fast_pulled_bond_is_stronger_by_the_model_codes_factor() {
    use breakwater::physics::rate::dif_tension;
    let m = Material {
        strain_rate_effect: true,
        bond_damping_ratio: 0.0,
        ..Material::default()
    };
    let p = m.bond_params(0.2, 0.2, 10.0);
    for speed in [0.0, 0.2, 2.0, 20.0] {
        let (mut qe, mut qsp, mut qsy, mut qtm, mut rate, mut st) =
            ([0.0; 3], 0.0, 0.0, 0.0, 0.0, 0u8);
        let n = 100_000;
        let (mut peak, mut at) = (0.0f64, 0.0);
        for k in 1..=n {
            let q = -4.0 * p.q_t * k as f64 / n as f64;
            let f = bond_force(
                &p, q, -speed, [0.0; 3], &mut qe, &mut qsp, &mut qsy, &mut qtm, &mut rate, &mut st,
            );
            if -f.f_n > peak {
                (peak, at) = (-f.f_n, -q);
            }
        }
        let k_t = dif_tension(speed / 0.2);
        eprintln!(
            "opening at {speed} m/s ({} /s): peak {:.4} f_t at {:.4} q_t, k_t {k_t:.4}",
            speed / 0.2,
            peak / p.f_t,
            at / p.q_t
        );
        assert!(rel(peak, k_t * p.f_t) < 1e-6);
        assert!((at / (k_t * p.q_t) - 1.0).abs() < 2e-4);
    }
}
