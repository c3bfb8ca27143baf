//! The Goda wave load on particles: the applied total against the profile's integral over the
//! loaded area (a flat wall, a block layer), shielding, and exposure that follows moving blocks.

mod common;

use breakwater::engine::{self, Backend, Simulator};
use breakwater::loads::model::ActiveLoad;
use breakwater::loads::wave::WaveLoad;
use breakwater::physics::goda::GodaPressure;

fn scene(text: &str) -> (breakwater::scene::Scene, breakwater::setup::Built) {
    let s = breakwater::scene::parse(text, "<test>").expect("scene parses");
    let b = breakwater::setup::build(&s, "<test>").expect("scene builds");
    (s, b)
}

/// The scene's Goda wave load, as its model builds it.
fn wave_of(s: &breakwater::scene::Scene, b: &breakwater::setup::Built) -> WaveLoad {
    breakwater::loads::wave::wave_load(&s.loads, &b.load_context())
        .expect("wave builds")
        .expect("wave")
}

/// The scene's loads at the engine's current positions, as the run refreshes them.
fn refresh(sim: &mut dyn Simulator<f64>, b: &breakwater::setup::Built) {
    let active: Vec<&dyn ActiveLoad> = b.loads.iter().map(|l| &**l).collect();
    breakwater::driver::refresh_loads(sim, &active).unwrap();
}

/// The paper's Goda profile (H_D = 10 m, T = 12 s, h = 15 m, h' = 10 m, d = 8 m, h_c = 5 m)
/// with the still water level at scene z = 0, pushing along +x, full load at t = 0.5 s.
const WAVE: &str = r#"
[wave]
direction = [1.0, 0.0, 0.0]
[wave.goda]
hd = 10.0
t = 12.0
h = 15.0
h_prime = 10.0
d = 8.0
hc = 5.0
"#;

/// A wall 6 m high (z from -3 to 3 across the still water level) and 4 m wide facing the
/// wave, 0.5 m thick, particles of 0.2 m.
const FLAT_WALL: &str = r#"
[[bodies]]
name = "wall"
shape = "plate"
size = [0.6, 4.0, 6.0]
diameter = 0.2
"#;

fn positions(b: &breakwater::setup::Built) -> (Vec<[f64; 3]>, Vec<f64>) {
    (
        b.model.particles.iter().map(|p| p.x).collect(),
        b.model.particles.iter().map(|p| p.radius).collect(),
    )
}

