//! The engine interface, on both backends: reads that do not step, and loads evaluated every
//! step checked against analytic results. The GPU runs on lavapipe in CI; without a Vulkan
//! driver its cases print why and pass, unless BREAKWATER_REQUIRE_GPU=1.

mod common;
use breakwater::engine::{self, Backend, BondMode, DtControl, Effects, Model, Simulator};
use breakwater::loads::{shadow_areas, Schedule, SurfaceLoad, Table};
use breakwater::physics::concrete::Material;

/// Whether two engines stand at bitwise the same positions.
fn same_positions(a: &dyn Simulator<f64>, b: &dyn Simulator<f64>) -> bool {
    let (xa, xb) = (a.state().x.to_vec(), b.state().x.to_vec());
    xa.iter()
        .flatten()
        .zip(xb.iter().flatten())
        .all(|(p, q)| p.to_bits() == q.to_bits())
}

fn backends() -> Vec<Backend> {
    let mut b = vec![Backend::Cpu];
    if common::gpu_available(true) {
        b.push(Backend::Gpu);
    }
    b
}

/// A 5t block of 150 particles falling onto the floor at 2 m/s, 1 mm above it.
fn drop_model() -> Model {
    let t = common::drop_80t_template("fracture", 2.0, "").replace("80t", "5t");
    let t = t.replace(
        "[[bodies]]",
        "[resolution]\nparticles_per_block = 150\n[[bodies]]",
    );
    common::scene_above_floor(&t, 1e-3).1.model
}

#[test]
fn advance_to_then_energy_leaves_the_engine_exactly_at_t() {
    let m = drop_model();
    for be in backends() {
        let mut a = engine::build::<f64>(&m, be).unwrap();
        let mut b = engine::build::<f64>(&m, be).unwrap();
        // A reads the energy after every window, B never: they must stay identical.
        for k in 1..=6 {
            let t = k as f64 * 2.5e-4;
            a.advance_to(t).unwrap();
            b.advance_to(t).unwrap();
            let (steps, time) = (a.stats().steps, a.time());
            assert!(
                (time - t).abs() <= 1e-12 * t,
                "{be:?}: at {time}, asked {t}"
            );
            let e1 = a.energy().unwrap();
            let e2 = a.energy().unwrap();
            assert_eq!(
                a.time().to_bits(),
                time.to_bits(),
                "{be:?}: energy moved time"
            );
            assert_eq!(a.stats().steps, steps, "{be:?}: energy took a step");
            assert_eq!(e1.time.to_bits(), time.to_bits());
            assert_eq!(
                e1.total().to_bits(),
                e2.total().to_bits(),
                "{be:?}: two reads differ"
            );
            assert!(e1.kinetic > 0.0 && e1.gravity.is_finite());
        }
        assert!(
            same_positions(&*a, &*b),
            "{be:?}: reading the energy changed the run"
        );
        assert_eq!(a.bond_counts(), b.bond_counts());
        assert!(a.bond_counts().0 > 0 || a.energy().unwrap().contact_elastic > 0.0);
    }
}

#[test]
fn energy_terms_agree_between_backends() {
    // Same model, same steps: the GPU's energy terms and wall force, computed and summed by
    // its kernels (`energy_terms`, `wall_force_terms`, `reduce_columns`), give the CPU's to
    // the rounding of the two runs (f64; positions agree to ~1e-12 of the displacement, see
    // gpu_parity) and of the kernels' tree sums. The block's bonds are under the fracture law
    // (the Popovics energy on the GPU), its particles touch the floor (the wall's energy and
    // force).
    if !common::gpu_available(true) {
        return;
    }
    let m = drop_model();
    let mut cpu = engine::build::<f64>(&m, Backend::Cpu).unwrap();
    let mut gpu = engine::build::<f64>(&m, Backend::Gpu).unwrap();
    for sim in [&mut cpu, &mut gpu] {
        sim.advance_to(1.5e-3).unwrap();
    }
    let (c, g) = (cpu.energy().unwrap(), gpu.energy().unwrap());
    eprintln!("cpu {c:?}\ngpu {g:?}");
    let rel = |a: f64, b: f64, scale: f64| (a - b).abs() / scale;
    let scale = c.total().abs();
    assert!(c.contact_elastic > 0.0, "the block must touch the floor");
    assert!(c.bond_elastic > 0.0, "the bonds are strained");
    // Measured on lavapipe (2026-12-23), relative to the total: kinetic 7.5e-15, gravity 0,
    // bond elastic 2.0e-14, contact elastic 2.5e-15, external work 0 (none acts); the wall
    // force 2.3e-14 of itself. Bounds: 10x (1e-15 where 0 was measured).
    for (what, a, b, bound) in [
        ("kinetic", c.kinetic, g.kinetic, 7.5e-14),
        ("gravity", c.gravity, g.gravity, 1e-15),
        ("bond elastic", c.bond_elastic, g.bond_elastic, 2e-13),
        (
            "contact elastic",
            c.contact_elastic,
            g.contact_elastic,
            2.5e-14,
        ),
        ("external work", c.external_work, g.external_work, 1e-15),
    ] {
        let d = rel(a, b, scale);
        println!("{what}: cpu {a:e} gpu {b:e}, difference {d:.1e} of the total");
        assert!(d < bound, "{what}: cpu {a} gpu {b}: {d:e} of the total");
    }
    let (wc, wg) = (cpu.wall_forces(), gpu.wall_forces());
    assert!(wc[0][2] < 0.0);
    let d = rel(wc[0][2], wg[0][2], wc[0][2].abs());
    println!(
        "wall force: cpu {:e} gpu {:e}, difference {d:.1e}",
        wc[0][2], wg[0][2]
    );
    assert!(d < 2.3e-13, "{wc:?} {wg:?}");
}

