//! Hertz impacts with the eq 1 stiffness, on both backends: two spheres head-on, and a sphere
//! against a rigid wall and against an elastic half-space of another modulus, without damping
//! against Hertz theory; the damped rebound against an independent RK4 integration in which
//! eqs 1 and 3 are written out here (not the engine's functions, so a wrong law cannot pass on
//! both sides); a face of area-scaled particles against a wall. The GPU runs on lavapipe in CI; without a Vulkan driver its cases print why and
//! pass, unless BREAKWATER_REQUIRE_GPU=1.

use crate::common;
use breakwater::engine::model::WallKind;
use breakwater::engine::{self, Backend, BondMode, DtControl, Effects, Model, Wall};
use breakwater::physics::contact::ContactLaw;
use common::*;

const E: f64 = 90e9;
const NU: f64 = 0.2;
const R: f64 = 0.1;
const M: f64 = 10.0;
const V: f64 = 2.0; // closing speed

/// The bound on the peak force against Hertz, relative: measured 6.8e-9 to 6.7e-8 over every
/// case here on both backends (2026-12-19, the GPU on lavapipe).
const PEAK_BOUND: f64 = 5e-7;
fn law(zeta: f64) -> ContactLaw<f64> {
    ContactLaw {
        e: E,
        nu: NU,
        mu: 0.0,
        zeta,
        r_ref: 0.0,
    }
}

fn backends() -> Vec<Backend> {
    let mut b = vec![Backend::Cpu];
    if gpu_available(true) {
        b.push(Backend::Gpu);
    }
    b
}

/// Hertz theory for effective mass m*, radius R* and modulus E*: (largest overlap, peak force,
/// contact duration).
fn hertz(m_s: f64, r_s: f64, e_s: f64, v: f64) -> (f64, f64, f64) {
    let d_max = (15.0 * m_s * v * v / (16.0 * e_s * r_s.sqrt())).powf(0.4);
    let f_max = 4.0 / 3.0 * e_s * r_s.sqrt() * d_max.powf(1.5);
    // t_c = 2 (d_max / v) * integral_0^1 dx / sqrt(1 - x^(5/2)) = 2.94327 d_max / v, the integral
    // being sqrt(pi) Gamma(7/5) / Gamma(9/10) = 1.471636.
    let t_c = 2.0 * 1.471636 * d_max / v;
    (d_max, f_max, t_c)
}

/// Two equal spheres: m* = m/2, R* = r/2, E* = E / (2 (1 - nu^2)).
fn hertz_pair() -> (f64, f64, f64) {
    hertz(M / 2.0, R / 2.0, E / (2.0 * (1.0 - NU * NU)), V)
}

/// Runs a model until its contact ends; returns (peak force on particle 0 along x, contact
/// duration, final velocity of particle 0 along x).
fn collide(m: &Model, backend: Backend, dt: f64) -> (f64, f64, f64) {
    let mut e = engine::build::<f64>(m, backend).unwrap();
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
    assert!(touched, "the bodies never met");
    let _ = dt;
    (f_peak, steps_in_contact as f64 * dt, e.state().v[0][0])
}

fn pair_model(zeta: f64, dt: f64) -> Model {
    let gap = 1e-6;
    let p0 = particle([-R - gap, 0.0, 0.0], [V / 2.0, 0.0, 0.0], R, M);
    let p1 = particle([R + gap, 0.0, 0.0], [-V / 2.0, 0.0, 0.0], R, M);
    model(
        vec![p0, p1],
        law(zeta),
        Effects {
            gravity: false,
            contacts: true,
            bonds: BondMode::None,
        },
        DtControl::Fixed(dt),
    )
}

/// One sphere moving at V along -x onto a wall at x = 0.
fn wall_model(kind: WallKind, dt: f64) -> Model {
    let p = particle([R + 1e-6, 0.0, 0.0], [-V, 0.0, 0.0], R, M);
    one_on_a_wall(p, law(0.0), kind, dt)
}

/// The particle `p` alone with the contact law `law` and a wall of `kind` at x = 0.
fn one_on_a_wall(
    p: breakwater::engine::ParticleInit,
    law: ContactLaw<f64>,
    kind: WallKind,
    dt: f64,
) -> Model {
    let mut m = model(
        vec![p],
        law,
        Effects {
            gravity: false,
            contacts: true,
            bonds: BondMode::None,
        },
        DtControl::Fixed(dt),
    );
    m.walls = vec![Wall {
        point: [0.0; 3],
        normal: [1.0, 0.0, 0.0],
        kind,
    }];
    m
}

