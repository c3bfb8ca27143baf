//! The breakwater's packing computation: deterministic from the seed, different between seeds,
//! at rest at the end, and a run that starts from the packed state starts at rest.

use breakwater::engine::{self, Backend};
use breakwater::studies::pack::{pack, PackOptions};

/// A small slice: 5t blocks of 60 particles, two tiers (one column at the crown), a 0.4 m
/// caisson wall of 0.2 m particles.
fn scene_text(seed: u64, packed: Option<&str>) -> String {
    format!(
        r#"
seed = {seed}
[effects]
gravity = true
contacts = true
bonds = "fracture"
[breakwater]
block_type = "5t"
block_particles = 60
tiers = 2
crown_columns = 1
width = 6.0
mound_depth = 3.0
crest = 1.5
wall_thickness = 0.4
wall_diameter = 0.2
support_width = 0.2
rigid_blocks = true
{}
"#,
        packed.map_or(String::new(), |p| format!("packed = \"{p}\""))
    )
}

fn packed(seed: u64) -> breakwater::studies::pack::PackResult {
    let s = breakwater::scene::parse(&scene_text(seed, None), "<test>").expect("scene");
    pack(&s, "<test>", PackOptions::default()).expect("packs")
}

#[test]
fn packing_is_deterministic_and_comes_to_rest() {
    let a = packed(7);
    let b = packed(7);
    let json = |r: &breakwater::studies::pack::PackResult| serde_json::to_string(&r.state).unwrap();
    assert_eq!(
        json(&a),
        json(&b),
        "same seed, same packed state bit for bit"
    );
    // Another seed packs differently: tests/breakwater_study.rs (seeds 11 and 12).
    println!(
        "seed 7: {} blocks at rest after {:.2} s ({} steps), {:.2e} J/kg",
        a.state.blocks.len(),
        a.state.time,
        a.steps,
        a.specific_kinetic
    );
    // Stated bound: kinetic energy below 1e-4 J per kg of block mass (rms speed 1.4 cm/s).
    assert!(
        a.at_rest && a.specific_kinetic < 1e-4,
        "{}",
        a.specific_kinetic
    );
    // The poses are rotations (orthonormal, determinant 1).
    for p in &a.state.blocks {
        let r = p.rotation;
        for i in 0..3 {
            for j in 0..3 {
                let d: f64 = (0..3).map(|k| r[k][i] * r[k][j]).sum();
                assert!((d - if i == j { 1.0 } else { 0.0 }).abs() < 1e-9, "{:?}", r);
            }
        }
    }

    // A run from the packed state starts at rest: the blocks (still rigid here) move less
    // than 1 mm in 0.2 s and the kinetic energy stays below the packing's bound.
    let dir = std::env::temp_dir().join(format!("bw-pack-{}", std::process::id()));
    // A fresh folder: an earlier run with the same process id may have left one.
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("packed.json"),
        serde_json::to_vec(&a.state).unwrap(),
    )
    .unwrap();
    let file = dir.join("scene.toml");
    std::fs::write(&file, scene_text(7, Some("packed.json"))).unwrap();
    let s = breakwater::scene::load(&file).expect("packed scene loads");
    let built = breakwater::setup::build(&s, "<test>").expect("packed scene builds");
    let mut sim = engine::build::<f64>(&built.model, Backend::Cpu).unwrap();
    let x0: Vec<[f64; 3]> = sim.state().x.to_vec();
    sim.advance_to(0.2).unwrap();
    let moved = sim
        .state()
        .x
        .iter()
        .zip(&x0)
        .zip(&built.model.particles)
        .filter(|(_, p)| !p.fixed)
        .map(|((a, b), _)| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    let mass: f64 = built
        .bodies
        .iter()
        .filter(|b| b.name.starts_with("block_"))
        .map(|b| b.mass)
        .sum();
    let ke = sim.energy().unwrap().kinetic / mass;
    println!(
        "from the packed state: largest block displacement {moved:.2e} m in 0.2 s, {ke:.2e} J/kg"
    );
    assert!(moved < 1e-3, "{moved}");
    assert!(ke < 1e-4, "{ke}");
    // A packed state of another seed is refused.
    std::fs::write(&file, scene_text(8, Some("packed.json"))).unwrap();
    let e = breakwater::scene::load(&file).unwrap_err();
    assert!(
        e.key == "breakwater.packed" && e.message.contains("seed"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The default's packed state of seed 5 starts a run, at rest in its water. Found
/// 2026-12-24: (1) seed 5 packed a block 1.4 % of its radius into a side wall, wedged there by
/// the compaction, and the realisation's scene was refused as a body penetrating the plane (a
/// plane now allows the settled overlap of a particle and its mirror image, as between two
/// blocks); (2) the packing had no water: the blocks came to rest under their dry weight, and
/// the run's buoyancy unloaded their contacts at once. Packed in the water they stand in, the
/// blocks (kept rigid here, the rigid-body time step) start at rest under the run's loads
/// (buoyancy; the wave starts after 1 s).
#[test]
fn the_defaults_packed_state_of_seed_5_starts_its_run_at_rest_in_its_water() {
    let s = breakwater::scene::parse(breakwater::scene::DEFAULT_SCENE, "<default>").unwrap();
    let seed = 5;
    let mut raw: breakwater::scene::Scene =
        toml::from_str(breakwater::scene::DEFAULT_SCENE).unwrap();
    raw.seed = seed;
    raw.loads = s.loads.clone();
    breakwater::scene::expand_breakwater(&mut raw, "<default>").unwrap();
    let r = pack(&raw, "<default>", PackOptions::default()).unwrap();
    assert!(
        r.at_rest,
        "seed {seed}: not at rest after {:.2} s, {:.3e} J/kg",
        r.state.time, r.specific_kinetic
    );
    let dir = std::env::temp_dir().join(format!("bw-pack5-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("packed.json"),
        serde_json::to_vec(&r.state).unwrap(),
    )
    .unwrap();
    let text = breakwater::scene::DEFAULT_SCENE
        .replace("seed = 1", &format!("seed = {seed}"))
        .replace("[breakwater]\n", "[breakwater]\npacked = \"packed.json\"\n");
    std::fs::write(dir.join("scene.toml"), &text).unwrap();
    let scene = breakwater::scene::load(&dir.join("scene.toml")).expect("the scene loads");
    let built =
        breakwater::setup::build(&scene, "scene.toml").expect("its packed state starts a run");

    // Packed in water, seed 5 no longer wedges a block into a side wall (its closest particle
    // 0.17 % of its radius in, 2026-12-24); the allowance is held here by moving the block
    // closest to the +y side wall to 1.4 % of a radius in (accepted: the mirror image's
    // allowance, twice 1 %) and to 2.5 % (refused).
    let wall = scene
        .planes
        .iter()
        .find(|p| p.normal[1] < -0.9)
        .expect("the +y side wall");
    let (gap, radius, body) = built
        .model
        .particles
        .iter()
        .filter(|p| built.bodies[p.body as usize].name.starts_with("block_"))
        .map(|p| (wall.point[1] - p.x[1], p.radius, p.body as usize))
        .min_by(|a, b| (a.0 / a.1).total_cmp(&(b.0 / b.1)))
        .unwrap();
    let name = &built.bodies[body].name;
    for (into, accepted) in [(0.014, true), (0.025, false)] {
        let mut state = r.state.clone();
        let pose = state.blocks.iter_mut().find(|b| &b.name == name).unwrap();
        pose.translation[1] += gap - (1.0 - into) * radius;
        std::fs::write(dir.join("packed.json"), serde_json::to_vec(&state).unwrap()).unwrap();
        let scene = breakwater::scene::load(&dir.join("scene.toml")).expect("the scene loads");
        let result = breakwater::setup::build(&scene, "scene.toml");
        match (accepted, result) {
            (true, Ok(_)) => {}
            (false, Err(e)) => assert!(e.to_string().contains("penetrates plane"), "{e}"),
            (true, Err(e)) => panic!("{name} {into} of a radius in: {e}"),
            (false, Ok(_)) => panic!("{name} {into} of a radius in was accepted"),
        }
    }
    std::fs::write(
        dir.join("packed.json"),
        serde_json::to_vec(&r.state).unwrap(),
    )
    .unwrap();

    // At rest in the water: the same packed state, the blocks rigid (the rigid-body time step;
    // their bonds would add only their elastic settling), under the run's loads.
    std::fs::write(
        dir.join("rigid.toml"),
        text.replace("[breakwater]\n", "[breakwater]\nrigid_blocks = true\n"),
    )
    .unwrap();
    let scene = breakwater::scene::load(&dir.join("rigid.toml")).expect("the scene loads");
    let built = breakwater::setup::build(&scene, "rigid.toml").unwrap();
    let mut sim = engine::build::<f64>(&built.model, Backend::Cpu).unwrap();
    let loads: Vec<&dyn breakwater::loads::model::ActiveLoad> =
        built.loads.iter().map(|l| &**l).collect();
    breakwater::driver::refresh_loads(&mut *sim, &loads).unwrap();
    let x0: Vec<[f64; 3]> = sim.state().x.to_vec();
    let mass: f64 = built
        .bodies
        .iter()
        .filter(|b| b.name.starts_with("block_"))
        .map(|b| b.mass)
        .sum();
    // The kinetic energy 5 ms in: packed dry, the buoyancy unloads the contacts at once and the
    // blocks jump (5.4e-3 J/kg); packed wet, 1.7e-4 J/kg (2026-12-24).
    sim.advance_to(0.005).unwrap();
    let ke = sim.energy().unwrap().kinetic / mass;
    sim.advance_to(0.5).unwrap();
    let moved = built
        .bodies
        .iter()
        .filter(|b| b.name.starts_with("block_"))
        .map(|b| {
            let n = b.particles as f64;
            let centre = |x: &[[f64; 3]]| {
                let mut c = [0.0; 3];
                for p in &x[b.first_particle..b.first_particle + b.particles] {
                    for k in 0..3 {
                        c[k] += p[k] / n;
                    }
                }
                c
            };
            let (a, c) = (centre(&sim.state().x), centre(&x0));
            (0..3).map(|k| (a[k] - c[k]).powi(2)).sum::<f64>().sqrt()
        })
        .fold(0.0, f64::max);
    println!(
        "seed {seed}: kinetic energy {ke:.2e} J/kg at 5 ms, largest block displacement \
         {moved:.3e} m in 0.5 s from the packed state"
    );
    // Stated bounds: 1e-3 J/kg at 5 ms (packed dry 5.4e-3) and 5 mm in 0.5 s (packed dry
    // 10.5 mm, packed wet 3.9 mm: the packing's rest allows an rms speed of 1.4 cm/s).
    assert!(ke < 1e-3, "seed {seed}: {ke:.2e} J/kg at 5 ms");
    assert!(
        moved < 5e-3,
        "seed {seed}: a block moved {moved:.3e} m in 0.5 s"
    );
    std::fs::remove_dir_all(&dir).ok();
}