/// A bonded cube of 4 x 4 x 4 particles of diameter 0.2 m (simple cubic, bonds to the six
/// neighbours), elastic bonds, no gravity, no walls, no contacts.
fn cube(contacts: bool) -> Model {
    let mat = Material::default();
    let d = 0.2;
    let mass = 10.0;
    let mut ps = Vec::new();
    for i in 0..4 {
        for j in 0..4 {
            for k in 0..4 {
                ps.push(common::particle(
                    [i as f64 * d, j as f64 * d, 1.0 + k as f64 * d],
                    [0.0; 3],
                    0.5 * d,
                    mass,
                ));
            }
        }
    }
    let idx = |i: usize, j: usize, k: usize| (16 * i + 4 * j + k) as u32;
    let mut bonds = Vec::new();
    for i in 0..4 {
        for j in 0..4 {
            for k in 0..4 {
                if i < 3 {
                    bonds.push((idx(i, j, k), idx(i + 1, j, k), 0));
                }
                if j < 3 {
                    bonds.push((idx(i, j, k), idx(i, j + 1, k), 0));
                }
                if k < 3 {
                    bonds.push((idx(i, j, k), idx(i, j, k + 1), 0));
                }
            }
        }
    }
    let mut m = common::model(
        ps,
        mat.contact_law(),
        Effects {
            gravity: false,
            contacts,
            bonds: BondMode::Elastic,
        },
        DtControl::Adaptive {
            elastic_safety: 0.5,
            tensile_fraction: 0.05,
            contact_fraction: 0.02,
            dt_max: 1e-3,
        },
    );
    m.bonds = bonds;
    m.bond_classes = vec![mat.bond_params(d, d, mass)];
    m
}

#[test]
fn a_constant_force_gives_f_over_m_and_its_work() {
    // F on the whole block, shared by mass: every particle accelerates at F / M, the bonds
    // stay unstrained. Leapfrog moves the centre by exactly a t^2 / 2 for any sequence of dt
    // (sum of dt_k (t_k + dt_k / 2) = t^2 / 2), and the work is F . dx.
    let m = cube(false);
    let total: f64 = m.particles.iter().map(|p| p.mass).sum();
    let f = [3.0e4, -1.0e4, 2.0e4];
    let weights: Vec<f64> = m.particles.iter().map(|p| p.mass).collect();
    let x0 = centre(&m.particles.iter().map(|p| p.x).collect::<Vec<_>>());
    let t = 2e-3;
    for be in backends() {
        let mut sim = engine::build::<f64>(&m, be).unwrap();
        sim.add_load(SurfaceLoad::constant_force("push", f, &weights))
            .unwrap();
        sim.advance_to(t).unwrap();
        let x = centre(&sim.state().x);
        let e = sim.energy().unwrap();
        let mut work = 0.0;
        for k in 0..3 {
            let want = 0.5 * f[k] / total * t * t;
            let got = x[k] - x0[k];
            assert!(
                (got - want).abs() <= 1e-9 * want.abs().max(1e-12) + 1e-15,
                "{be:?} axis {k}: moved {got}, a t^2/2 = {want}"
            );
            work += f[k] * got;
        }
        assert!(
            (e.external_work - work).abs() <= 1e-9 * work,
            "{be:?}: work {} against F . dx = {work}",
            e.external_work
        );
        // The bonds carry nothing: all of the work is kinetic energy (the synchronised kinetic
        // energy's leapfrog error is O(dt / t)).
        assert!(e.bond_elastic <= 1e-12 * work, "{be:?}: {}", e.bond_elastic);
        assert!(
            (e.kinetic - work).abs() <= 1e-3 * work,
            "{be:?}: kinetic {} work {work}",
            e.kinetic
        );
        let applied: f64 = sim.applied_forces().iter().map(|a| a[0]).sum();
        assert!((applied - f[0]).abs() <= 1e-9 * f[0]);
    }
}

