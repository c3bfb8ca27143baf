//! The water: buoyancy on a submerged block against its weight in water by hand, on both
//! backends; a block lighter than water floats (and bobs about its hand equilibrium); the
//! default breakwater's blocks below the still water level carry it.

mod common;

use breakwater::engine::{self, Backend, Simulator};
use breakwater::loads::model::ActiveLoad;
use breakwater::loads::water::submerged_fraction;

fn scene(text: &str) -> (breakwater::scene::Scene, breakwater::setup::Built) {
    let s = breakwater::scene::parse(text, "<test>").expect("scene parses");
    let b = breakwater::setup::build(&s, "<test>").expect("scene builds");
    (s, b)
}

/// The scene's loads at the engine's current positions, as the run refreshes them.
fn refresh(sim: &mut dyn Simulator<f64>, b: &breakwater::setup::Built) {
    let active: Vec<&dyn ActiveLoad> = b.loads.iter().map(|l| &**l).collect();
    breakwater::driver::refresh_loads(sim, &active).unwrap();
}

/// The scene's engine on `backend` after `steps` steps, and its loads as built from the
/// model's start (the exposure the engine applies: `refresh` at the start).
fn stepped(
    b: &breakwater::setup::Built,
    backend: Backend,
    steps: u64,
) -> (Box<dyn Simulator<f64>>, Vec<breakwater::loads::SurfaceLoad>) {
    let mut sim = engine::build::<f64>(&b.model, backend).expect("engine");
    refresh(&mut *sim, b);
    engine::advance_uninterrupted(&mut *sim, engine::Until::Steps(steps), None).unwrap();
    let x0: Vec<[f64; 3]> = b.model.particles.iter().map(|p| p.x).collect();
    let r: Vec<f64> = b.model.particles.iter().map(|p| p.radius).collect();
    let loads = b.loads.iter().flat_map(|l| l.loads(&x0, &r)).collect();
    (sim, loads)
}

fn backends() -> Vec<Backend> {
    let mut b = vec![Backend::Cpu];
    if common::gpu_available(true) {
        b.push(Backend::Gpu);
    }
    b
}

/// A concrete plate 1 m x 1 m x 0.4 m (volume 0.4 m^3 exactly), particles of 0.2 m, its
/// centre at `z`, in sea water (1025 kg/m^3, level 0).
fn plate(z: f64, density: f64, extra: &str) -> String {
    format!(
        r#"
[time]
end = 1.0
[effects]
gravity = true
contacts = true
bonds = "elastic"
[materials.concrete]
density = {density}
[[bodies]]
name = "plate"
shape = "plate"
size = [1.0, 1.0, 0.4]
diameter = 0.2
position = [0.0, 0.0, {z}]
{extra}
[water]
density = 1025.0
"#
    )
}

/// Buoyancy on a plate 3 m under water: rho_w g V = 1025 x 9.81 x 0.4 = 4022.1 N straight
/// up, whatever the plate's own density; in the air above the level, nothing. Read from the
/// engine (the CPU's load pass, the GPU's `apply_loads` kernel).
#[test]
fn a_submerged_block_is_lifted_by_the_weight_of_the_water_it_displaces() {
    let hand = 1025.0 * 9.81 * 0.4;
    for backend in backends() {
        for (z, want) in [(-3.0, hand), (3.0, 0.0)] {
            let (_, b) = scene(&plate(z, 2400.0, ""));
            let mass: f64 = b.model.particles.iter().map(|p| p.mass).sum();
            // The plate's mass is its density times its volume: its weight in water by hand.
            assert!((mass / (2400.0 * 0.4) - 1.0).abs() < 1e-12, "{mass}");
            let mut sim = engine::build::<f64>(&b.model, backend).expect("engine");
            refresh(&mut *sim, &b);
            let f = sim.applied_forces();
            let up: f64 = f.iter().map(|f| f[2]).sum();
            let side: f64 = f.iter().map(|f| f[0].abs() + f[1].abs()).sum();
            let submerged_weight = mass * 9.81 - up;
            eprintln!(
                "{backend:?}, z = {z}: buoyancy {up:.9} N (hand {want:.9}), weight in water {submerged_weight:.6} N (hand {:.6})",
                (2400.0 - 1025.0) * 9.81 * 0.4
            );
            if want == 0.0 {
                assert_eq!(up, 0.0, "{backend:?}: dry above the level");
            } else {
                // Measured 2026-12-23: equal to the nine decimals printed, on both backends.
                assert!(
                    (up / want - 1.0).abs() < 1e-9,
                    "{backend:?}: {up} vs {want}"
                );
                let w_hand = (2400.0 - 1025.0) * 9.81 * 0.4;
                assert!(
                    (submerged_weight / w_hand - 1.0).abs() < 1e-9,
                    "{backend:?}: {submerged_weight} vs {w_hand}"
                );
            }
            assert_eq!(side, 0.0, "{backend:?}: buoyancy is vertical");
        }
    }
}

