//! Every law that exists both in Rust (`physics`, `loads`) and in the WGSL kernels, evaluated by
//! both on a table of inputs at and around each branch point, through the kernels' `probe_laws`
//! entry (f64 on lavapipe in CI). Bounds in units of the last place (ulps) of the larger value:
//! 0 where the kernel repeats the host's operations, a few where the GPU computes x^N in
//! software (exp/ln, see prelude_f64.wgsl) or fuses a multiply-add. Without a Vulkan driver the
//! test prints why and passes, unless BREAKWATER_REQUIRE_GPU=1.

mod common;
use breakwater::engine::gpu::GpuEngine;
use breakwater::loads::{schedule_time, table_eval};
use breakwater::physics::bond::{
    cohesion_factor, mohr_coulomb_capacity, normal_force, popovics, softening_alpha,
};
use breakwater::physics::contact::{contact_force, rotate_spring};

/// Distance of `a` from `b` in ulps of the larger magnitude (0 when equal).
fn ulps(a: f64, b: f64) -> f64 {
    if a == b {
        return 0.0;
    }
    (a - b).abs() / (f64::EPSILON * a.abs().max(b.abs()).max(f64::MIN_POSITIVE))
}

fn row(kind: f64, args: &[f64]) -> [f64; 12] {
    let mut r = [0.0; 12];
    r[0] = kind;
    r[1..1 + args.len()].copy_from_slice(args);
    r
}