fn centre(x: &[[f64; 3]]) -> [f64; 3] {
    let n = x.len() as f64;
    [0, 1, 2].map(|k| x.iter().map(|p| p[k]).sum::<f64>() / n)
}

#[test]
fn a_height_dependent_pressure_integrates_over_the_exposed_face() {
    // p(z) = p0 (1.8 - z) / 0.8 (p0 at the cube's lowest centres z = 1.0, 0 at z = 1.8), pushing
    // along +x. Seen from upstream the cube's front layer (i = 0) shows 16 discs of radius
    // r that hide the three layers behind them. A disc's integral of a linear p is its area
    // times p at its centre, so the analytic force is F = pi r^2 sum over front discs of
    // p(z_c); the shielded particles get nothing.
    let m = cube(false);
    let p0 = 1e5;
    let r = 0.1;
    let x: Vec<[f64; 3]> = m.particles.iter().map(|p| p.x).collect();
    let radius: Vec<f64> = m.particles.iter().map(|p| p.radius).collect();
    let area = shadow_areas(&x, &radius, &vec![true; x.len()], [1.0, 0.0, 0.0], r / 40.0);
    let profile = Table {
        x: vec![1.0, 1.8],
        y: vec![p0, 0.0],
    };
    let load = SurfaceLoad {
        name: "wave".into(),
        direction: [1.0, 0.0, 0.0],
        profile: profile.clone(),
        schedule: Schedule::steady(),
        area,
        flow: None,
    };
    let front: Vec<usize> = (0..16).collect();
    let analytic: f64 = front
        .iter()
        .map(|&i| std::f64::consts::PI * r * r * profile.eval(x[i][2]))
        .sum();
    for be in backends() {
        let mut sim = engine::build::<f64>(&m, be).unwrap();
        sim.add_load(load.clone()).unwrap();
        let f = sim.applied_forces();
        let fx: f64 = f.iter().map(|a| a[0]).sum();
        // Raster of r/40 cells: the disc outlines cut cells, 0.2 % here.
        assert!(
            (fx - analytic).abs() <= 2e-3 * analytic,
            "{be:?}: {fx} against {analytic}"
        );
        for (i, a) in f.iter().enumerate().skip(16) {
            assert_eq!(*a, [0.0; 3], "{be:?}: shielded particle {i} loaded");
        }
        // The engine applies it every step: the block's momentum grows by F t (the pressure
        // follows the particles, which stay near their heights over this window).
        let t = 1e-3;
        sim.advance_to(t).unwrap();
        let s = sim.state();
        // Leapfrog's velocities are half a step behind: the momentum is F (t - dt_last / 2).
        // The force itself drifts by a few 1e-6 over the window: the front layer shears (p
        // differs with height), so the particles' heights, where p is read, move a little.
        let px: f64 = (0..s.x.len()).map(|i| s.mass[i] * s.v[i][0]).sum();
        let fx_now: f64 = sim.applied_forces().iter().map(|a| a[0]).sum();
        let t_half = t - 0.5 * sim.last_dt().0;
        assert!(
            (px - fx * t_half).abs() <= 2e-5 * fx * t,
            "{be:?}: momentum {px}, F (t - dt/2) = {}",
            fx * t_half
        );
        assert!((fx_now - fx).abs() <= 1e-3 * fx);
        let e = sim.energy().unwrap();
        assert!(e.external_work > 0.0);
    }
}