/// A bonded plate of half the water's density, released from rest with its centre 0.1 m
/// below the level (CPU: on lavapipe the same run takes 500 s; the GPU's buoyancy is the
/// kernel's force of the test above): it rises, and with nothing to damp it bobs about the
/// equilibrium the hand gives (its centre at the level: the particle layers are symmetric about
/// the centre plane and phi(zeta) + phi(-zeta) = 1, so half its volume is wet there) between
/// -0.1 and +0.1 m (the restoring force is odd in the offset and conservative), and the energy
/// balance closes; a rigid plate of concrete under water sinks at (1 - rho_w / rho) g. (A rigid
/// plate is not used for the bob: the CPU's energy terms count a rigid clump's kinetic energy
/// and external work twice, a defect of the clump's energy accounting recorded in the closing
/// note of 2026-12-23.)
#[test]
fn a_block_lighter_than_water_floats_and_bobs_about_its_equilibrium() {
    {
        let backend = Backend::Cpu;
        let (_, b) = scene(&plate(-0.1, 512.5, ""));
        let mut sim = engine::build::<f64>(&b.model, backend).expect("engine");
        refresh(&mut *sim, &b);
        let centre = |sim: &dyn Simulator<f64>| {
            let x = &sim.state().x;
            x.iter().map(|p| p[2]).sum::<f64>() / x.len() as f64
        };
        let e0 = sim.energy().unwrap();
        let (mut lo, mut hi, mut t_hi) = (f64::MAX, f64::MIN, 0.0);
        // The heave period by hand: 2 pi sqrt(m / (rho_w g A_w)) = 2 pi sqrt(205 / 10055) =
        // 0.897 s for the box; the spheres' smooth waterline makes it a little longer.
        while sim.time() < 1.2 {
            engine::advance_uninterrupted(&mut *sim, engine::Until::Steps(50), None).unwrap();
            let z = centre(&*sim);
            lo = lo.min(z);
            if z > hi {
                hi = z;
                t_hi = sim.time();
            }
        }
        eprintln!(
            "{backend:?}: the floating plate's centre between {lo:.9} and {hi:.9} m (hand -0.1 and +0.1), highest at t = {t_hi:.3} s"
        );
        // Measured 2026-12-23: within 2e-9 m of +-0.1 (sampled every 50 steps); bound 2e-8 m.
        assert!((hi - 0.1).abs() < 2e-8, "{backend:?}: {hi}");
        assert!((lo + 0.1).abs() < 2e-8, "{backend:?}: {lo}");
        assert!(
            t_hi > 0.3 && t_hi < 0.7,
            "{backend:?}: half a period {t_hi}"
        );
        // The energy balance over the 1.2 s (about 1.3 heaves): the remainder E_start + W_ext
        // - E_end (positive: dissipated) within a small share of m g times the 0.2 m of travel,
        // of either sign (the leapfrog's energy error; the bob has nothing to dissipate).
        let e1 = sim.energy().unwrap();
        let work = e1.external_work - e0.external_work;
        let remainder = e0.total() + work - e1.total();
        let scale = 205.0 * 9.81 * 0.2;
        eprintln!(
            "{backend:?}: the buoyancy's work {work:.3} J, remainder {remainder:.3e} J ({:.2e} of m g 0.2 m)",
            remainder / scale
        );
        // Measured 2026-12-23: 5.4e-3 J, 1.3e-5 of the scale; bound 1e-4.
        assert!(remainder.abs() < 1e-4 * scale, "{backend:?}: {remainder} J");

        let (_, b) = scene(&plate(-1.0, 2400.0, "rigid = true"));
        let mut sim = engine::build::<f64>(&b.model, backend).expect("engine");
        refresh(&mut *sim, &b);
        engine::advance_uninterrupted(&mut *sim, engine::Until::Time(0.3), None).unwrap();
        // Sinking at (1 - 1025 / 2400) g: 0.5 a t^2 = 0.253 m in 0.3 s.
        let drop = -1.0 - centre(&*sim);
        let hand = 0.5 * (1.0 - 1025.0 / 2400.0) * 9.81 * 0.09;
        assert!(
            (drop / hand - 1.0).abs() < 1e-3,
            "{backend:?}: {drop} vs {hand}"
        );
    }
}

