//! `breakwater run` of a [breakwater] scene: a realisation is packed, written as its own scene
//! with its packed state, run under the wave load, and reported (CSV tables and plots).

fn scene(end: f64) -> String {
    format!(
        r#"
title = "tiny breakwater"
seed = 5
[time]
end = {end}
output_interval = 0.01
[effects]
gravity = true
contacts = true
bonds = "fracture"
[breakwater]
block_type = "5t"
block_particles = 40
tiers = 1
crown_columns = 2
width = 6.0
wall_thickness = 0.5
wall_diameter = 0.25
support_width = 0.3
[wave]
[wave.goda]
hd = 3.0
t = 8.0
h = 5.0
h_prime = 3.0
d = 2.5
hc = 1.5
"#
    )
}

#[test]
fn a_study_writes_its_tables_plots_and_a_restartable_scene() {
    let dir = std::env::temp_dir().join(format!("bw-study-{}", std::process::id()));
    // A fresh folder: an earlier run with the same process id may have left one.
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bw.toml");
    std::fs::write(&file, scene(0.05)).unwrap();
    let out = dir.join("out");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .args([
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--realisations", "2", "--seed", "11", "--threads", "2"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for seed in [11, 12] {
        let r = out.join(format!("realisation_seed{seed}"));
        for f in [
            "scene.toml",
            "packed.json",
            "run.nc",
            "forces.csv",
            "blocks.csv",
            "impacts.csv",
            "forces.png",
            "block_damage.png",
            "cross_section.png",
        ] {
            assert!(r.join(f).is_file(), "{seed}: no {f}");
        }
        // The realisation's scene loads its own packed state.
        let s = breakwater::scene::load(&r.join("scene.toml")).expect("realisation scene");
        assert_eq!(s.seed, seed);
        assert!(s.packed_file.is_some());
        breakwater::setup::build(&s, "scene.toml").expect("it builds from its packed state");
        let blocks = std::fs::read_to_string(r.join("blocks.csv")).unwrap();
        assert_eq!(blocks.lines().count(), 3, "{blocks}");
        let forces = std::fs::read_to_string(r.join("forces.csv")).unwrap();
        assert!(forces.lines().count() >= 5, "{forces}");
    }
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let lines: Vec<&str> = summary.lines().collect();
    assert_eq!(lines.len(), 4, "{summary}");
    assert!(lines[0].starts_with("seed,blocks,damaged_blocks"));
    assert!(
        lines[1].starts_with("11,") && lines[2].starts_with("12,") && lines[3].starts_with("mean,")
    );
    // The two seeds pack differently.
    let a = std::fs::read_to_string(out.join("realisation_seed11/packed.json")).unwrap();
    let b = std::fs::read_to_string(out.join("realisation_seed12/packed.json")).unwrap();
    assert_ne!(a, b);
    // The two ran at once (--jobs defaults to 2 here, one thread each); seed 12 alone on two
    // threads gives the same tables byte for byte.
    assert!(text.contains("2 realisations at a time"), "{text}");
    let alone = dir.join("alone");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .args([
            "run",
            file.to_str().unwrap(),
            "--out",
            alone.to_str().unwrap(),
        ])
        .args(["--seed", "12", "--threads", "2"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["packed.json", "blocks.csv", "forces.csv", "impacts.csv"] {
        assert_eq!(
            std::fs::read(out.join("realisation_seed12").join(f)).unwrap(),
            std::fs::read(alone.join("realisation_seed12").join(f)).unwrap(),
            "{f}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_wave_load_in_the_run_is_the_profile_times_the_pulse() {
    // Over the first 0.05 s of the half-sine pulse the recorded wave force is Goda's pressure
    // on the tributary areas of the start times the pulse s(t) = sin(pi t): positive (along
    // +x) and, per unit of s, the same at every row while the blocks barely move.
    let dir = std::env::temp_dir().join(format!("bw-study-force-{}", std::process::id()));
    // A fresh folder: an earlier run with the same process id may have left one.
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bw.toml");
    std::fs::write(&file, scene(0.05)).unwrap();
    let out = dir.join("out");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .args([
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let forces = std::fs::read_to_string(out.join("realisation_seed5/forces.csv")).unwrap();
    let rows: Vec<Vec<f64>> = forces
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    // The first row is the first step's (t = dt).
    assert!(rows[0][0] < 1e-3, "{:?}", rows[0]);
    let last = rows.last().unwrap();
    assert!(last[0] > 0.04 && last[1] > 0.0, "{last:?}");
    // Per unit of the pulse factor: within 5 % from the first step to 0.05 s.
    let per = |r: &Vec<f64>| r[1] / (std::f64::consts::PI * r[0]).sin();
    let early = &rows[0];
    assert!(
        (per(last) / per(early) - 1.0).abs() < 0.05,
        "{early:?} {last:?}"
    );
    // The wall's overturning moment about the caisson's heel, the wave's part (the wall's
    // moment less the blocks' share), per unit of the pulse: Goda's M_P (by hand in
    // crates/goda) times the 6 m slice, within 5 %, at every row.
    let goda = breakwater::physics::goda::goda(&breakwater::physics::goda::GodaInput {
        hd: Some(3.0),
        t: 8.0,
        h: 5.0,
        h_prime: 3.0,
        d: 2.5,
        hc: 1.5,
        ..breakwater::physics::goda::GodaInput::paper()
    })
    .unwrap();
    let hand = goda.mp * 6.0;
    let worst = rows
        .iter()
        .map(|r| ((r[7] - r[8]) / (std::f64::consts::PI * r[0]).sin() / hand - 1.0).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "the wall's wave moment about the heel per unit pulse: {:.4e} N m at t = {:.3} s, Goda's M_P x 6 m = {hand:.4e} N m; worst row {:.2} %",
        (last[7] - last[8]) / (std::f64::consts::PI * last[0]).sin(),
        last[0],
        100.0 * worst
    );
    assert!(worst < 0.05, "{worst}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn run_options_a_study_refuses() {
    let dir = std::env::temp_dir().join(format!("bw-study-opts-{}", std::process::id()));
    // A fresh folder: an earlier run with the same process id may have left one.
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bw.toml");
    std::fs::write(&file, scene(0.01)).unwrap();
    for (args, want) in [
        (vec!["--precision", "f32"], "runs in f64"),
        (
            vec!["--realisations", "0"],
            "--realisations must be 1 to 100",
        ),
        (vec!["--out", "/proc/bw-no"], "/proc/bw-no"),
    ] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_breakwater"))
            .args(["run", file.to_str().unwrap()])
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(want) && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn pack_writes_a_state_that_a_scene_loads() {
    let dir = std::env::temp_dir().join(format!("bw-pack-cli-{}", std::process::id()));
    // A fresh folder: an earlier run with the same process id may have left one.
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bw.toml");
    std::fs::write(&file, scene(0.01)).unwrap();
    let state = dir.join("state.json");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .args(["pack", file.to_str().unwrap(), "--seed", "9", "--out"])
        .arg(&state)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(text.contains("at rest"), "{text}");
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&state).unwrap()).unwrap();
    assert_eq!(v["seed"], 9);
    assert_eq!(v["blocks"].as_array().unwrap().len(), 2);
    // A scene of seed 9 naming it loads; the scene's own seed 5 does not.
    let with = |seed: u64| {
        scene(0.01)
            .replace("seed = 5", &format!("seed = {seed}"))
            .replace("[breakwater]\n", "[breakwater]\npacked = \"state.json\"\n")
    };
    std::fs::write(&file, with(9)).unwrap();
    breakwater::scene::load(&file).expect("the packed scene loads");
    std::fs::write(&file, with(5)).unwrap();
    assert!(breakwater::scene::load(&file).is_err());
    // A bad --max-time is an error, not a run.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .args(["pack", file.to_str().unwrap(), "--max-time", "0"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--max-time must be a positive"));
    std::fs::remove_dir_all(&dir).ok();
}

/// The settling apart from the wave's response: with the wave's loads starting at 0.03 s, the
/// blocks' motion before it is reported as the settling and is the motion of the same
/// realisation without any wave (the control) over the same time; the response columns start
/// from the pose at 0.03 s, and the summary names the start.
#[test]
fn the_settling_before_the_wave_is_reported_apart_and_is_the_controls_motion() {
    let dir = std::env::temp_dir().join(format!("bw-settle-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let run = |name: &str, text: String| {
        let file = dir.join(format!("{name}.toml"));
        std::fs::write(&file, text).unwrap();
        let out = dir.join(name);
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_breakwater"))
            .args([
                "run",
                file.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ])
            // One thread each: the two runs go at once (the results do not depend on it).
            .args(["--seed", "11", "--threads", "1"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let blocks = std::fs::read_to_string(out.join("realisation_seed11/blocks.csv")).unwrap();
        let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
        (
            blocks,
            summary,
            String::from_utf8_lossy(&o.stdout).to_string(),
        )
    };
    let column = |csv: &str, name: &str| -> Vec<f64> {
        let mut lines = csv.lines();
        let k = lines
            .next()
            .unwrap()
            .split(',')
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("no column {name}"));
        lines
            .filter(|l| !l.starts_with("mean"))
            .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
            .collect()
    };
    // A short pulse (20 ms) that would move the blocks at once if it acted before its start.
    let started = scene(0.06).replace(
        "[wave]\n",
        "[wave]\nstart = 0.03\nloading = 0.02\nunloading = 0.0\n",
    );
    // The control: no wave, to the wave's start.
    let control = scene(0.03)
        .replace("[wave]\n", "")
        .replace("[wave.goda]", "[unused]");
    let control = control.split("[unused]").next().unwrap().to_string();
    let ((blocks, summary, stdout), (_, control_summary, _)) = std::thread::scope(|sc| {
        let a = sc.spawn(|| run("started", started));
        let b = sc.spawn(|| run("control", control));
        (a.join().unwrap(), b.join().unwrap())
    });
    assert_eq!(column(&summary, "wave_start_s"), vec![0.03], "{summary}");
    assert!(
        stdout.contains("settling before the wave (to 0.03 s)"),
        "{stdout}"
    );
    // To 1e-6 m (summary.csv's digits): the largest settling against the control's largest
    // motion to the same time. Measured 2026-12-24: 9.7e-5 and 9.6e-5 m (the control's steps
    // land on its end at 0.03 s, the started run's go on: its last settling sample is 0.5 ms
    // earlier).
    let settling = column(&summary, "max_settling_displacement_m")[0];
    let still = column(&control_summary, "max_displacement_m")[0];
    let moved = column(&summary, "max_displacement_m")[0];
    eprintln!("settling {settling:.6} m, the control's {still:.6} m, under the wave {moved:.6} m");
    assert!(settling > 0.0, "the blocks settle");
    assert!(
        (settling - still).abs() <= 2e-6,
        "settling {settling} vs the control's {still}: the wave acted before its start?"
    );
    // The pulse acts from its start: the response is the wave's, not the settling's.
    assert!(
        moved > 10.0 * settling,
        "under the wave {moved} vs settling {settling}"
    );
    // Per block, the settling columns are there and at most the largest.
    for d in column(&blocks, "settling_displacement_m") {
        assert!(d <= settling + 1e-4, "{d}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