#[test]
fn a_periodic_schedule_switches_the_load_on_and_off_inside_the_window() {
    // The load acts for the first 1 ms of every 4 ms: one advance over 8 ms (no driver in
    // between) gives the impulse of 2 ms of force.
    let m = cube(false);
    let weights: Vec<f64> = m.particles.iter().map(|p| p.mass).collect();
    let mut load = SurfaceLoad::constant_force("pulse", [1e4, 0.0, 0.0], &weights);
    load.schedule = Schedule {
        table: Table {
            x: vec![0.0, 1e-3, 1e-3 + 1e-12, 4e-3],
            y: vec![1.0, 1.0, 0.0, 0.0],
        },
        period: Some(4e-3),
        start: 0.0,
    };
    for be in backends() {
        let mut sim = engine::build::<f64>(&m, be).unwrap();
        sim.add_load(load.clone()).unwrap();
        sim.advance_to(8e-3).unwrap();
        let s = sim.state();
        let px: f64 = (0..s.x.len()).map(|i| s.mass[i] * s.v[i][0]).sum();
        // The steps straddling the switch-off see the factor of their start: at most one dt
        // (0.2 ms here) of impulse off.
        let dt = sim.stats().dt_max;
        assert!(
            (px - 2e-3 * 1e4).abs() <= 2.0 * dt * 1e4,
            "{be:?}: impulse {px} against {}",
            2e-3 * 1e4
        );
    }
}

#[test]
fn bad_loads_and_forces_are_clear_errors() {
    let m = cube(false);
    let n = m.particles.len();
    for be in backends() {
        let mut sim = engine::build::<f64>(&m, be).unwrap();
        let mut l = SurfaceLoad::constant_force("short", [1.0, 0.0, 0.0], &[1.0; 3]);
        let e = sim.add_load(l.clone()).unwrap_err().to_string();
        assert!(
            e.contains("short") && e.contains(&format!("{n} particles")),
            "{e}"
        );
        l.area = vec![1.0; n];
        l.direction = [2.0, 0.0, 0.0];
        let e = sim.add_load(l).unwrap_err().to_string();
        assert!(e.contains("unit vector"), "{e}");
        let e = sim
            .set_external_forces(&vec![[f64::NAN, 0.0, 0.0]; n])
            .unwrap_err()
            .to_string();
        assert!(e.contains("not finite"), "{e}");
    }
}

#[test]
fn plain_external_forces_and_snapshots_work_on_both_backends() {
    // A force set between calls acts until changed; a snapshot restores into a fresh engine
    // and continues bit for bit.
    let m = cube(true);
    let n = m.particles.len();
    for be in backends() {
        let mut a = engine::build::<f64>(&m, be).unwrap();
        let mut f = vec![[0.0; 3]; n];
        f[0] = [0.0, 0.0, -5e4];
        a.set_external_forces(&f).unwrap();
        a.advance_to(1e-3).unwrap();
        let snap = a.snapshot();
        a.advance_to(2e-3).unwrap();
        let mut b = engine::build::<f64>(&m, be).unwrap();
        b.restore(snap).unwrap();
        assert_eq!(b.time().to_bits(), 1e-3f64.to_bits());
        b.advance_to(2e-3).unwrap();
        assert!(same_positions(&*a, &*b), "{be:?}: restart differs");
        assert_eq!(
            a.energy().unwrap().external_work.to_bits(),
            b.energy().unwrap().external_work.to_bits()
        );
        assert!(a.energy().unwrap().external_work > 0.0);
        // The other backend's snapshot is refused with a clear error.
        let other = if be == Backend::Cpu {
            None
        } else {
            Some(engine::build::<f64>(&m, Backend::Cpu).unwrap().snapshot())
        };
        if let Some(s) = other {
            let e = b.restore(s).unwrap_err().to_string();
            assert!(e.contains("CPU backend"), "{e}");
        }
    }
}

