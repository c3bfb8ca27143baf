//! Hostile input (issue 30): every sub-command's numeric arguments and every numeric key of
//! the scenes users start from, each set in turn to values no one should give (0, -1, 1e-300,
//! 1e300, NaN, infinity, integers past their type's range). What must hold for every one: no
//! panic, no hang, and either a clear refusal (exit 2, an `error:` line that names what is
//! wrong) or a run that reports its cost first and stops on SIGINT with its checkpoint.
//!
//! Bounded in time: the CLI cases spend at most `CLI_BUDGET` in all, the scene cases
//! `SCENE_BUDGET`; each case has its own timeout, and a case past it is a failure (a hang),
//! unless it is a run that printed its estimate and then stopped on SIGINT.

use std::io::Read;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Numbers no one should give, as a user would type them.
const HOSTILE: &[&str] = &[
    "0",
    "-1",
    "1e-300",
    "1e300",
    "-1e300",
    "nan",
    "inf",
    "-inf",
    "4294967297",
    "18446744073709551616",
];

const SCENE: &str = r#"
title = "hostile"
[time]
end = 0.002
output_interval = 0.001
[effects]
bonds = "fracture"
[[bodies]]
shape = "tetrapod"
type = "0.5t"
particles = 60
position = [0.0, 0.0, 0.0]
lowest_surface = 0.002
velocity = [0.0, 0.0, -2.0]
angular_velocity = [0.0, 0.0, 0.0]
[[planes]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
"#;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bw-hostile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// How one invocation ended.
struct Ended {
    code: Option<i32>,
    stdout: String,
    stderr: String,
    /// It was still running at the timeout and was sent SIGINT.
    interrupted: bool,
}

/// Runs `args`, reading its output; past `timeout` it gets SIGINT and must end within 20 s.
fn run(args: &[String], timeout: Duration) -> Ended {
    let mut child = Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let t_out = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = out.read_to_string(&mut s);
        s
    });
    let t_err = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err.read_to_string(&mut s);
        s
    });
    let t0 = Instant::now();
    let mut interrupted = false;
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if !interrupted && t0.elapsed() > timeout {
            interrupted = true;
            unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
        }
        if interrupted && t0.elapsed() > timeout + Duration::from_secs(20) {
            let _ = child.kill();
            panic!("{args:?}: still running 20 s after SIGINT (a hang)");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    Ended {
        code: status.code(),
        stdout: t_out.join().unwrap(),
        stderr: t_err.join().unwrap(),
        interrupted,
    }
}

/// What every ending must be: no panic, no signal death; a refusal with its message; a run
/// stopped at the timeout only after it said what it would cost.
fn judge(args: &[String], e: &Ended) {
    let all = format!("{}\n{}", e.stdout, e.stderr);
    assert!(
        !all.contains("panicked") && e.code != Some(101),
        "{args:?}: panic: {}",
        e.stderr
    );
    let Some(code) = e.code else {
        panic!("{args:?}: killed by a signal: {}", e.stderr)
    };
    if e.interrupted {
        assert!(
            e.stdout.contains("estimate:") || all.contains("interrupted"),
            "{args:?}: ran past its timeout without an estimate: {all}"
        );
        assert!(
            code == 130 || code == 0 || code == 2,
            "{args:?}: exit {code} after SIGINT: {all}"
        );
        return;
    }
    match code {
        0 => assert!(
            !e.stdout.contains("NaN") && !e.stdout.contains("inf "),
            "{args:?}: a result with NaN or infinity: {}",
            e.stdout
        ),
        2 => {
            let msg = e.stderr.trim();
            assert!(
                msg.starts_with("error") && msg.len() > 20,
                "{args:?}: a refusal without a message: {msg}"
            );
        }
        130 => {}
        c => panic!("{args:?}: exit {c}: {all}"),
    }
}

/// A command line with `flag` set to `value` and the rest of `base` as given.
fn with(base: &[&str], flag: &str, value: &str) -> Vec<String> {
    let mut v: Vec<String> = base.iter().map(|s| s.to_string()).collect();
    match v.iter().position(|a| a == flag) {
        Some(i) => v[i + 1] = value.to_string(),
        None => {
            v.push(flag.to_string());
            v.push(value.to_string());
        }
    }
    v
}

const CLI_BUDGET: Duration = Duration::from_secs(60);