#[test]
fn kernel_laws_match_the_host_laws_at_every_branch_point() {
    if !common::gpu_available(true) {
        return;
    }
    let (mut m, mat) = common::bond_pair([0.0; 3], 1.0);
    let p = m.bond_classes[0];
    // Class 1: the default concrete, with the fracture-energy softening (class 0 is eq 5 as
    // printed).
    let pf = breakwater::physics::concrete::Material::default().bond_params(0.4, 0.4, 100.0);
    m.bond_classes.push(pf);
    let law = mat.contact_law();
    let mut g = GpuEngine::<f64>::new(&m).unwrap();
    let mut rows: Vec<[f64; 12]> = Vec::new();
    let mut names: Vec<String> = Vec::new();
    let mut push = |name: String, r: [f64; 12]| {
        names.push(name);
        rows.push(r);
    };
    // Popovics (eqs 5-7): zero, the tension/compression switch, before, at and after each peak,
    // at each removal displacement and beyond.
    let (qc, qt) = (p.q_c, p.q_t);
    for q in [
        0.0,
        1e-30,
        -1e-30,
        0.5 * qc,
        qc,
        1.5 * qc,
        p.x_break_c * qc,
        3.0 * qc,
        -0.5 * qt,
        -qt,
        -1.5 * qt,
        -p.x_break_t * qt,
        -3.0 * qt,
    ] {
        push(format!("popovics({q:e})"), row(0.0, &[q]));
    }
    // Softening (eqs 12-13): before yield, just after, half way, at the end, beyond.
    let q_sy = 0.3 * p.q_sf;
    for q_sp in [0.0, 1e-12, 0.35 * p.q_sf, 0.7 * p.q_sf, p.q_sf] {
        push(
            format!("softening_alpha({q_sp:e})"),
            row(1.0, &[q_sp, q_sy, p.q_sf, p.alpha_y]),
        );
    }
    // Mohr-Coulomb (eq 9-11): compression, zero, tension, tension past the clamp at zero.
    for (alpha, f_n) in [
        (1.0, 1e5),
        (1.0, 0.0),
        (0.6, -0.5 * p.c0),
        (1.0, -10.0 * p.c0),
    ] {
        push(
            format!("mc_capacity({alpha}, {f_n:e})"),
            row(2.0, &[alpha, p.c0, p.tan_phi0, f_n, 0.0]),
        );
    }
    // The linear tension-shear interaction: a large cohesion capped in tension (binding), at
    // the tensile peak (zero), and in compression (no effect).
    for (alpha, f_n) in [(1.0, -0.3 * p.f_t), (0.8, -p.f_t), (1.0, 1e5)] {
        push(
            format!("mc_capacity capped({alpha}, {f_n:e})"),
            row(2.0, &[alpha, 10.0 * p.c0, p.tan_phi0, f_n, p.f_t]),
        );
    }
    // Contact (eqs 1-4): small and large overlap, sticking, sliding (Coulomb cap), closing,
    // and opening fast enough that the dash-pot would pull (the clamp at zero).
    for (delta, v_n, v_t, xi) in [
        (1e-6, 0.0, [0.0; 3], [0.0; 3]),
        (1e-4, 0.5, [0.1, 0.0, 0.0], [1e-7, 2e-7, 0.0]),
        (1e-4, 0.0, [0.0; 3], [1e-3, 0.0, 5e-4]),
        (1e-5, -50.0, [0.0, 0.3, 0.0], [0.0, 1e-8, 0.0]),
    ] {
        let mut a = vec![delta, 0.05, 7.0, v_n];
        a.extend_from_slice(&v_t);
        a.extend_from_slice(&xi);
        push(format!("contact_force({delta:e}, {v_n})"), row(3.0, &a));
    }
    // Spring rotation: zero spring, spring along the normal (projection zero), general.
    for (xi, n) in [
        ([0.0; 3], [1.0, 0.0, 0.0]),
        ([2e-6, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ([1e-6, 2e-6, -3e-7], [0.6, 0.0, 0.8]),
    ] {
        let mut a = xi.to_vec();
        a.push(0.0);
        a.extend_from_slice(&n);
        push(format!("rotate_spring({xi:?})"), row(4.0, &a));
    }
    // x^N: the software exp/ln of the f64 prelude against libm, and its underflow branch.
    for (x, n) in [
        (1e-38, 3.0),
        (1e-9, 2.2),
        (0.3, 1.7),
        (1.0, 5.0),
        (2.5, 3.3),
        (40.0, 8.0),
    ] {
        push(format!("powr({x:e}, {n})"), row(5.0, &[x, n]));
    }
    // Load tables: below, at, between and above the nodes; schedule time in and past periods.
    let (tx, ty) = (vec![0.0, 1.0, 3.5], vec![2.0, -1.0, 4.0]);
    for s in [-1.0, 0.0, 0.25, 1.0, 2.0, 3.5, 9.0] {
        push(format!("table_eval({s})"), row(6.0, &[s]));
    }
    for (t, period) in [(0.3, 0.0), (7.3, 5.0), (10.0, 5.0), (4.999, 5.0)] {
        push(
            format!("schedule_time({t}, {period})"),
            row(7.0, &[t, period]),
        );
    }
    // The normal law with the fracture-energy softening: the peak, the softening branch, the
    // secant of a cracked bond (below its largest opening), compression after a crack, the
    // break; with the cohesion factor of the largest opening.
    let (qt1, qu1) = (pf.q_t, pf.q_u);
    let mid = 0.5 * (qt1 + qu1);
    for (q_n, q_tmax) in [
        (-0.5 * qt1, 0.5 * qt1),
        (-qt1, qt1),
        (-mid, mid),
        (-0.3 * mid, mid),
        (0.5 * pf.q_c, mid),
        (-qu1, qu1),
        (-1.2 * qu1, 1.2 * qu1),
    ] {
        push(
            format!("normal_force({q_n:e}, {q_tmax:e})"),
            row(8.0, &[q_n, q_tmax]),
        );
    }
    let out = g.probe_laws(&rows, (&tx, &ty));
    let mut worst: std::collections::BTreeMap<u32, f64> = Default::default();
    for ((r, o), name) in rows.iter().zip(&out).zip(&names) {
        let a = &r[1..];
        let want: Vec<f64> = match r[0] as u32 {
            0 => vec![popovics(a[0], p.f_c, p.q_c, p.n_c, p.f_t, p.q_t, p.n_t)],
            1 => vec![softening_alpha(a[0], a[1], a[2], a[3])],
            2 => vec![mohr_coulomb_capacity(a[0], a[1], a[2], a[3], a[4])],
            3 => {
                let mut xi = [a[7], a[8], a[9]];
                let c = contact_force(&law, a[0], a[1], a[2], a[3], [a[4], a[5], a[6]], &mut xi);
                vec![
                    c.f_n,
                    c.f_t[0],
                    c.f_t[1],
                    c.f_t[2],
                    xi[0],
                    xi[1],
                    xi[2],
                    c.k_tangent,
                ]
            }
            4 => rotate_spring([a[0], a[1], a[2]], [a[4], a[5], a[6]]).to_vec(),
            5 => vec![a[0].powf(a[1])],
            6 => vec![table_eval(&tx, &ty, a[0])],
            8 => vec![
                normal_force(&pf, a[0], a[1]),
                cohesion_factor(a[1], pf.q_t, pf.q_u),
            ],
            7 => vec![schedule_time(a[0], a[1])],
            _ => unreachable!(),
        };
        let mut d = 0.0f64;
        for (k, w) in want.iter().enumerate() {
            // x^N below 1e-37 is zero on the GPU by design (it vanishes against N - 1).
            if r[0] == 5.0 && a[0] < 1e-37 {
                assert_eq!(o[k], 0.0, "{name}");
                continue;
            }
            d = d.max(ulps(o[k], *w));
        }
        eprintln!(
            "{name:>40}: {d:.1} ulps  gpu {:?} host {want:?}",
            &o[..want.len()]
        );
        let e = worst.entry(r[0] as u32).or_default();
        *e = e.max(d);
    }
    eprintln!("worst ulps per law (0 popovics, 1 softening, 2 Mohr-Coulomb, 3 contact, 4 rotation, 5 x^N, 6 table, 7 schedule, 8 normal law with softening): {worst:?}");
    // Bounds: the software x^N is within a few ulps of libm's pow, and Popovics inherits it;
    // the contact law's sqrt and products may be fused by the shader compiler.
    let bound = |kind: u32| match kind {
        0 | 5 | 8 => 8.0,
        3 | 4 => 4.0,
        _ => 0.0,
    };
    for (kind, d) in &worst {
        assert!(
            *d <= bound(*kind),
            "law {kind}: {d} ulps, bound {}",
            bound(*kind)
        );
    }
}