/// The integral of p over the loaded area, cell by cell, by its own ray cast: each cell of the
/// plane x = const along +x, on a grid of `cell`, goes to the first sphere its ray meets; a
/// loaded one adds p(z_cell) cell^2. Independent of `shadow_areas` (brute force over spheres,
/// the plane fixed to y-z since the wave runs along +x).
fn loaded_integral(x: &[[f64; 3]], r: &[f64], loaded: &[bool], p: &GodaPressure, cell: f64) -> f64 {
    let (mut y0, mut y1, mut z0, mut z1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (xi, ri) in x.iter().zip(r) {
        y0 = y0.min(xi[1] - ri);
        y1 = y1.max(xi[1] + ri);
        z0 = z0.min(xi[2] - ri);
        z1 = z1.max(xi[2] + ri);
    }
    let (ny, nz) = (
        ((y1 - y0) / cell) as usize + 2,
        ((z1 - z0) / cell) as usize + 2,
    );
    let mut total = 0.0;
    for a in 0..ny {
        for c in 0..nz {
            let (y, z) = (y0 + (a as f64 + 0.5) * cell, z0 + (c as f64 + 0.5) * cell);
            let mut best = (f64::INFINITY, usize::MAX);
            for (i, (xi, ri)) in x.iter().zip(r).enumerate() {
                let rho2 = (y - xi[1]).powi(2) + (z - xi[2]).powi(2);
                if rho2 < ri * ri {
                    let depth = xi[0] - (ri * ri - rho2).sqrt();
                    if depth < best.0 {
                        best = (depth, i);
                    }
                }
            }
            if best.1 != usize::MAX && loaded[best.1] {
                total += p.pressure_at(z) * cell * cell;
            }
        }
    }
    total
}

fn applied_total(w: &WaveLoad, x: &[[f64; 3]], r: &[f64], t: f64) -> (f64, Vec<f64>) {
    let load = w.surface_load(x, r);
    let f: Vec<f64> = x
        .iter()
        .zip(&load.area)
        .map(|(xi, a)| load.force(t, xi[2], *a)[0])
        .collect();
    (f.iter().sum(), load.area)
}

/// What the engine applies, read back from it (the CPU's load pass, the GPU's `apply_loads`
/// kernel), against the model's own load evaluated on the host at the engine's time and
/// positions: the flat wall of the next test after 20 steps (t = 20 dt, s(t) ~ 1e-4: the
/// comparison is relative), on both backends.
#[test]
fn the_engine_applies_the_load_the_model_makes() {
    let (s, b) = scene(&format!("{FLAT_WALL}{WAVE}"));
    let w = wave_of(&s, &b);
    let mut backends = vec![Backend::Cpu];
    if common::gpu_available(true) {
        backends.push(Backend::Gpu);
    }
    for backend in backends {
        let mut sim = engine::build::<f64>(&b.model, backend).expect("engine");
        // The areas of the start, as the run refreshes them at its first record.
        let (x0, r) = positions(&b);
        let load = w.surface_load(&x0, &r);
        refresh(&mut *sim, &b);
        engine::advance_uninterrupted(&mut *sim, engine::Until::Steps(20), None).unwrap();
        let t = sim.time();
        let x: Vec<[f64; 3]> = sim.state().x.to_vec();
        let applied = sim.applied_forces();
        let (mut host, mut engine_sum, mut worst) = (0.0, 0.0, 0.0f64);
        for i in 0..x.len() {
            let f = load.force(t, x[i][2], load.area[i]);
            for c in 0..3 {
                let d = (applied[i][c] - f[c]).abs();
                if f[0] != 0.0 {
                    worst = worst.max(d / f[0].abs());
                } else {
                    assert_eq!(
                        applied[i][c], 0.0,
                        "{backend:?}: particle {i} is not loaded"
                    );
                }
            }
            host += f[0];
            engine_sum += applied[i][0];
        }
        eprintln!("{backend:?}: largest relative difference per particle {worst:.2e}");
        // Measured 2026-12-23: 0 on the CPU (the same function) and 0 on lavapipe (the kernel
        // evaluates the same operations); a GPU that fuses multiply-adds may differ in the
        // last bits, which the bound allows.
        assert!(worst < 1e-15, "{backend:?}: {worst}");
        assert!(host > 0.0, "{backend:?}: the load is on at t = {t}");
        assert!(
            (engine_sum / host - 1.0).abs() < 1e-12,
            "{backend:?}: {engine_sum} vs {host}"
        );
    }
}

#[test]
fn a_flat_wall_takes_the_profile_integral() {
    let (s, b) = scene(&format!("{FLAT_WALL}{WAVE}"));
    let w = &wave_of(&s, &b);
    let (x, r) = positions(&b);
    let (f, area) = applied_total(w, &x, &r, 0.5);
    // Only the front face's particles take load.
    let x_min = x.iter().map(|p| p[0]).fold(f64::MAX, f64::min);
    for (xi, a) in x.iter().zip(&area) {
        if *a > 0.0 {
            assert!(
                xi[0] < x_min + 0.2,
                "a particle 0.2 m behind the face is loaded"
            );
        }
    }
    // (1) The mapping: against the integral over the particles' own silhouette, to 0.5 %.
    let loaded = vec![true; x.len()];
    let exact = loaded_integral(&x, &r, &loaded, &w.pressure, w.cell);
    assert!((f / exact - 1.0).abs() < 5e-3, "{f} vs {exact}");
    // (2) Against the nominal face (4 m wide, z from -3 to 3): the lattice's silhouette falls
    // short of the box by its scalloped outline; stated tolerance 6 %.
    let n = 60_000;
    let dz = 6.0 / n as f64;
    let nominal: f64 = (0..n)
        .map(|k| w.pressure.pressure_at(-3.0 + (k as f64 + 0.5) * dz) * dz * 4.0)
        .sum();
    let silhouette: f64 = area.iter().sum();
    println!(
        "wall: applied {f:.0} N, silhouette integral {exact:.0} N, nominal face {nominal:.0} N ({:+.2} %), silhouette {silhouette:.3} m^2 of 24",
        100.0 * (f / nominal - 1.0)
    );
    assert!((f / nominal - 1.0).abs() < 0.06, "{f} vs {nominal}");
}

#[test]
fn a_block_layer_takes_the_integral_over_what_the_wave_sees() {
    // Three 5t tetrapods side by side, a fourth straight behind the middle one (hidden in its
    // silhouette: same shape and turn) and a fifth behind and half across a gap (partly
    // visible). The SWL at scene z = 0 runs through the blocks.
    let mut bodies = String::new();
    for (name, x, y) in [
        ("front0", 0.0, -3.2),
        ("front1", 0.0, 0.0),
        ("front2", 0.0, 3.2),
        ("hidden", 4.0, 0.0),
        ("peeping", 8.0, 1.6),
    ] {
        bodies += &format!(
            "[[bodies]]\nname = \"{name}\"\nshape = \"tetrapod\"\ntype = \"5t\"\nposition = [{x}, {y}, 0.0]\nparticles = 300\n"
        );
    }
    let (s, b) = scene(&format!("{bodies}{WAVE}"));
    let w = &wave_of(&s, &b);
    let (x, r) = positions(&b);
    let (f, area) = applied_total(w, &x, &r, 0.5);
    let per_body = |k: u32| -> f64 {
        b.model
            .particles
            .iter()
            .zip(&area)
            .filter(|(p, _)| p.body == k)
            .map(|(_, a)| a)
            .sum()
    };
    assert_eq!(per_body(3), 0.0, "the hidden block takes no area");
    assert!(per_body(4) > 0.0, "the block behind the gap takes some");
    println!(
        "areas: front1 {:.3} m^2, behind the gap {:.3} m^2",
        per_body(1),
        per_body(4)
    );
    assert!(per_body(4) < per_body(1));
    let loaded = vec![true; x.len()];
    let exact = loaded_integral(&x, &r, &loaded, &w.pressure, w.cell);
    println!("layer: applied {f:.0} N, integral over the seen area {exact:.0} N");
    // Stated tolerance 1 %: p is read at a particle's centre, not over its visible part.
    assert!((f / exact - 1.0).abs() < 0.01, "{f} vs {exact}");
}

#[test]
fn exposure_follows_a_block_that_moves_out_of_the_lee() {
    // A block straight behind another slides sideways (6 m/s along y, no gravity, no
    // contacts): at the start it takes nothing; 0.75 m aside part of it is seen; 4.5 m aside
    // all of it.
    let (s, b) = scene(&format!(
        r#"
[effects]
gravity = false
contacts = false
bonds = "elastic"
[[bodies]]
name = "front"
shape = "tetrapod"
type = "0.5t"
particles = 100
fixed = true
[[bodies]]
name = "rear"
shape = "tetrapod"
type = "0.5t"
particles = 100
position = [3.0, 0.0, 0.0]
velocity = [0.0, 6.0, 0.0]
{}"#,
        WAVE.replace("[wave]\n", "[wave]\nbodies = [\"rear\"]\n")
    ));
    let w = &wave_of(&s, &b);
    let mut sim = engine::build::<f64>(&b.model, Backend::Cpu).expect("engine");
    let rear_force = |sim: &dyn Simulator<f64>| -> f64 {
        let f = sim.applied_forces();
        b.model
            .particles
            .iter()
            .zip(&f)
            .filter(|(p, _)| p.body == 1)
            .map(|(_, f)| f[0])
            .sum()
    };
    refresh(&mut *sim, &b);
    sim.advance_to(0.125).unwrap();
    assert_eq!(
        rear_force(&*sim),
        0.0,
        "shielded at first (areas of the start)"
    );
    refresh(&mut *sim, &b);
    let partial = rear_force(&*sim);
    assert!(partial > 0.0, "0.75 m aside, part of it is seen");
    sim.advance_to(0.75).unwrap();
    refresh(&mut *sim, &b);
    let f = rear_force(&*sim);
    // Clear of the front block (0.5t: about 1.3 m across) at y = 4.5 m: its whole silhouette,
    // at s(0.75) = sin(0.75 pi) = 0.707 of full load.
    assert!(f > 0.0, "{f}");
    let (x, r): (Vec<[f64; 3]>, Vec<f64>) = {
        let st = sim.state();
        (st.x.to_vec(), st.radius.to_vec())
    };
    let alone: Vec<bool> = b.model.particles.iter().map(|p| p.body == 1).collect();
    let exact = loaded_integral(&x, &r, &alone, &w.pressure, w.cell) * w.schedule.eval(0.75);
    assert!((f / exact - 1.0).abs() < 0.01, "{f} vs {exact}");
    // Partly seen at 0.125 s (s = 0.383): less than the whole at that factor.
    assert!(partial < 0.9 * f * 0.383 / 0.707, "{partial} vs {f}");
}

#[test]
fn scene_errors_name_the_wave_key() {
    let base = "[[bodies]]\nshape = \"tetrapod\"\ntype = \"0.5t\"\nparticles = 50\n";
    for (extra, key) in [
        ("[wave]\nloading = -1.0\n", "wave.loading"),
        ("[wave]\nbodies = [\"nope\"]\n", "wave.bodies"),
        ("[wave]\ndirection = [0.0, 0.0, 1.0]\n", "wave.direction"),
        (
            "[wave.goda]\nt = 12.0\nh = 15.0\nh_prime = 16.0\nd = 8.0\nhc = 5.0\nhd = 10.0\n",
            "wave.goda",
        ),
        ("[wave]\npulse = \"square\"\n", "line"),
    ] {
        let e = breakwater::scene::parse(&format!("{base}{extra}"), "f.toml").unwrap_err();
        assert!(e.key.starts_with(key), "{extra}: {e}");
    }
}

/// The caisson wall of the default breakwater (a 9 m slice, the wall's face from the mound at
/// -10 m to the crest at +5 m) with its blocks in front as placed: at the pulse's peak (t = 3
/// s, the standing wave's crest at the wall) the wall takes Goda's F_H times the slice's width
/// within 5 % (the armour is porous to the wall's load), and with `covered = true` the covered-wall formula's F_H
/// (lambda1 = 0.8, lambda2 = 0 at H/h = 0.67) within 5 %. Measured 2026-12-23: -0.61 % and
/// -0.80 % (the lattice's scalloped outline against the nominal face, less the particles
/// reaching 0.35 m above the crest). With the armour as a solid screen
/// (`armour_shields_wall = true`, the behaviour before 2026-12-23) it took 49 % less.
#[test]
fn the_caisson_wall_takes_godas_force_through_the_armour() {
    use breakwater::scene::breakwater::WALL;
    let default = breakwater::scene::DEFAULT_SCENE;
    let mut measured = Vec::new();
    for (what, extra) in [
        ("uncovered", ""),
        ("covered", "covered = true\n"),
        ("screened", "armour_shields_wall = true\n"),
    ] {
        let text = default.replace("[wave]\n", &format!("[wave]\n{extra}"));
        let (s, b) = scene(&text);
        let w = wave_of(&s, &b);
        let (x, r) = positions(&b);
        let load = w.surface_load(&x, &r);
        let wall = b.bodies.iter().find(|body| body.name == WALL).unwrap();
        let on_wall: f64 = (wall.first_particle..wall.first_particle + wall.particles)
            .map(|i| load.force(load.schedule.start + 3.0, x[i][2], load.area[i])[0])
            .sum();
        let width = 9.0;
        let hand = w.pressure.fh * width;
        let ratio = on_wall / hand;
        eprintln!(
            "{what}: the wall takes {:.3} MN, Goda's F_H x {width} m = {:.3} MN ({:+.2} %)",
            on_wall / 1e6,
            hand / 1e6,
            100.0 * (ratio - 1.0)
        );
        measured.push((what, ratio, w.pressure.fh));
    }
    let (_, uncovered, fh) = measured[0];
    let (_, covered, fh_covered) = measured[1];
    let (_, screened, _) = measured[2];
    assert!((uncovered - 1.0).abs() < 0.05, "{uncovered}");
    assert!((covered - 1.0).abs() < 0.05, "{covered}");
    // The covered formula is a smaller force: lambda1 = 0.8 and no impulsive part.
    assert!(fh_covered < 0.85 * fh, "{fh_covered} vs {fh}");
    // The screen hid the wall's lower part.
    assert!(screened < 0.8 * uncovered, "{screened} vs {uncovered}");
}