#[test]
fn every_numeric_argument_of_every_command_is_refused_or_run_without_a_panic() {
    let d = tmp("cli");
    let scene = d.join("s.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let s = scene.to_str().unwrap().to_string();
    let out = |k: usize| d.join(format!("o{k}")).display().to_string();
    let goda = [
        "goda",
        "--hd",
        "10",
        "--t",
        "12",
        "--h",
        "15",
        "--h-prime",
        "10",
        "--d",
        "8",
        "--hc",
        "5",
    ];
    let packed = d.join("packed.json").display().to_string();
    // A breakwater scene: the six-block heap (the default's fifteen blocks pack in twice the
    // time, and any breakwater does for the arguments' checks).
    let breakwater_scene = d.join("default_heap.toml");
    std::fs::write(
        &breakwater_scene,
        include_str!("../cases/default_heap.toml"),
    )
    .unwrap();
    let bw_scene = breakwater_scene.display().to_string();
    // (base command, its numeric flags); a base with "OUT" gets a fresh folder per case.
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            goda.to_vec(),
            vec![
                "--hd",
                "--t",
                "--h",
                "--h-prime",
                "--d",
                "--hc",
                "--beta",
                "--h13",
                "--slope",
                "--rho",
                "--b",
            ],
        ),
        (
            [&goda[..], &["--takahashi", "--bm", "20"]].concat(),
            vec!["--bm"],
        ),
        (
            vec!["run", &s, "--out", "OUT"],
            vec![
                "--threads",
                "--end",
                "--checkpoint-every",
                "--seed",
                "--jobs",
            ],
        ),
        (
            vec![
                "sweep",
                "--velocities",
                "1",
                "--particles",
                "60",
                "--out",
                "OUT",
            ],
            vec!["--velocities", "--particles", "--seeds"],
        ),
        (
            vec![
                "bench",
                "freefall",
                "--blocks",
                "1",
                "--particles",
                "60",
                "--steps",
                "5",
                "--repeat",
                "1",
            ],
            vec![
                "--blocks",
                "--steps",
                "--threads",
                "--particles",
                "--repeat",
            ],
        ),
        (
            vec![
                "plate",
                "cases/plate_impact_1.2.toml",
                "--plate-diameter",
                "0.1",
                "--block-particles",
                "60",
                "--end",
                "0.0005",
                "--out",
                "OUT",
            ],
            vec![
                "--plate-diameter",
                "--block-particles",
                "--plate-thickness",
                "--rebar-cover",
                "--lattice-angle",
                "--velocities",
                "--end",
                "--threads",
            ],
        ),
        (
            vec!["pack", &bw_scene, "--max-time", "0.05", "--out", &packed],
            vec!["--seed", "--max-time", "--threads"],
        ),
    ];
    let t0 = Instant::now();
    let mut n = 0;
    let mut interrupted = 0;
    for (base, flags) in &cases {
        for flag in flags {
            for value in HOSTILE {
                let mut args = with(base, flag, value);
                if let Some(i) = args.iter().position(|a| a == "OUT") {
                    args[i] = out(n);
                }
                // A whole packing (`--max-time 1e300` packs until the blocks rest) takes
                // about 5 s.
                let timeout = if args[0] == "pack" { 15 } else { 3 };
                let e = run(&args, Duration::from_secs(timeout));
                if args[0] == "pack" && e.code == Some(3) {
                    // pack's own status: written, but still moving at --max-time.
                    assert!(e.stdout.contains("still moving"), "{args:?}: {}", e.stdout);
                    n += 1;
                    continue;
                }
                judge(&args, &e);
                n += 1;
                if e.interrupted {
                    eprintln!("ran until SIGINT after its estimate: {args:?}");
                    interrupted += 1;
                }
                assert!(
                    t0.elapsed() < CLI_BUDGET * 2,
                    "the CLI cases took {:?} after {n} cases (budget {CLI_BUDGET:?})",
                    t0.elapsed()
                );
            }
        }
    }
    eprintln!(
        "{n} command lines in {:.1} s, {interrupted} stopped by SIGINT after their estimate",
        t0.elapsed().as_secs_f64()
    );
    std::fs::remove_dir_all(&d).ok();
}

/// Every numeric leaf of a TOML document, as (dotted key for messages, path to it).
fn numeric_leaves(
    v: &toml::Value,
    key: String,
    out: &mut Vec<(String, Vec<Step>)>,
    path: Vec<Step>,
) {
    match v {
        toml::Value::Integer(_) | toml::Value::Float(_) => out.push((key, path)),
        toml::Value::Table(t) => {
            for (k, x) in t {
                let mut p = path.clone();
                p.push(Step::Key(k.clone()));
                let name = if key.is_empty() {
                    k.clone()
                } else {
                    format!("{key}.{k}")
                };
                numeric_leaves(x, name, out, p);
            }
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                let mut p = path.clone();
                p.push(Step::Index(i));
                numeric_leaves(x, format!("{key}[{i}]"), out, p);
            }
        }
        _ => {}
    }
}

#[derive(Clone)]
enum Step {
    Key(String),
    Index(usize),
}

fn at<'a>(v: &'a mut toml::Value, path: &[Step]) -> &'a mut toml::Value {
    path.iter().fold(v, |v, s| match s {
        Step::Key(k) => v.get_mut(k.as_str()).unwrap(),
        Step::Index(i) => v.get_mut(*i).unwrap(),
    })
}

const SCENE_BUDGET: Duration = Duration::from_secs(40);