/// The default breakwater (its blocks as placed, before the drop): every tetrapod particle
/// below the still water level is lifted by rho_w g V_i phi, V_i its share of the block's
/// volume; a block wholly under water by rho_w g V (rho_w = 1030, Goda's), the caisson wall by
/// nothing. At t = 0 Goda's pulse is zero, so the engine's applied force is the buoyancy.
#[test]
fn the_default_breakwaters_blocks_below_the_water_level_carry_it() {
    let (s, b) = scene(breakwater::scene::DEFAULT_SCENE);
    assert!(
        s.loads.iter().any(|t| t.model.table() == "water"),
        "the default scene has its water"
    );
    let mut sim = engine::build::<f64>(&b.model, Backend::Cpu).expect("engine");
    refresh(&mut *sim, &b);
    let f = sim.applied_forces();
    let p = &b.model.particles;
    let mut wet_blocks = 0;
    for body in &b.bodies {
        let range = body.first_particle..body.first_particle + body.particles;
        let up: f64 = range.clone().map(|i| f[i][2]).sum();
        if body.name == breakwater::scene::breakwater::WALL {
            assert_eq!(up, 0.0, "the wall is backed by the caisson's fill");
            continue;
        }
        let hand: f64 = range
            .clone()
            .map(|i| {
                let v = body.volume * p[i].mass / body.mass;
                1030.0 * 9.81 * v * submerged_fraction(-p[i].x[2] / p[i].radius)
            })
            .sum();
        let top = range
            .clone()
            .map(|i| p[i].x[2] + p[i].radius)
            .fold(f64::MIN, f64::max);
        // The table's chord: within 7.4e-4 of rho_w g V_i per particle cut by the level.
        assert!(
            (up - hand).abs() <= 7.4e-4 * 1030.0 * 9.81 * body.volume,
            "{}: {up} vs {hand}",
            body.name
        );
        if top < 0.0 {
            wet_blocks += 1;
            let whole = 1030.0 * 9.81 * body.volume;
            assert!(
                (up / whole - 1.0).abs() < 1e-9,
                "{}: {up} vs {whole}",
                body.name
            );
            // An 80t block (density 2300-2400) loses 43-45 % of its weight in sea water.
            let share = up / (body.mass * 9.81);
            assert!(share > 0.42 && share < 0.46, "{}: {share}", body.name);
        }
    }
    eprintln!(
        "{wet_blocks} of {} blocks wholly under water",
        b.bodies.len() - 1
    );
    assert!(wet_blocks > 0);
}

/// The Morison load of a standing wave (H = 4 m, T = 8 s, h = 10 m, the wall at x = 300 m, so
/// that the phases k (x - x_w) reach 30 rad and the GPU's sin and cos reduce them) on a free
/// plate 3 m under water, read from the engine
/// after 300 steps (the CPU's load pass, the GPU's `apply_loads` kernel with its software sin,
/// cos and exp) against `FlowTerms::force` evaluated on the host at the engine's positions,
/// velocities and time; only the particles below the surface are loaded, the ones with no
/// drag area still take the inertia term.
#[test]
fn the_engine_applies_the_morison_load_of_the_wave() {
    morison_applied("wall_x = 300.0\n");
}

