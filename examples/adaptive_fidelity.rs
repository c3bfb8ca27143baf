//! Rigid until loaded against deformable throughout, on a small breakwater: the same scene and
//! seed (the same packing) run twice, once with every block bonded concrete from the start and
//! once with `breakwater.deform_at`; the differences against their tolerances
//! (`studies::fidelity`), the blocks that turned deformable, the steps, what limited dt, and the
//! run times as medians of interleaved repeats.
//!
//!     cargo run --release --example adaptive_fidelity -- [--scene FILE] [--end T]
//!         [--deform-at F] [--block-particles N] [--repeat N] [--threads N]
//!
//! Defaults: the built-in default scene (`breakwater run --default`), end 1.5 s (the wave's
//! first 1.5 s: the Morison load ramped in and rising; before 2026-12-23, the 1 s Goda pulse
//! and half a second after it), deform_at 0.5, its own block resolution, 1 repeat, all
//! threads. Exit code 1 if a difference exceeds its tolerance.
use breakwater::driver::{Precision, RunOptions};
use breakwater::engine::Backend;
use breakwater::studies::breakwater::{realisation, Realisation};
use breakwater::studies::fidelity::Comparison;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let get = |k: &str| {
        args.iter()
            .position(|a| a == k)
            .map(|i| args[i + 1].clone())
    };
    let (text, file) = match get("--scene") {
        Some(f) => (std::fs::read_to_string(&f).expect("the scene file"), f),
        None => (
            breakwater::scene::DEFAULT_SCENE.to_string(),
            "default.toml".to_string(),
        ),
    };
    let end: f64 = get("--end").map_or(1.5, |v| v.parse().unwrap());
    let deform_at: f64 = get("--deform-at").map_or(0.5, |v| v.parse().unwrap());
    let repeat: usize = get("--repeat").map_or(1, |v| v.parse().unwrap());
    let threads: usize = get("--threads").map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        |v| v.parse().unwrap(),
    );
    let mut scene = breakwater::scene::parse(&text, &file).unwrap_or_else(|e| panic!("{e}"));
    scene.time.end = end;
    if let Some(n) = get("--block-particles") {
        scene
            .breakwater
            .as_mut()
            .expect("a [breakwater] scene")
            .block_particles = Some(n.parse().unwrap());
    }
    let raw = breakwater::studies::breakwater::unexpanded(&scene);
    let variant = |f: Option<f64>| {
        let mut s = raw.clone();
        s.breakwater
            .as_mut()
            .expect("a [breakwater] scene")
            .deform_at = f;
        s
    };
    let (deformable, adaptive) = (variant(None), variant(Some(deform_at)));
    let out = std::env::temp_dir().join(format!("bw-fidelity-{}", std::process::id()));
    let opts = RunOptions {
        precision: Precision::F64,
        threads,
        out: None,
        progress: false,
        backend: Backend::Cpu,
        checkpoint_every: None,
        stop: None,
        scene_text: text.clone(),
        scene_file: file.clone(),
        overwrite: true,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let run = |s: &breakwater::scene::Scene, name: &str| -> Realisation {
        pool.install(|| realisation(s, &file, s.seed, &out.join(name), &opts))
            .unwrap_or_else(|e| panic!("{name}: {e}"))
    };
    println!(
        "{}: end {end} s, deform_at {deform_at}, {repeat} interleaved repeat(s), {threads} thread(s)",
        scene.title
    );
    let mut first: Option<(Realisation, Realisation)> = None;
    let (mut t_ref, mut t_ad) = (vec![], vec![]);
    for k in 0..repeat {
        let r = run(&deformable, "deformable");
        let a = run(&adaptive, "rigid_until_loaded");
        println!(
            "repeat {k}: run {:.2} s deformable, {:.2} s rigid until loaded (packing {:.1} s each, not counted)",
            r.seconds.1, a.seconds.1, r.seconds.0
        );
        t_ref.push(r.seconds.1);
        t_ad.push(a.seconds.1);
        first.get_or_insert((r, a));
    }
    let (r, a) = first.expect("one repeat");
    let cmp = Comparison::of(&r, &a).unwrap();
    print!("{}", cmp.table());
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        (v[v.len() / 2], v[0], v[v.len() - 1])
    };
    let (mr, lr, hr) = median(&mut t_ref);
    let (ma, la, ha) = median(&mut t_ad);
    println!(
        "blocks turned deformable: {} of {} (at {})",
        cmp.released.0,
        cmp.released.1,
        a.blocks
            .iter()
            .map(|b| b
                .deformable_from
                .map_or("rigid".into(), |t| format!("{t:.3} s")))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for (name, x) in [("deformable", &r), ("rigid until loaded", &a)] {
        println!(
            "{name}: {} steps, dt {:.3e}..{:.3e} s, limited by {:?}; energy dissipated {:.4e} J (negative would be created)",
            x.stats.steps, x.stats.dt_min, x.stats.dt_max, x.stats.limited_by, x.energy_dissipated
        );
    }
    println!(
        "run time, median (min..max): deformable {mr:.2} s ({lr:.2}..{hr:.2}), rigid until loaded {ma:.2} s ({la:.2}..{ha:.2}); speed-up {:.3}",
        mr / ma
    );
    std::fs::remove_dir_all(&out).ok();
    let ex = cmp.excesses();
    if !ex.is_empty() {
        println!("{} measure(s) beyond tolerance", ex.len());
        std::process::exit(1);
    }
    println!("all measures within tolerance");
}