#[test]
fn undamped_head_on_matches_hertz_peak_force_and_duration_within_0_1_percent() {
    let (_, f_max, t_c) = hertz_pair();
    let dt = t_c / 4000.0;
    for be in backends() {
        let (f, t, v0) = collide(&pair_model(0.0, dt), be, dt);
        let e = -v0 / (V / 2.0);
        eprintln!("{be:?}: peak force {f:.6e} N (Hertz {f_max:.6e}, off by {:.2e}), duration {t:.6e} s (Hertz {t_c:.6e}), e {e:.6}", f / f_max - 1.0);
        // Measured: the duration to one step (dt = t_c / 4000); the peak, see PEAK_BOUND.
        assert!(
            (f / f_max - 1.0).abs() < PEAK_BOUND,
            "{be:?}: peak force {f} vs Hertz {f_max}"
        );
        assert!(
            (t / t_c - 1.0).abs() < 5e-4,
            "{be:?}: duration {t} vs Hertz {t_c}"
        );
        // Elastic: they leave as fast as they came.
        assert!((e - 1.0).abs() < 1e-3, "{be:?}: restitution {e}");
    }
}

#[test]
fn a_rigid_wall_and_an_elastic_half_space_match_hertz_with_their_moduli() {
    // Against a wall the effective mass is the sphere's, R* = r; E* = E / (1 - nu^2) for a
    // rigid wall, 1 / E* = (1 - nu^2) / E + (1 - nu_w^2) / E_w for an elastic one.
    let soft = WallKind::Elastic {
        young: 20e9,
        poisson: 0.3,
    };
    let cases = [
        (WallKind::Rigid, E / (1.0 - NU * NU)),
        (soft, 1.0 / ((1.0 - NU * NU) / E + (1.0 - 0.09) / 20e9)),
        (WallKind::SameMaterial, E / (2.0 * (1.0 - NU * NU))),
    ];
    for be in backends() {
        let mut durations = Vec::new();
        for (kind, e_star) in cases {
            let (_, f_max, t_c) = hertz(M, R, e_star, V);
            let dt = t_c / 4000.0;
            let (f, t, v) = collide(&wall_model(kind, dt), be, dt);
            eprintln!("{be:?} {kind:?}: peak {f:.6e} (Hertz {f_max:.6e}, off by {:.2e}), duration {t:.6e} (Hertz {t_c:.6e})", f / f_max - 1.0);
            assert!(
                (f / f_max - 1.0).abs() < PEAK_BOUND,
                "{be:?} {kind:?}: peak {f} vs {f_max}"
            );
            assert!(
                (t / t_c - 1.0).abs() < 5e-4,
                "{be:?} {kind:?}: duration {t} vs {t_c}"
            );
            assert!((v / V - 1.0).abs() < 1e-3, "{be:?} {kind:?}: rebound {v}");
            durations.push(t);
        }
        // The rigid wall is the stiffest: the shortest contact.
        assert!(durations[0] < durations[2] && durations[2] < durations[1]);
    }
}

/// Independent reference: RK4 on m* d'' = -(k_n(d) d + c_n(d) d'), force clamped at zero, from
/// d = 0, d' = V until d returns to 0; returns the rebound speed ratio. Eq 1 and eq 3 are
/// written out: k_n = (2/3) E / (1 - nu^2) sqrt(d R*), c_n = 2 zeta sqrt(m* k_n).
fn rk4_restitution(zeta: f64) -> f64 {
    let m_s = M / 2.0;
    let r_s = R / 2.0;
    let acc = |d: f64, v: f64| -> f64 {
        if d <= 0.0 {
            return 0.0;
        }
        let k = 2.0 / 3.0 * E / (1.0 - NU * NU) * (d * r_s).sqrt();
        let c = 2.0 * zeta * (m_s * k).sqrt();
        let f = (k * d + c * v).max(0.0);
        -f / m_s
    };
    let (_, _, t_c) = hertz_pair();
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
    let (_, _, t_c) = hertz_pair();
    let dt = t_c / 4000.0;
    for be in backends() {
        let mut last = 1.0;
        for zeta in [0.05, 0.2, 0.5, 1.0] {
            let (_, _, v0) = collide(&pair_model(zeta, dt), be, dt);
            let e = -v0 / (V / 2.0);
            let e_ref = rk4_restitution(zeta);
            eprintln!("{be:?} zeta {zeta}: restitution engine {e:.5}, RK4 {e_ref:.5}");
            assert!(e < last, "restitution must fall as damping rises");
            last = e;
            // Measured: within 4e-4 of RK4 (the leapfrog's velocity lag in the dash-pot).
            assert!(
                (e - e_ref).abs() < 1e-3 * e_ref,
                "{be:?} zeta {zeta}: engine {e}, RK4 {e_ref}"
            );
        }
    }
}