/// The same with the stream function's kinematics (`theory = "stream_function"`), the wave
/// alone and reflected by a wall 8.8 m away (the surface's clamp and the reflected phase).
#[test]
fn the_engine_applies_the_stream_function_morison_load_of_the_wave() {
    morison_applied("wall_x = 300.0\ntheory = \"stream_function\"\n");
    morison_applied("wall_x = 0.0\ntheory = \"stream_function\"\ncurrent = \"eulerian\"\n");
}

/// The engine's Morison force on a plate 3 m under water against `FlowTerms::force` at the
/// engine's positions and velocities after 300 steps, on each backend; `extra` are more
/// `[morison]` keys.
fn morison_applied(extra: &str) {
    let text = plate(-3.0, 2400.0, "")
        .replace(
            "position = [0.0, 0.0, -3.0]",
            "position = [-8.8, 0.0, -3.0]",
        )
        .replace("[water]\ndensity = 1025.0\n", "")
        + "[morison]\nheight = 4.0\nperiod = 8.0\ndepth = 10.0\nramp = 0.001\ndensity = 1025.0\n"
        + extra;
    let (_, b) = scene(&text);
    for backend in backends() {
        let (sim, mut loads) = stepped(&b, backend, 300);
        let load = loads.remove(0);
        let flow = load.flow.as_ref().expect("a flow load");
        let t = sim.time();
        let st = sim.state();
        let (x, v) = (st.x.to_vec(), st.v.to_vec());
        let applied = sim.applied_forces();
        let factor = load.schedule.eval(t);
        let (mut worst, mut scale, mut total) = (0.0f64, 0.0f64, [0.0; 3]);
        let mut inertia_only = 0;
        for i in 0..x.len() {
            let f = flow.force(load.direction, factor, load.area[i], i, x[i], v[i], t);
            for c in 0..3 {
                worst = worst.max((applied[i][c] - f[c]).abs());
                scale = scale.max(f[c].abs());
                total[c] += f[c];
            }
            if load.area[i] == 0.0 && f[0] != 0.0 {
                inertia_only += 1;
            }
        }
        eprintln!(
            "{extra:?} {backend:?}: t = {t:.4e} s, total force {total:?} N, largest difference {:.2e} of the largest force {scale:.3e} N, {inertia_only} particles with inertia only",
            worst / scale
        );
        assert!(scale > 1.0, "{backend:?}: the wave acts");
        assert!(inertia_only > 0, "{backend:?}");
        // Measured 2026-12-23: 0 on the CPU (the same function); on lavapipe 3.7e-16 (9.8e-16
        // with the wall at 0); the stream function's (2026-12-24) 3.0e-15 alone and 3.8e-16 reflected; a GPU with fused
        // multiply-adds may differ in the last bits.
        assert!(worst <= 1e-14 * scale, "{backend:?}: {worst} of {scale}");
    }
}