#[test]
fn contact_forces_between_bodies_are_hertz_and_opposite() {
    // Two spheres of two bodies pressed together by 10 um, undamped and at rest: each takes
    // k_n delta (eq 1) from the other, along the line of centres, equal and opposite.
    let (r, e_mod, nu) = (0.1, 30e9, 0.2);
    let law = breakwater::physics::contact::ContactLaw {
        e: e_mod,
        nu,
        mu: 0.5,
        zeta: 0.0,
        r_ref: 0.0,
    };
    // At z = 1 m, so the pair's moment about the origin is z f_x about y.
    let z = 1.0;
    let mut a = common::particle([0.0, 0.0, z], [0.0; 3], r, 10.0);
    let mut b = common::particle([2.0 * r - 1e-5, 0.0, z], [0.0; 3], r, 10.0);
    a.body = 0;
    b.body = 1;
    let m = common::model(
        vec![a, b],
        law,
        Effects {
            gravity: false,
            contacts: true,
            bonds: BondMode::None,
        },
        DtControl::Fixed(1e-8),
    );
    for be in backends() {
        let mut sim = engine::build::<f64>(&m, be).unwrap();
        sim.step().unwrap();
        let s = sim.state();
        let delta = 2.0 * r - (s.x[1][0] - s.x[0][0]);
        // Eq 1 written out: k_n = (2/3) E / (1 - nu^2) sqrt(delta R*), R* = r / 2.
        let k_n = 2.0 / 3.0 * e_mod / (1.0 - nu * nu) * (delta * 0.5 * r).sqrt();
        let c = sim.body_contacts();
        assert_eq!(c.len(), 1, "{be:?}: {c:?}");
        assert_eq!((c[0].a, c[0].b), (0, 1));
        let f = c[0].force_on_a;
        assert!(
            (f[0] + k_n * delta).abs() <= 1e-12 * k_n * delta,
            "{be:?}: {f:?} against -{}",
            k_n * delta
        );
        assert!(f[1] == 0.0 && f[2] == 0.0);
        // The moment about the origin, (x_c, 0, z) x (f_x, 0, 0) = (0, z f_x, 0).
        let mo = c[0].moment_on_a;
        assert!(
            mo[0] == 0.0 && (mo[1] - z * f[0]).abs() <= 1e-15 * f[0].abs() && mo[2] == 0.0,
            "{be:?}: {mo:?}"
        );
        let frame = breakwater::engine::BlockFrame::new(&m, 2);
        let blocks = sim.blocks(&frame);
        assert_eq!(blocks[0].contact_force[0], f[0]);
        assert_eq!(blocks[1].contact_force[0], -f[0]);
    }
}

#[test]
fn the_energy_balance_remainder_stays_non_negative_over_a_long_loaded_run() {
    // A 5t block dropped at 2 m/s onto the floor with the concrete law (bonds fail and break),
    // pushed sideways by a periodic pressure on its exposed face: 1e5 steps on the CPU, 1e4 on
    // the GPU (lavapipe is slow). The remainder E0 + W_ext - E (damping, friction, plastic
    // slip, breaking) must never be negative beyond the leapfrog's energy error, and must grow.
    let m = drop_model();
    let x: Vec<[f64; 3]> = m.particles.iter().map(|p| p.x).collect();
    let r: Vec<f64> = m.particles.iter().map(|p| p.radius).collect();
    let load = SurfaceLoad {
        name: "push".into(),
        direction: [1.0, 0.0, 0.0],
        profile: Table {
            x: vec![0.0, 3.0],
            y: vec![2e5, 0.0],
        },
        schedule: Schedule {
            table: Table {
                x: vec![0.0, 2e-3, 4e-3, 1e-2],
                y: vec![0.0, 1.0, 0.0, 0.0],
            },
            period: Some(1e-2),
            start: 0.0,
        },
        area: shadow_areas(&x, &r, &vec![true; x.len()], [1.0, 0.0, 0.0], r[0] / 10.0),
        flow: None,
    };
    for (be, steps) in backends().into_iter().zip([100_000u64, 10_000]) {
        let mut sim = engine::build::<f64>(&m, be).unwrap();
        sim.add_load(load.clone()).unwrap();
        let e0 = sim.energy().unwrap();
        let scale = e0.kinetic;
        let (mut worst, mut last) = (0.0f64, 0.0f64);
        for _ in 0..100 {
            sim.steps(steps / 100).unwrap();
            let e = sim.energy().unwrap();
            let remainder = e0.total() + e.external_work - e.total();
            worst = worst.min(remainder);
            last = remainder;
        }
        let (failed, broken) = sim.bond_counts();
        eprintln!(
            "{be:?}: {steps} steps to t = {:.4e} s, external work {:.4e} J, remainder at the end {last:.4e} J, most negative {worst:.3e} J ({:.2e} of the initial kinetic energy); bonds failed {failed}, broken {broken}",
            sim.time(),
            sim.energy().unwrap().external_work,
            worst / scale
        );
        assert!(
            worst >= -1e-3 * scale,
            "{be:?}: the model created energy: {worst} J"
        );
        assert!(last > 0.0, "{be:?}: nothing dissipated");
    }
}