/// One particle of a flat face: radius `r`, the mass of its share (2r)^2 of a slab of areal
/// density `sigma`, moving at V onto a same-material wall, with the law's area scaling.
fn face_particle_model(r: f64, sigma: f64, r_ref: f64, dt: f64) -> Model {
    let p = particle([r + 1e-7, 0.0, 0.0], [-V, 0.0, 0.0], r, sigma * 4.0 * r * r);
    one_on_a_wall(
        p,
        ContactLaw { r_ref, ..law(0.0) },
        WallKind::SameMaterial,
        dt,
    )
}

#[test]
fn an_area_scaled_face_presses_a_wall_with_a_force_per_area_that_does_not_depend_on_the_particle_size(
) {
    // Each particle of a face moving onto a wall is an independent Hertz impact; with eq 1 as
    // printed the face's force per area grows as the particles get finer, with the area scaling
    // (`contact_radius`: R* -> R* (R*/r_ref)^3, r_ref of a wall twice the pair's) it does not.
    // Written out: against the wall R* = r, E* = E / (2 (1 - nu^2)), the reference particle's
    // R*_ref = 2 * pair r_ref.
    let sigma = 300.0; // kg/m^2 of face
    let r_ref_pair = R / 2.0; // the pair R* of two particles of diameter 2R
    let e_s = E / (2.0 * (1.0 - NU * NU));
    for be in backends() {
        let mut per_area = Vec::new();
        for r in [R, R / 2.0, R / 4.0] {
            let r_scaled = r * (r / (2.0 * r_ref_pair)).powi(3);
            let m = sigma * 4.0 * r * r;
            let (_, f_max, t_c) = hertz(m, r_scaled, e_s, V);
            let dt = t_c / 4000.0;
            let (f, t, _) = collide(&face_particle_model(r, sigma, r_ref_pair, dt), be, dt);
            eprintln!("{be:?} r {r}: peak {f:.6e} N (Hertz with R* {r_scaled:.3e}: {f_max:.6e}, off by {:.2e}), per area {:.6e} Pa, duration {t:.4e} s", f / f_max - 1.0, f / (4.0 * r * r));
            assert!(
                (f / f_max - 1.0).abs() < PEAK_BOUND,
                "{be:?} r {r}: {f} vs {f_max}"
            );
            assert!((t / t_c - 1.0).abs() < 5e-4, "{be:?} r {r}: {t} vs {t_c}");
            per_area.push(f / (4.0 * r * r));
        }
        for p in &per_area {
            assert!((p / per_area[0] - 1.0).abs() < 2e-5, "{be:?}: {per_area:?}");
        }
        // The same face with eq 1 as printed: the force per area grows as r shrinks (by
        // 2^(3/5) = 1.52 for a halving: F ~ K^(2/5) m^(3/5), K ~ sqrt(r), m ~ r^2).
        let unscaled: Vec<f64> = [R, R / 2.0]
            .iter()
            .map(|&r| {
                let (_, _, t_c) = hertz(sigma * 4.0 * r * r, r, e_s, V);
                let dt = t_c / 4000.0;
                collide(&face_particle_model(r, sigma, 0.0, dt), be, dt).0 / (4.0 * r * r)
            })
            .collect();
        let ratio = unscaled[1] / unscaled[0];
        assert!(
            (ratio - 2f64.powf(0.6)).abs() < 1e-4,
            "{be:?}: unscaled ratio {ratio}"
        );
    }
}