/// A load's `start`: before it the wave acts not at all (the water is still: a moving block
/// feels only the drag of its own motion, and the surface is the still level), after it the
/// kinematics and the ramp run on the load's own clock t - start; Goda's wall pulse likewise.
/// Checked on both backends against the CPU's load pass evaluated by hand
/// (`engine::cpu::loads::applied`) at 300 steps, with the start after that time and before it.
#[test]
fn a_wave_load_with_a_start_is_off_before_it_and_runs_on_its_own_clock_after() {
    let base = plate(-3.0, 2400.0, "")
        .replace(
            "position = [0.0, 0.0, -3.0]",
            "position = [-8.8, 0.0, -3.0]",
        )
        .replace("[water]\ndensity = 1025.0\n", "");
    let with = |start: f64| {
        base.clone()
            + &format!(
                "[morison]\nheight = 4.0\nperiod = 8.0\ndepth = 10.0\nramp = 0.002\ndensity = 1025.0\nwall_x = 300.0\nstart = {start}\n\
                 [wave]\npulse = \"trapezoid\"\nloading = 0.004\nunloading = 0.0\nstart = {start}\nbodies = [\"plate\"]\n\
                 [wave.goda]\nhd = 4.0\nt = 8.0\nh = 10.0\nh_prime = 8.0\nd = 6.0\nhc = 3.0\n"
            )
    };
    // The time 300 steps reach (the same for every start: the step is the bonds' limit).
    let t300 = stepped(&scene(&with(0.0)).1, Backend::Cpu, 300).0.time();
    for (start, on) in [(2.0 * t300, false), (0.4 * t300, true)] {
        let (_, b) = scene(&with(start));
        for backend in backends() {
            let (sim, loads) = stepped(&b, backend, 300);
            let t = sim.time();
            assert!(
                (t - t300).abs() <= 1e-12 * t300,
                "{backend:?}: {t} vs {t300}"
            );
            let st = sim.state();
            let applied = sim.applied_forces();
            let factors = breakwater::engine::cpu::loads::factors(&loads, t);
            let (mut worst, mut scale, mut wave) = (0.0f64, 0.0f64, 0.0f64);
            for (i, got) in applied.iter().enumerate() {
                let f = breakwater::engine::cpu::loads::applied(
                    &loads, &factors, i, st.x[i], st.v[i], t, [0.0; 3],
                );
                // Buoyancy is not in this scene, so what acts is the wave's and the drag.
                for c in 0..3 {
                    worst = worst.max((got[c] - f[c]).abs());
                    scale = scale.max(f[c].abs());
                }
                wave += f[0];
            }
            // The still water's drag on the sinking plate's own motion (along z) alone before
            // the start; the wave's flow and Goda's pressure (along x) after it.
            eprintln!(
                "{backend:?}: start {start:.3e} s, t = {t:.3e} s, factors {factors:?}, force along x {wave:.4e} N, largest force {scale:.3e} N, difference {:.1e} of it",
                worst / scale
            );
            if on {
                assert!(factors.iter().all(|f| *f > 0.0), "{factors:?}");
                assert!(
                    wave.abs() > 1e3,
                    "{backend:?}: the wave acts along x: {wave}"
                );
            } else {
                assert!(factors.iter().all(|f| *f == 0.0), "{factors:?}");
                assert!(
                    wave.abs() < 1e-9,
                    "{backend:?}: no wave before the start: {wave}"
                );
                assert!(
                    scale > 0.0,
                    "{backend:?}: the still water's drag on the moving plate"
                );
            }
            assert!(worst <= 1e-14 * scale, "{backend:?}: {worst} of {scale}");
        }
    }
}

/// The damage curve refuses, before running anything, a height above Miche's breaking limit
/// for the scene's period and depth (11.57 m for T = 12 s in 15 m), naming the height.
#[test]
fn the_damage_curve_refuses_a_breaking_wave_before_it_runs() {
    let out = std::env::temp_dir().join(format!("bw_damage_{}", std::process::id()));
    let args = breakwater::cli::damage::DamageArgs {
        scene: None,
        heights: vec![8.0, 12.0],
        realisations: 1,
        seed: None,
        threads: Some(1),
        out: out.clone(),
        overwrite: false,
        rocking_deg: 0.5,
        displaced_dn: 0.1,
        no_control: false,
    };
    let e = format!("{:#}", breakwater::cli::damage::execute(args).unwrap_err());
    assert!(e.contains("H = 12 m") && e.contains("Miche"), "{e}");
    assert!(!out.exists(), "nothing written before the scenes build");
}

/// `damage-curve` run as a new user would, with no flags, must not be refused: every one of its
/// default heights builds with the default scene (before, its 11.5 m was above the stream
/// function wave's breaking limit of 10.62 m and the command failed at once).
#[test]
fn the_damage_curves_default_heights_build_with_the_default_scene() {
    let scene =
        breakwater::scene::parse(breakwater::scene::DEFAULT_SCENE, "<built-in default>").unwrap();
    for h in breakwater::cli::damage::DEFAULT_HEIGHTS {
        let s = breakwater::studies::damage::scene_at_height(&scene, h).unwrap();
        if let Err(e) = breakwater::setup::build(&s, "<built-in default>") {
            panic!("H = {h} m: {e:#}");
        }
    }
}
