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
        // The edited checkpoint sits in the run's folder so the outputs match.
        let p = out.join(format!("edited{}.json", count.get()));
        std::fs::write(&p, serde_json::to_string(&w).unwrap()).unwrap();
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
            .replace("output_interval = 0.001", "output_interval = 1e-8")
            .replace("end = 0.02", "end = 1.0"),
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
