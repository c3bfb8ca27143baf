//! Runs that never lose data (issue 14): each defect a hostile but ordinary user found,
//! reproduced through the command line and shown fixed.
//!
//! - an output folder is one run's at a time; a second run into it is refused and the first
//!   one's files stay whole; earlier outputs are refused without `--overwrite`; a stale lock
//!   from a killed run is reported and taken over;
//! - a restart checks what it continues before it touches a file: the folder's outputs must be
//!   its run's, `--end` after its time, its fields sane, its arrays the scene's, and flags that
//!   contradict it are errors;
//! - SIGINT with records closer than the time step still ends in a checkpoint and exit 130;
//! - kill -9 at 20 moments, and a run.nc torn as a crash inside an HDF5 flush can leave it:
//!   the restart is bitwise.

mod common;
use common::read_all;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const SCENE: &str = r#"
title = "data safety"
[time]
end = 0.02
output_interval = 0.001
[effects]
bonds = "fracture"
[[bodies]]
shape = "tetrapod"
type = "0.5t"
particles = 100
position = [0.0, 0.0, 0.0]
lowest_surface = 0.002
velocity = [0.0, 0.0, -2.0]
[[planes]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
"#;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bw-safety-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn bw(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .args(args)
        .output()
        .unwrap()
}

fn scene_file(dir: &Path, text: &str) -> String {
    let p = dir.join("s.toml");
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The error of a refused command: exit code 2, the message, no panic.
fn refused(o: &Output, want: &str) {
    let e = err(o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains(want), "expected {want:?} in: {e}");
    assert!(!e.contains("panicked"), "{e}");
}

fn ncdump_ok(path: &Path) {
    let o = Command::new("ncdump").arg("-h").arg(path).output().unwrap();
    assert!(o.status.success(), "{}", err(&o));
}

#[test]
fn a_second_run_into_a_busy_folder_is_refused_and_the_first_keeps_its_files() {
    let d = tmp("busy");
    let long = scene_file(&d, &SCENE.replace("end = 0.02", "end = 0.2"));
    let out = d.join("out");
    let mut first = Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .args(["run", &long, "--out", out.to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while !out.join("timeseries.csv").exists() {
        assert!(t0.elapsed().as_secs() < 60);
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let second = bw(&["run", &long, "--out", out.to_str().unwrap()]);
    refused(&second, "is in use by another run");
    assert!(err(&second).contains(&format!("pid {}", first.id())));
    // Not even --overwrite takes a live run's folder.
    let third = bw(&["run", &long, "--out", out.to_str().unwrap(), "--overwrite"]);
    refused(&third, "is in use by another run");
    assert!(first.wait().unwrap().success());
    ncdump_ok(&out.join("run.nc"));
    assert!(
        !out.join(".breakwater.lock").exists(),
        "the lock is released"
    );
    // Now the folder holds a finished run: refused without --overwrite, replaced with it.
    let again = bw(&["run", &long, "--out", out.to_str().unwrap()]);
    refused(&again, "holds an earlier run's outputs (run.nc");
    let short = scene_file(&d, SCENE);
    let o = bw(&["run", &short, "--out", out.to_str().unwrap(), "--overwrite"]);
    assert!(o.status.success(), "{}", err(&o));
    ncdump_ok(&out.join("run.nc"));
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_stale_lock_of_a_killed_run_is_reported_and_taken_over() {
    let d = tmp("stale");
    let s = scene_file(&d, SCENE);
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap();
    std::fs::write(
        out.join(".breakwater.lock"),
        format!("pid 4294967290\nhost {}\nstarted 0\n", host.trim()),
    )
    .unwrap();
    let o = bw(&["run", &s, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", err(&o));
    assert!(
        err(&o).contains("a stale lock (pid 4294967290"),
        "{}",
        err(&o)
    );
    assert!(!out.join(".breakwater.lock").exists());
    std::fs::remove_dir_all(&d).ok();
}

/// A finished run with a checkpoint at 0.01 s, for the restart checks.
fn checkpointed(name: &str) -> (PathBuf, PathBuf, String) {
    let d = tmp(name);
    let s = scene_file(&d, SCENE);
    let out = d.join("out");
    let o = bw(&[
        "run",
        &s,
        "--out",
        out.to_str().unwrap(),
        "--checkpoint-every",
        "0.01",
    ]);
    assert!(o.status.success(), "{}", err(&o));
    let ck = out.join("checkpoint.json");
    assert!(ck.is_file());
    (d, out, s)
}

/// A checkpoint's JSON with `content_hash` made to match its content (FNV-1a of the JSON
/// before the field, closed with `}`), as breakwater writes it.
fn sign(mut w: serde_json::Value) -> String {
    w.as_object_mut().unwrap().remove("content_hash");
    let body = serde_json::to_string(&w).unwrap();
    let h = breakwater::output::csv::fnv1a(breakwater::output::csv::FNV_START, body.as_bytes());
    format!(
        "{},\"content_hash\":\"{h:016x}\"}}",
        &body[..body.len() - 1]
    )
}

/// HDF5 is not crash-safe: a kill inside a flush can leave `run.nc` unreadable (seen once, in
/// a coupled run). A checkpoint keeps a copy of the synced file; the restart puts it back and
/// ends bit for bit where the uninterrupted run ended, though the file it found was torn.
#[test]
fn a_torn_run_nc_is_restored_from_its_checkpoints_copy() {
    let (d, out, _) = checkpointed("torn");
    let nc = out.join("run.nc");
    let copy = out.join("run.nc.checkpoint");
    ncdump_ok(&copy);
    let reference = read_all(&nc);
    let ref_csv = std::fs::read(out.join("timeseries.csv")).unwrap();
    // Tear the file as a crash inside a flush might: its superblock and first metadata gone.
    let mut bytes = std::fs::read(&nc).unwrap();
    bytes[..4096].fill(0xA5);
    std::fs::write(&nc, &bytes).unwrap();
    let o = Command::new("ncdump").arg("-h").arg(&nc).output().unwrap();
    assert!(!o.status.success(), "the torn file still reads");
    let ck = out.join("checkpoint.json");
    let o = bw(&["run", "--restart", ck.to_str().unwrap()]);
    assert!(o.status.success(), "{}", err(&o));
    assert!(
        read_all(&nc) == reference,
        "run.nc differs from the uninterrupted run's"
    );
    assert_eq!(std::fs::read(out.join("timeseries.csv")).unwrap(), ref_csv);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_restart_refuses_a_folder_another_run_wrote_and_touches_nothing() {
    let (d, out, _) = checkpointed("mixed");
    // Another run's outputs in a second folder, with the first run's checkpoint copied in.
    let other = d.join("other");
    std::fs::write(
        d.join("s2.toml"),
        SCENE
            .replace("title = \"data safety\"", "title = \"another\"")
            .replace("velocity = [0.0, 0.0, -2.0]", "velocity = [0.0, 0.0, -2.5]"),
    )
    .unwrap();
    let o = bw(&[
        "run",
        d.join("s2.toml").to_str().unwrap(),
        "--out",
        other.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", err(&o));
    std::fs::copy(out.join("checkpoint.json"), other.join("checkpoint.json")).unwrap();
    let before = (
        std::fs::read(other.join("run.nc")).unwrap(),
        std::fs::read(other.join("timeseries.csv")).unwrap(),
    );
    let o = bw(&[
        "run",
        "--restart",
        other.join("checkpoint.json").to_str().unwrap(),
        "--end",
        "0.03",
    ]);
    refused(&o, "it is the output of another run");
    let after = (
        std::fs::read(other.join("run.nc")).unwrap(),
        std::fs::read(other.join("timeseries.csv")).unwrap(),
    );
    assert!(before == after, "a refused restart wrote to the folder");
    // The CSV alone from another run (the NetCDF file its own) is caught by its hash.
    let mixed = d.join("mixed");
    std::fs::create_dir_all(&mixed).unwrap();
    for f in ["checkpoint.json", "run.nc"] {
        std::fs::copy(out.join(f), mixed.join(f)).unwrap();
    }
    let mut csv = std::fs::read(other.join("timeseries.csv")).unwrap();
    csv.extend_from_slice(&std::fs::read(other.join("timeseries.csv")).unwrap());
    std::fs::write(mixed.join("timeseries.csv"), csv).unwrap();
    let o = bw(&[
        "run",
        "--restart",
        mixed.join("checkpoint.json").to_str().unwrap(),
        "--end",
        "0.03",
    ]);
    refused(&o, "another run wrote it");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_restart_checks_its_time_fields_arrays_and_flags() {
    let (d, out, _) = checkpointed("fields");
    let ck = out.join("checkpoint.json");
    let ck_s = ck.to_str().unwrap().to_string();
    // --end not after the checkpoint's time (0.01 s).
    refused(
        &bw(&["run", "--restart", &ck_s, "--end", "0.005"]),
        "give a later --end",
    );
    refused(
        &bw(&["run", "--restart", &ck_s, "--end", "0.01"]),
        "give a later --end",
    );
    // Flags that contradict the checkpoint.
    refused(
        &bw(&["run", "--restart", &ck_s, "--precision", "f32"]),
        "leave out --precision",
    );
    refused(
        &bw(&["run", "--restart", &ck_s, "--backend", "gpu"]),
        "leave out --backend",
    );
    refused(
        &bw(&["run", "--restart", &ck_s, "--out", d.to_str().unwrap()]),
        "leave out --out",
    );
    refused(
        &bw(&["run", "--restart", &ck_s, "--overwrite"]),
        "--overwrite starts a new run",
    );
    // Edited fields: each an error naming it, the folder untouched.
    let original = std::fs::read_to_string(&ck).unwrap();
    let v: serde_json::Value = serde_json::from_str(&original).unwrap();
    let count = std::cell::Cell::new(0);
    let edit = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut w = v.clone();
        f(&mut w);
        count.set(count.get() + 1);
        // The edited checkpoint sits in the run's folder so the outputs match; it is signed
        // again (its content hash made to match), as a tool that writes wrong fields would.
        let p = out.join(format!("edited{}.json", count.get()));
        std::fs::write(&p, sign(w)).unwrap();
        p.display().to_string()
    };
    let csv_before = std::fs::read(out.join("timeseries.csv")).unwrap();
    let cases: Vec<(String, &str)> = vec![
        (edit(&|w| w["version"] = 99.into()), "version 99"),
        (edit(&|w| w["time"] = (-1.0).into()), "field time is -1"),
        (
            edit(&|w| w["precision"] = "f32".into()),
            "the checkpoint is f64, the engine f32",
        ),
        (
            edit(&|w| {
                let x = w["snapshot"]["Cpu"]["v"].as_array_mut().unwrap();
                x.pop();
            }),
            "the checkpoint's v has 100 entries, the scene needs 101",
        ),
        (
            edit(&|w| w["backend"] = "tpu".into()),
            "field backend: Some(\"tpu\")",
        ),
        (edit(&|w| w["scene_text"] = "title = 1".into()), "s.toml"),
    ];
    for (p, want) in &cases {
        let o = bw(&["run", "--restart", p, "--end", "0.03"]);
        let e = err(&o);
        assert_eq!(o.status.code(), Some(2), "{want}: {e}");
        assert!(e.contains(want), "{want:?} not in: {e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    assert_eq!(
        std::fs::read(out.join("timeseries.csv")).unwrap(),
        csv_before
    );
    // The untouched checkpoint still continues.
    let o = bw(&["run", "--restart", &ck_s, "--end", "0.03"]);
    assert!(o.status.success(), "{}", err(&o));
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn sigint_with_records_closer_than_the_time_step_ends_in_a_checkpoint() {
    let d = tmp("sigint-dense");
    // Records every 1e-8 s, a hundredth of the step.
    let s = scene_file(
        &d,
        &SCENE
            .replace(
                "output_interval = 0.001",
                "output_interval = 1e-8\nframe_interval = 0.01",
            )
            .replace("end = 0.02", "end = 0.01"),
    );
    let out = d.join("out");
    let child = Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .args(["run", &s, "--out", out.to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while std::fs::read_to_string(out.join("timeseries.csv")).map_or(0, |t| t.lines().count()) < 50
    {
        assert!(t0.elapsed().as_secs() < 60);
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap()
        .success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", err(&o));
    assert!(out.join("checkpoint.json").is_file());
    ncdump_ok(&out.join("run.nc"));
    assert!(!out.join(".breakwater.lock").exists());
    std::fs::remove_dir_all(&d).ok();
}

/// A fixed time step is checked against every law that limits it, before the run, on both
/// backends (they share the check): bonds, contacts of loose particles, contacts of a rigid
/// block, a spinning rigid block.
#[test]
fn an_unstable_fixed_step_is_refused_for_each_law_on_both_backends() {
    let d = tmp("fixed-dt");
    let with = |bonds: &str, body: &str, dt: &str| {
        format!(
            "[time]\nend = 0.01\nfixed_dt = {dt}\n[effects]\nbonds = \"{bonds}\"\n[[bodies]]\nshape = \"tetrapod\"\ntype = \"80t\"\nparticles = 100\nposition = [0.0, 0.0, 0.0]\nlowest_surface = 0.01\nvelocity = [0.0, 0.0, -3.0]\n{body}\n[[planes]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n"
        )
    };
    for (name, text, want) in [
        (
            "bonds",
            with("elastic", "", "1e-3"),
            "the bonds' elastic stability limit",
        ),
        (
            "loose",
            with("none", "", "1e-3"),
            "a tenth of the Hertz contact duration",
        ),
        (
            "rigid",
            with("none", "rigid = true", "1e-3"),
            "a tenth of the Hertz contact duration",
        ),
        (
            "spinning",
            with(
                "none",
                "rigid = true\nangular_velocity = [0.0, 0.0, 200.0]",
                "5e-4",
            ),
            "0.05 rad per step for rigid body 0",
        ),
    ] {
        let f = d.join(format!("{name}.toml"));
        std::fs::write(&f, &text).unwrap();
        for backend in ["cpu", "gpu"] {
            for cmd in [vec!["check"], vec!["run", "--backend", backend, "--out"]] {
                let mut args: Vec<String> = cmd.iter().map(|s| s.to_string()).collect();
                if cmd[0] == "run" {
                    args.push(d.join(format!("out-{name}")).display().to_string());
                }
                args.push(f.display().to_string());
                let o = Command::new(env!("CARGO_BIN_EXE_breakwater"))
                    .args(&args)
                    .output()
                    .unwrap();
                let e = err(&o);
                assert_eq!(o.status.code(), Some(2), "{name} {args:?}: {e}");
                assert!(
                    e.contains("time.fixed_dt") && e.contains(want),
                    "{name}: {e}"
                );
            }
        }
    }
    // A step within every limit runs.
    let f = d.join("ok.toml");
    std::fs::write(&f, with("none", "rigid = true", "5e-5")).unwrap();
    let o = bw(&["check", f.to_str().unwrap()]);
    assert!(o.status.success(), "{}", err(&o));
    std::fs::remove_dir_all(&d).ok();
}

/// kill -9 at 20 moments of a run with checkpoints (spread over the run by a fixed
/// pseudo-random sequence): every time the NetCDF file, the CSV (all but a torn last line) and
/// the checkpoint are readable and agree, and the restart ends bit for bit where the
/// uninterrupted run ended.
#[test]
fn kill_9_at_twenty_moments_and_every_restart_is_bitwise() {
    let d = tmp("kill9");
    let text = SCENE
        .replace("end = 0.02", "end = 0.03")
        .replace("output_interval = 0.001", "output_interval = 0.0002");
    let s = scene_file(&d, &text);
    let run = |out: &Path| {
        vec![
            "run".to_string(),
            s.clone(),
            "--out".into(),
            out.display().to_string(),
            "--checkpoint-every".into(),
            "0.002".into(),
        ]
    };
    let reference = d.join("reference");
    let t0 = std::time::Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .args(run(&reference))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", err(&o));
    let wall = t0.elapsed().as_secs_f64();
    let ref_nc = read_all(&reference.join("run.nc"));
    let ref_csv = std::fs::read(reference.join("timeseries.csv")).unwrap();
    let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut killed_with_checkpoint = 0;
    for k in 0..20 {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let at = wall * (0.05 + 0.9 * ((seed >> 11) as f64 / (1u64 << 53) as f64));
        let out = d.join(format!("killed{k}"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_breakwater"))
            .args(run(&out))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_secs_f64(at));
        let _ = child.kill(); // SIGKILL
        let status = child.wait().unwrap();
        let ck = out.join("checkpoint.json");
        if !ck.exists() {
            // Killed before the first checkpoint: nothing to continue; a new run replaces it.
            let o = bw(&[
                "run",
                &s,
                "--out",
                out.to_str().unwrap(),
                "--overwrite",
                "--checkpoint-every",
                "0.002",
            ]);
            assert!(o.status.success(), "{k}: {}", err(&o));
        } else {
            killed_with_checkpoint += 1;
            // Readable and consistent as left, and so is the checkpoint's copy of run.nc.
            ncdump_ok(&out.join("run.nc"));
            ncdump_ok(&out.join("run.nc.checkpoint"));
            let c: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&ck).unwrap()).unwrap();
            let csv = std::fs::read(out.join("timeseries.csv")).unwrap();
            assert!(csv.len() as u64 >= c["csv_bytes"].as_u64().unwrap(), "{k}");
            let whole = csv.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            assert_eq!(
                &csv[..whole],
                &ref_csv[..whole],
                "{k}: the CSV's whole lines"
            );
            let o = bw(&["run", "--restart", ck.to_str().unwrap()]);
            assert!(o.status.success(), "{k} ({status}): {}", err(&o));
        }
        assert!(
            read_all(&out.join("run.nc")) == ref_nc,
            "{k}: run.nc differs from the uninterrupted run's"
        );
        assert_eq!(
            std::fs::read(out.join("timeseries.csv")).unwrap(),
            ref_csv,
            "{k}: CSV"
        );
        std::fs::remove_dir_all(&out).ok();
    }
    eprintln!("20 kills in a {wall:.2} s run, {killed_with_checkpoint} after a checkpoint");
    assert!(killed_with_checkpoint >= 10, "{killed_with_checkpoint}");
    std::fs::remove_dir_all(&d).ok();
}

/// Resources are checked before anything is built or run: a thread count beyond the machine,
/// a scene beyond its memory (refused in well under a second, not after minutes of filling),
/// implausible material constants, gravity, positions and steps (each naming its key and
/// range, and allowed when the scene says it means it), a run that cannot end, and a warning
/// with the estimate for a very long one.
#[test]
fn resources_and_implausible_values_are_refused_up_front_naming_the_cause() {
    let d = tmp("resources");
    let s = scene_file(&d, SCENE);
    refused(
        &bw(&[
            "run",
            &s,
            "--threads",
            "100000",
            "--out",
            d.join("o1").to_str().unwrap(),
        ]),
        "--threads 100000: this machine runs",
    );
    assert!(
        !d.join("o1").exists(),
        "nothing is created for a refused run"
    );
    let t0 = std::time::Instant::now();
    let big = SCENE.replace("particles = 100", "particles = 10000000000");
    let f = scene_file(&d, &big);
    refused(
        &bw(&["check", &f]),
        "bodies[0].particles: the scene needs about 1.000e10 particles",
    );
    assert!(t0.elapsed().as_secs_f64() < 5.0, "{:?}", t0.elapsed());
    let with_material = |extra: &str| {
        format!(
            "{}\n[materials.concrete]\n{extra}\n{}",
            SCENE.split("[time]").next().unwrap(),
            &SCENE[SCENE.find("[time]").unwrap()..]
        )
    };
    for (text, want) in [
        (
            with_material("density = 1e300"),
            "materials.concrete.density: 1e300 kg/m^3 is outside the plausible range",
        ),
        (
            with_material("young = 1e300"),
            "materials.concrete.young: 1e300 Pa is outside the plausible range",
        ),
        (
            SCENE.replace(
                "output_interval = 0.001",
                "output_interval = 0.001\ndt_max = 1e-300",
            ),
            "time.dt_max: 1e-300 s is outside",
        ),
        (
            SCENE.replace("bonds = \"fracture\"", "bonds = \"fracture\"\ng = 1e30"),
            "effects.g: 1e30 m/s^2 is outside",
        ),
        (
            SCENE.replace("position = [0.0, 0.0, 0.0]", "position = [1e300, 0.0, 0.0]"),
            "bodies[0].position: 1e300 m is outside",
        ),
    ] {
        let f = scene_file(&d, &text);
        refused(&bw(&["check", &f]), want);
        refused(
            &bw(&["run", &f, "--out", d.join("o2").to_str().unwrap()]),
            want,
        );
        assert!(!d.join("o2").join("run.nc").exists());
    }
    // Meant: allowed per key, and then the run that cannot end is refused for what it is.
    let meant = format!(
        "allow_implausible = [\"materials.concrete.young\"]\n{}",
        with_material("young = 1e300")
    );
    let f = scene_file(&d, &meant);
    refused(&bw(&["check", &f]), "more than any run can take");
    let dense = format!(
        "allow_implausible = [\"materials.concrete.density\"]\n{}",
        with_material("density = 30000.0")
    );
    let o = bw(&["check", &scene_file(&d, &dense)]);
    assert!(o.status.success(), "{}", err(&o));
    // A long run is warned of, with its estimate, and still allowed.
    let long = SCENE.replace("end = 0.02", "end = 20000.0");
    let o = bw(&["check", &scene_file(&d, &long)]);
    assert!(o.status.success(), "{}", err(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("estimate: ") && out.contains("steps per simulated second"),
        "{out}"
    );
    assert!(
        err(&o).contains("warning: this run will take about"),
        "{}",
        err(&o)
    );
    std::fs::remove_dir_all(&d).ok();
}

/// An output folder that cannot be made says so once, with what was being done.
#[test]
fn an_output_folder_that_cannot_be_made_says_why_once() {
    let d = tmp("notdir");
    let s = scene_file(&d, SCENE);
    std::fs::write(d.join("file"), "x").unwrap();
    let o = bw(&[
        "run",
        &s,
        "--out",
        d.join("file").join("out").to_str().unwrap(),
    ]);
    refused(&o, "cannot create the output folder: Not a directory");
    assert_eq!(err(&o).matches("Not a directory").count(), 1, "{}", err(&o));
    std::fs::remove_dir_all(&d).ok();
}

// ---- Issue 30: a restart that finishes the run, bounded records, no crash on any input ----

/// The CSV's last record time, 0 while it has none.
fn last_csv_time(dir: &Path) -> f64 {
    std::fs::read_to_string(dir.join("timeseries.csv"))
        .ok()
        .and_then(|t| {
            t.lines()
                .rev()
                .filter(|l| !l.starts_with('#') && !l.starts_with("time"))
                .find_map(|l| l.split(',').next()?.parse().ok())
        })
        .unwrap_or(0.0)
}

/// The checkpoint's simulated time, if it has one.
fn checkpoint_time(dir: &Path) -> Option<f64> {
    let text = std::fs::read_to_string(dir.join("checkpoint.json")).ok()?;
    serde_json::from_str::<serde_json::Value>(&text).ok()?["time"].as_f64()
}

/// Waits (at most 60 s) until `ready` holds.
fn wait_for(what: &str, ready: impl Fn() -> bool) {
    let t0 = std::time::Instant::now();
    while !ready() {
        assert!(t0.elapsed().as_secs() < 60, "60 s without {what}");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}

/// Owned arguments as the `&str`s `bw` and `spawn` take.
fn strs(a: &[String]) -> Vec<&str> {
    a.iter().map(|s| s.as_str()).collect()
}

fn spawn(args: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Point 1: `run F --end T`, SIGINT, then the printed "continue with" line as it stands: the
/// restart ends at T (not at the scene's end), exit 0, and says what it carries on with.
#[test]
fn following_the_interrupts_own_hint_finishes_the_run_to_its_end() {
    let d = tmp("hint");
    let s = scene_file(&d, SCENE); // the scene ends at 0.02 s
    let out = d.join("out");
    let child = spawn(&["run", &s, "--out", out.to_str().unwrap(), "--end", "0.3"]);
    // Interrupted past the scene's own end, so a restart that forgot --end cannot go on.
    wait_for("a record past 0.03 s", || last_csv_time(&out) >= 0.03);
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", err(&o));
    let e = err(&o);
    let hint = e
        .split("continue with: ")
        .nth(1)
        .expect("a continue-with line")
        .trim();
    let args: Vec<&str> = hint.split_whitespace().skip(1).collect(); // "breakwater ..."
    let o = bw(&args);
    assert!(o.status.success(), "{hint}: {}", err(&o));
    assert!(
        err(&o).contains("restart: continues to t = 0.3 s (the run's, from its checkpoint)"),
        "{}",
        err(&o)
    );
    assert!(
        (last_csv_time(&out) - 0.3).abs() < 1e-12,
        "{}",
        last_csv_time(&out)
    );
    std::fs::remove_dir_all(&d).ok();
}

/// Points 2 and the kill -9 acceptance: a run with checkpoints, killed; restarted with no
/// flags, it goes on writing checkpoints (more than one), is killed again, and the second
/// flagless restart ends where the first run was asked to, bitwise equal to an uninterrupted
/// run.
#[test]
fn a_restarted_run_killed_again_keeps_its_checkpoints_and_ends_bitwise() {
    let d = tmp("kill-twice");
    let s = scene_file(&d, SCENE);
    let args = |out: &Path| {
        vec![
            "run".to_string(),
            s.clone(),
            "--out".into(),
            out.display().to_string(),
            "--end".into(),
            "0.3".into(),
            "--checkpoint-every".into(),
            "0.01".into(),
            "--threads".into(),
            "1".into(),
        ]
    };
    let reference = d.join("reference");
    let o = bw(&strs(&args(&reference)));
    assert!(o.status.success(), "{}", err(&o));
    let out = d.join("out");
    let a = args(&out);
    let mut child = spawn(&strs(&a));
    wait_for("a first checkpoint", || {
        checkpoint_time(&out).is_some_and(|t| t >= 0.02)
    });
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let first = checkpoint_time(&out).unwrap();
    let ck = out.join("checkpoint.json").display().to_string();
    let mut child = spawn(&["run", "--restart", &ck]);
    // The restart writes checkpoints on the run's own interval: two beyond the one it started
    // from (the defect wrote one and then none).
    wait_for("two more checkpoints in the restarted run", || {
        checkpoint_time(&out).is_some_and(|t| t >= first + 0.02 - 1e-9)
    });
    child.kill().unwrap();
    child.wait().unwrap();
    let c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&ck).unwrap()).unwrap();
    assert!(
        c["next_checkpoint"].as_f64().is_some(),
        "{}",
        c["next_checkpoint"]
    );
    assert_eq!(c["settings"]["end"].as_f64(), Some(0.3));
    let o = bw(&["run", "--restart", &ck]);
    assert!(o.status.success(), "{}", err(&o));
    assert!((last_csv_time(&out) - 0.3).abs() < 1e-12);
    assert!(
        read_all(&out.join("run.nc")) == read_all(&reference.join("run.nc")),
        "run.nc differs from the uninterrupted run's"
    );
    assert_eq!(
        std::fs::read(out.join("timeseries.csv")).unwrap(),
        std::fs::read(reference.join("timeseries.csv")).unwrap()
    );
    std::fs::remove_dir_all(&d).ok();
}

/// Point 3: a checkpoint interval below the floats' spacing ends (a checkpoint at every
/// record, warned of) and SIGTERM stops it; the catch-up loop never ended and ignored SIGTERM.
#[test]
fn a_checkpoint_interval_of_1e_300_ends_and_obeys_sigterm() {
    let d = tmp("ck-tiny");
    let s = scene_file(&d, SCENE);
    let out = d.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .args([
            "run",
            &s,
            "--out",
            out.to_str().unwrap(),
            "--checkpoint-every",
            "1e-300",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", err(&o));
    assert!(
        err(&o).contains("one is written at every record"),
        "{}",
        err(&o)
    );
    let long = d.join("out-long");
    let child = spawn(&[
        "run",
        &s,
        "--out",
        long.to_str().unwrap(),
        "--end",
        "0.3",
        "--checkpoint-every",
        "1e-300",
    ]);
    wait_for("a checkpoint", || {
        checkpoint_time(&long).is_some_and(|t| t > 0.005)
    });
    let t0 = std::time::Instant::now();
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", err(&o));
    assert!(t0.elapsed().as_secs_f64() < 10.0, "{:?}", t0.elapsed());
    std::fs::remove_dir_all(&d).ok();
}

/// Point 4: the output times are never one list: 1e-300 and 1e-12 are refused in well under
/// a second naming time.output_interval (no panic, no 80 GB allocation, no lock left); 1e-8
/// and a 1e5 s run state their records, frames and disk in the estimate.
#[test]
fn a_tiny_output_interval_is_refused_or_priced_records_frames_and_disk() {
    let d = tmp("records");
    for interval in ["1e-300", "1e-12"] {
        let f = scene_file(
            &d,
            &SCENE.replace(
                "output_interval = 0.001",
                &format!("output_interval = {interval}"),
            ),
        );
        let out = d.join(format!("o{interval}"));
        let t0 = std::time::Instant::now();
        let o = bw(&["run", &f, "--out", out.to_str().unwrap()]);
        refused(&o, "time.output_interval");
        assert!(t0.elapsed().as_secs_f64() < 5.0, "{:?}", t0.elapsed());
        assert!(!out.join(".breakwater.lock").exists());
        assert!(!out.join("run.nc").exists());
    }
    let f = scene_file(
        &d,
        &SCENE
            .replace("output_interval = 0.001", "output_interval = 1e-8")
            .replace("end = 0.02", "end = 0.01"),
    );
    let o = bw(&["check", &f]);
    assert!(o.status.success(), "{}", err(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("outputs: 1.000e6 records, 100002 frames, about 13.7 GB on disk"),
        "{stdout}"
    );
    // Each record costs a step: the estimate counts them (it said "about 1.0 s").
    assert!(stdout.contains("1.00e6 steps to 0.01 s"), "{stdout}");
    assert!(
        err(&o).contains("warning: the outputs will take about 13.7 GB"),
        "{}",
        err(&o)
    );
    let f = scene_file(&d, &SCENE.replace("end = 0.02", "end = 100000.0"));
    let o = bw(&["check", &f]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("1.000e8 records, 1.000e7 frames"),
        "{stdout}"
    );
    assert!(
        err(&o).contains("warning: the outputs will take about"),
        "{}",
        err(&o)
    );
    std::fs::remove_dir_all(&d).ok();
}

/// Point 5: a disk that fills up under a running run (a tmpfs filled by another writer) ends
/// in exit 2 with one message that names the full disk and the checkpoint to go on from, not
/// SIGSEGV in HDF5's exit handler; no partial file is left; after room is made, the restart
/// ends bitwise where an uninterrupted run ends; `--overwrite` removes a partial file left by
/// an earlier version. Needs root to mount the tmpfs: elsewhere it says so and checks only the
/// overwrite part.
#[test]
fn a_full_disk_ends_with_its_cause_keeps_the_checkpoint_and_leaves_no_partial_file() {
    let d = tmp("disk");
    let s = scene_file(&d, SCENE);
    // --overwrite takes the partial files of earlier versions and of this one.
    let o = bw(&["run", &s, "--out", d.join("ow").to_str().unwrap()]);
    assert!(o.status.success(), "{}", err(&o));
    for partial in [
        "checkpoint.tmp",
        "checkpoint.json.tmp",
        "run.nc.checkpoint.part",
    ] {
        std::fs::write(d.join("ow").join(partial), "x").unwrap();
    }
    let o = bw(&[
        "run",
        &s,
        "--out",
        d.join("ow").to_str().unwrap(),
        "--overwrite",
    ]);
    assert!(o.status.success(), "{}", err(&o));
    for partial in [
        "checkpoint.tmp",
        "checkpoint.json.tmp",
        "run.nc.checkpoint.part",
    ] {
        assert!(!d.join("ow").join(partial).exists(), "{partial} left");
    }
    let mnt = d.join("small");
    std::fs::create_dir_all(&mnt).unwrap();
    let mounted = Command::new("mount")
        .args([
            "-t",
            "tmpfs",
            "-o",
            "size=48M",
            "tmpfs",
            mnt.to_str().unwrap(),
        ])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("skipped the full-disk part: cannot mount a tmpfs here (needs root)");
        std::fs::remove_dir_all(&d).ok();
        return;
    }
    let result = std::panic::catch_unwind(|| {
        // A study's realisations each write their outputs: 100 of the default's (about 29 MB
        // each) do not fit on 48 MB, and are refused before any packing.
        let study = mnt.join("study");
        let o = bw(&[
            "run",
            "--default",
            "--realisations",
            "100",
            "--out",
            study.to_str().unwrap(),
        ]);
        refused(&o, "for the 100 realisations");
        assert!(!study.join("realisation_seed1").exists());
        let args = |out: &Path| {
            vec![
                "run".to_string(),
                s.clone(),
                "--out".into(),
                out.display().to_string(),
                "--end".into(),
                "1.0".into(),
                "--checkpoint-every".into(),
                "0.01".into(),
            ]
        };
        let reference = d.join("reference");
        let a = args(&reference);
        let o = bw(&strs(&a));
        assert!(o.status.success(), "{}", err(&o));
        let out = mnt.join("out");
        let a = args(&out);
        let child = spawn(&strs(&a));
        wait_for("a checkpoint", || checkpoint_time(&out).is_some());
        // Another writer fills the disk.
        let filler = mnt.join("filler");
        {
            use std::io::Write;
            let mut f = std::fs::File::create(&filler).unwrap();
            let block = vec![0u8; 1 << 16];
            while f.write_all(&block).is_ok() {}
        }
        let o = child.wait_with_output().unwrap();
        let e = err(&o);
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert!(!e.contains("panicked"), "{e}");
        assert!(
            e.contains(&format!("the disk holding {} has", out.display())),
            "{e}"
        );
        assert!(e.contains("continue with: breakwater run --restart"), "{e}");
        assert!(e.matches("No space left").count() <= 1, "{e}");
        let left: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp") || n.ends_with(".part"))
            .collect();
        assert!(left.is_empty(), "partial files left: {left:?}");
        assert!(!out.join(".breakwater.lock").exists());
        std::fs::remove_file(&filler).unwrap();
        let ck = out.join("checkpoint.json");
        let o = bw(&["run", "--restart", ck.to_str().unwrap()]);
        assert!(o.status.success(), "{}", err(&o));
        assert!(read_all(&out.join("run.nc")) == read_all(&reference.join("run.nc")));
        assert_eq!(
            std::fs::read(out.join("timeseries.csv")).unwrap(),
            std::fs::read(reference.join("timeseries.csv")).unwrap()
        );
    });
    let _ = Command::new("umount").arg(&mnt).status();
    std::fs::remove_dir_all(&d).ok();
    if let Err(p) = result {
        std::panic::resume_unwind(p);
    }
}

/// Point 6: the memory check reads the process's limits (`ulimit -v`), not only MemAvailable;
/// a scene file that never ends (/dev/zero) is refused after its first 16 MiB.
#[test]
fn memory_limits_and_endless_files_are_refused_up_front() {
    let d = tmp("limits");
    // 1.5e6 particles need about 4.5 GB; under a 1.5 GB address-space limit: refused.
    let f = scene_file(&d, &SCENE.replace("particles = 100", "particles = 1500000"));
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v 1500000 && exec {} check {f}",
            env!("CARGO_BIN_EXE_breakwater")
        ))
        .output()
        .unwrap();
    refused(
        &o,
        "bodies[0].particles: the scene needs about 1.500e6 particles",
    );
    let t0 = std::time::Instant::now();
    let o = bw(&["check", "/dev/zero"]);
    refused(&o, "/dev/zero: (file): cannot read: longer than 16 MiB");
    assert!(t0.elapsed().as_secs_f64() < 5.0);
    std::fs::remove_dir_all(&d).ok();
}

/// Point 7: values `check` let through: a lowest surface of 1e300 m (blew up at step 0), and,
/// allowed as implausible, a speed of 1e300 m/s ("inf steps", then sat at t = 0).
#[test]
fn values_that_cannot_run_are_refused_by_check() {
    let d = tmp("values");
    let f = scene_file(
        &d,
        &SCENE.replace("lowest_surface = 0.002", "lowest_surface = 1e300"),
    );
    refused(
        &bw(&["check", &f]),
        "bodies[0].lowest_surface: 1e300 m is outside the plausible range",
    );
    let f = scene_file(
        &d,
        &format!(
            "allow_implausible = [\"bodies[0].velocity\"]\n{}",
            SCENE.replace(
                "velocity = [0.0, 0.0, -2.0]",
                "velocity = [0.0, 0.0, -1e300]"
            )
        ),
    );
    refused(&bw(&["check", &f]), "cannot advance the time");
    refused(
        &bw(&["run", &f, "--out", d.join("o").to_str().unwrap()]),
        "cannot advance the time",
    );
    std::fs::remove_dir_all(&d).ok();
}

/// Point 8: the command line. `goda --t 1e-300` is refused (it printed NaN with exit 0); a
/// wave far beyond the breaking limit is warned of; `goda --json` into a closed pipe ends
/// quietly; `sweep --particles 0` and `bench freefall --blocks 100000` are refused (they
/// panicked in an `expect`).
#[test]
fn the_command_line_refuses_nonsense_and_survives_a_closed_pipe() {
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
    let with = |k: &str, v: &str| {
        let mut a: Vec<&str> = goda.to_vec();
        let i = a.iter().position(|x| *x == k).unwrap();
        a[i + 1] = v;
        bw(&a)
    };
    refused(&with("--t", "1e-300"), "no wave has this period and depth");
    let o = with("--hd", "40");
    assert!(o.status.success(), "{}", err(&o));
    assert!(
        err(&o).contains("warning: H_D = 40 m is 3.5 times the highest wave at h = 15 m"),
        "{}",
        err(&o)
    );
    let o = with("--hd", "10");
    assert!(!err(&o).contains("warning"), "{}", err(&o));
    // A reader that is gone before the first write.
    let mut a = goda.to_vec();
    a.push("--json");
    let mut child = Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .args(&a)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", err(&o));
    assert!(!err(&o).contains("panicked"), "{}", err(&o));
    let d = tmp("cli");
    refused(
        &bw(&["sweep", "--particles", "0", "--out", d.to_str().unwrap()]),
        "--particles must be at least 1",
    );
    refused(
        &bw(&["bench", "freefall", "--blocks", "100000"]),
        "--blocks 100000: give 1 to 10000 blocks",
    );
    refused(
        &bw(&[
            "bench",
            "freefall",
            "--blocks",
            "2",
            "--particles",
            "100000000",
        ]),
        "the benchmark's scene",
    );
    std::fs::remove_dir_all(&d).ok();
}

/// Point 9: a checkpoint's content is covered by its hash: an edited `snapshot.time` (it
/// shifted every later record) is refused, naming the field, and the folder is untouched.
#[test]
fn an_edited_checkpoint_is_refused_by_its_content_hash() {
    let (d, out, _) = checkpointed("hash");
    let ck = out.join("checkpoint.json");
    let text = std::fs::read_to_string(&ck).unwrap();
    let t = checkpoint_time(&out).unwrap();
    let edited = text.replace(&format!("\"time\":{t}"), &format!("\"time\":{}", t + 0.001));
    assert_ne!(edited, text);
    let p = out.join("edited.json");
    std::fs::write(&p, &edited).unwrap();
    let before = std::fs::read(out.join("timeseries.csv")).unwrap();
    let o = bw(&["run", "--restart", p.to_str().unwrap(), "--end", "0.03"]);
    refused(
        &o,
        "field content_hash: the content does not match its hash",
    );
    assert_eq!(std::fs::read(out.join("timeseries.csv")).unwrap(), before);
    // A checkpoint without the field (an older version's) is named as such.
    let unsigned = &text[..text.rfind(",\"content_hash\"").unwrap()];
    std::fs::write(&p, format!("{unsigned}}}")).unwrap();
    refused(
        &bw(&["run", "--restart", p.to_str().unwrap(), "--end", "0.03"]),
        "field content_hash: missing",
    );
    // The untouched checkpoint continues.
    let o = bw(&["run", "--restart", ck.to_str().unwrap(), "--end", "0.03"]);
    assert!(o.status.success(), "{}", err(&o));
    std::fs::remove_dir_all(&d).ok();
}

/// `pack` stopped by SIGINT (found when the default grew to fifteen blocks and a packing
/// outlasted the hostile-input test's timeout: it was killed by the signal): it finishes its
/// window, writes nothing, says so and exits 130.
#[test]
fn sigint_stops_a_packing_without_writing_a_state() {
    let d = tmp("pack-sigint");
    let scene = d.join("default.toml");
    std::fs::write(&scene, breakwater::scene::DEFAULT_SCENE).unwrap();
    let out = d.join("packed.json");
    let child = spawn(&[
        "pack",
        scene.to_str().unwrap(),
        "--max-time",
        "1e300",
        "--out",
        out.to_str().unwrap(),
    ]);
    std::thread::sleep(std::time::Duration::from_millis(1500));
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", err(&o));
    assert!(
        err(&o).contains("interrupted") && err(&o).contains("nothing written"),
        "{}",
        err(&o)
    );
    assert!(!out.exists(), "a state was written");
}