/// Each numeric key of the small test scene, of the drop case, of a plate case (at a coarse
/// resolution) and of the built-in default breakwater (its wave and breakwater tables), set to each hostile value: parsed, checked, built, its cost estimated, and,
/// where all of that passes, stepped 20 times. Every outcome is a value or a clear error; a
/// panic or a case past its timeout fails.
#[test]
fn every_numeric_scene_key_gives_a_clear_error_or_a_sane_run() {
    let plate = std::fs::read_to_string("cases/plate_impact_1.2.toml")
        .unwrap()
        .replace("diameter = 0.05", "diameter = 0.2")
        .replace("particles = 2000", "particles = 60");
    let drop_case = std::fs::read_to_string("cases/drop_80t_0.5m.toml").unwrap();
    let bases = [
        ("small", SCENE.to_string()),
        ("drop", drop_case),
        ("plate", plate),
        ("default", breakwater::scene::DEFAULT_SCENE.to_string()),
    ];
    let values: Vec<toml::Value> = [0.0, -1.0, 1e-300, 1e300, -1e300, f64::NAN, f64::INFINITY]
        .iter()
        .map(|&f| toml::Value::Float(f))
        .chain(
            [0i64, -1, i64::MAX]
                .iter()
                .map(|&i| toml::Value::Integer(i)),
        )
        .collect();
    let t0 = Instant::now();
    let (mut n, mut refused, mut ran) = (0, 0, 0);
    for (name, text) in &bases {
        let doc: toml::Value = toml::from_str(text).unwrap();
        let mut leaves = Vec::new();
        numeric_leaves(&doc, String::new(), &mut leaves, vec![]);
        for (key, path) in &leaves {
            for v in &values {
                let mut d = doc.clone();
                *at(&mut d, path) = v.clone();
                let text = toml::to_string(&d).unwrap();
                let shown = match v {
                    toml::Value::Float(f) => format!("{f:e}"),
                    other => other.to_string(),
                };
                let label = format!("{name}: {key} = {shown}");
                let (tx, rx) = std::sync::mpsc::channel();
                std::thread::spawn(move || {
                    let r = std::panic::catch_unwind(|| outcome(&text));
                    let _ = tx.send(r.map_err(|p| {
                        p.downcast_ref::<String>()
                            .cloned()
                            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                            .unwrap_or_default()
                    }));
                });
                match rx.recv_timeout(Duration::from_secs(20)) {
                    Ok(Ok(Ok(()))) => ran += 1,
                    Ok(Ok(Err(msg))) => {
                        assert!(
                            msg.len() > 20 && !msg.contains("NaN s"),
                            "{label}: an unclear error: {msg}"
                        );
                        refused += 1;
                    }
                    Ok(Err(p)) => panic!("{label}: panicked: {p}"),
                    Err(_) => panic!("{label}: no outcome in 20 s (a hang)"),
                }
                n += 1;
                assert!(
                    t0.elapsed() < SCENE_BUDGET * 2,
                    "the scene cases took {:?} after {n} cases (budget {SCENE_BUDGET:?})",
                    t0.elapsed()
                );
            }
        }
    }
    eprintln!(
        "{n} scenes in {:.1} s: {refused} refused with a message, {ran} built and stepped",
        t0.elapsed().as_secs_f64()
    );
}

/// A scene text through everything `check` and the first steps of `run` do: `Ok` when it
/// ran 20 steps with a finite state, else the error's message.
fn outcome(text: &str) -> Result<(), String> {
    use breakwater::engine::Backend;
    let s = breakwater::scene::parse(text, "hostile.toml").map_err(|e| e.to_string())?;
    // Resolutions far finer than the test's are refused by the memory estimate; the rest of
    // the bound is the test's own (it steps in one thread, 20 steps).
    let est = breakwater::setup::estimate::estimate(&s);
    if est.particles > 50_000.0 {
        return Err(format!("skipped: {} particles", est.particles));
    }
    let b = breakwater::setup::build(&s, "hostile.toml").map_err(|e| e.to_string())?;
    breakwater::cli::report_estimate(&b, &s.time, s.time.end, 1, Backend::Cpu, None, 1)
        .map_err(|e| e.to_string())?;
    let mut sim =
        breakwater::engine::build::<f64>(&b.model, Backend::Cpu).map_err(|e| e.to_string())?;
    // What `check` passed must run: a blow-up in the first steps is a value the checks let
    // through (`lowest_surface = 1e300`), a defect, not a refusal.
    for k in 0..20 {
        if let Err(e) = sim.step() {
            panic!("passed the checks, then failed at step {k}: {e}");
        }
    }
    let st = sim.state();
    // Silent nonsense is a defect, not a refusal: it fails the test as a panic does.
    assert!(
        !st.x
            .iter()
            .chain(st.v.iter())
            .flatten()
            .any(|c| !c.is_finite()),
        "a non-finite state after 20 steps without an error"
    );
    Ok(())
}
