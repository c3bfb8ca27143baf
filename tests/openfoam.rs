//! The OpenFOAM partner with real OpenFOAM (interFoam v1912, Debian's `openfoam`) on the flume
//! of `cases/openfoam_flume/`: a slab of the DEM stands behind the flume's caisson patch and
//! takes its pressures every window.
//!
//! Without OpenFOAM these tests say so and pass, unless `BREAKWATER_REQUIRE_OPENFOAM=1` (CI).

mod common;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn have_openfoam() -> bool {
    let ok = Command::new("interFoam")
        .arg("-help")
        .env("WM_PROJECT_DIR", "/usr/share/openfoam")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        assert!(
            std::env::var("BREAKWATER_REQUIRE_OPENFOAM").as_deref() != Ok("1"),
            "OpenFOAM (interFoam) is required (BREAKWATER_REQUIRE_OPENFOAM=1) but not on PATH"
        );
        eprintln!("OpenFOAM (interFoam) is not on PATH: skipped");
    }
    ok
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bw-openfoam-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn flume() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("cases/openfoam_flume")
        .display()
        .to_string()
}

/// A slab 2 m wide and 25 m tall (the patch's height) behind the caisson patch, coupled for
/// `end` seconds in windows of 0.05 s.
fn scene(end: f64, timeout: f64) -> String {
    format!(
        r#"title = "slab behind the OpenFOAM flume's caisson patch"
[time]
end = {end}
output_interval = 0.05
[effects]
gravity = false
bonds = "elastic"
[[bodies]]
name = "slab"
shape = "plate"
size = [2.0, 2.0, 25.0]
diameter = 1.0
position = [-1.25, 0.0, 12.5]
[[planes]]
name = "caisson_face"
point = [0.0, 0.0, 0.0]
normal = [-1.0, 0.0, 0.0]
[wave]
direction = [1.0, 0.0, 0.0]
swl = 15.0
[wave.goda]
hd = 3.0
t = 12.0
h = 15.0
h_prime = 15.0
d = 15.0
hc = 10.0
[cosim]
window = 0.05
[cosim.dem]
wave = true
wave_points = 100
[cosim.openfoam]
name = "flume"
case = "{case}"
patch = "caisson"
still_water_level = 15.0
slice_width = {width}
timeout = {timeout}
pressure = "total"
[[cosim.connect]]
from = "flume.wave_elevation"
to = "dem.wave_elevation"
[[cosim.connect]]
from = "flume.wave_pressure"
to = "dem.wave_pressure"
"#,
        case = flume(),
        width = SLICE_WIDTH,
    )
}

/// The width the DEM's wave load gives the slab: its particles' projected outline (three
/// columns 0.707 m apart, radius 0.5 m: 2.414 m) less the gaps the exposure grid leaves,
/// measured here from the load's own tributary areas (see `slab_width_as_loaded`).
const SLICE_WIDTH: f64 = 2.3361;

fn nc_values(path: &Path, var: &str) -> Vec<f64> {
    let f = netcdf::open(path).unwrap();
    f.variable(var)
        .unwrap_or_else(|| panic!("{var} in {}", path.display()))
        .get_values::<f64, _>(..)
        .unwrap()
}

#[test]
fn slab_width_as_loaded() {
    // The slice width the scene gives: the load's areas over the slab's outline height.
    let d = scratch("width");
    let file = d.join("scene.toml");
    std::fs::write(&file, scene(1.0, 60.0)).unwrap();
    let s = breakwater::scene::load(&file).unwrap();
    let built = breakwater::setup::build(&s, "<test>").unwrap();
    let w = &breakwater::loads::wave::wave_load(&s.loads, &built.load_context())
        .unwrap()
        .unwrap();
    let p = &built.model.particles;
    let x: Vec<[f64; 3]> = p.iter().map(|q| q.x).collect();
    let r: Vec<f64> = p.iter().map(|q| q.radius).collect();
    let area: f64 = breakwater::loads::shadow_areas(&x, &r, &w.loaded, w.direction, w.cell)
        .iter()
        .sum();
    let z0 = p.iter().map(|q| q.x[2] - q.radius).fold(f64::MAX, f64::min);
    let z1 = p.iter().map(|q| q.x[2] + q.radius).fold(f64::MIN, f64::max);
    let width = area / (z1 - z0);
    assert!(
        (width - SLICE_WIDTH).abs() < 1e-4,
        "the loaded width is {width:.5} m"
    );
}

#[test]
fn a_coupled_run_exchanges_every_window_at_one_time_and_the_forces_agree() {
    if !have_openfoam() {
        return;
    }
    let d = scratch("coupled");
    let file = d.join("scene.toml");
    std::fs::write(&file, scene(1.0, 60.0)).unwrap();
    let out = d.join("out");
    let r = Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(
        r.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&r.stderr)
    );
    // Every window exchanged once, both sides at the same time.
    let log = std::fs::read_to_string(out.join("openfoam/breakwater/exchange.csv")).unwrap();
    let rows: Vec<Vec<f64>> = log
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 20, "{log}");
    for (k, row) in rows.iter().enumerate() {
        let t = (k + 1) as f64 * 0.05;
        assert_eq!(row[0], (k + 1) as f64);
        assert!((row[1] - t).abs() < 1e-12, "master at {} s", row[1]);
        assert!(
            (row[2] - t).abs() < 1e-9,
            "OpenFOAM at {} s, the master at {t} s",
            row[2]
        );
        assert_eq!(row[3], 100.0, "faces");
    }
    let nc = out.join("run.nc");
    let times = nc_values(&nc, "window_time");
    assert_eq!(times.len(), 21, "the start and 20 windows");
    // The force the DEM received each window against OpenFOAM's own forces function object
    // (its pressure force per metre times the slab's loaded width). The gap is the load
    // mapping's: the profile through the face centres sampled at the particles' heights.
    let received = nc_values(&nc, "exchange_dem_wave_force");
    let openfoam = nc_values(&nc, "exchange_flume_patch_force");
    let mut worst: f64 = 0.0;
    for k in 1..times.len() {
        let rel = (received[k] - openfoam[k]) / openfoam[k];
        worst = worst.max(rel.abs());
        assert!(
            rel.abs() < 5e-3,
            "window {k}: the DEM received {:.6e} N, OpenFOAM's patch force is {:.6e} N ({rel:.2e})",
            received[k],
            openfoam[k]
        );
    }
    eprintln!("worst relative gap between the DEM's and OpenFOAM's force: {worst:.2e}");
    // The solver is gone.
    let pid = foam_pid(&out);
    assert!(gone(pid));
    assert!(stdout.contains("co-simulation: 20 windows"), "{stdout}");
    // The energy books: the wave's work on the slab is dissipated (damping, the plane's
    // contact), not created.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let (work, dissipated) = common::work_and_dissipated(&summary);
    assert!(
        dissipated >= 0.0 && work > 0.0,
        "work {work} J, dissipated {dissipated} J"
    );
}

/// The solver's pid, from its log's header.
fn foam_pid(out: &Path) -> u32 {
    let log = std::fs::read_to_string(out.join("openfoam/log.interFoam")).unwrap_or_default();
    log.lines()
        .find_map(|l| l.strip_prefix("PID    : "))
        .and_then(|p| p.trim().parse().ok())
        .unwrap_or_else(|| panic!("no PID in log.interFoam:\n{log}"))
}

/// Whether process `pid` has ended (gone, or a zombie its parent has not reaped).
fn gone(pid: u32) -> bool {
    zombie(pid) || !Path::new(&format!("/proc/{pid}")).exists()
}

fn zombie(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .map(|s| s.split_whitespace().nth(2) == Some("Z"))
        .unwrap_or(true)
}

/// Starts a long coupled run, waits for five windows, sends `signal` to the solver (or, with
/// `to_master`, to the run itself), and returns the run's exit, its stderr, the seconds it
/// took after the signal, its folder and the solver's pid.
fn disturb(
    name: &str,
    timeout: f64,
    signal: i32,
    to_master: bool,
) -> (bool, String, f64, PathBuf, u32) {
    let d = scratch(name);
    let file = d.join("scene.toml");
    std::fs::write(&file, scene(20.0, timeout)).unwrap();
    let out = d.join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let csv = out.join("openfoam/breakwater/exchange.csv");
    let start = Instant::now();
    while std::fs::read_to_string(&csv).map_or(0, |s| s.lines().count()) < 6 {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no five windows in 120 s"
        );
        if let Some(status) = child.try_wait().unwrap() {
            let r = child.wait_with_output().unwrap();
            panic!(
                "the run ended ({status}) before five windows: {}",
                String::from_utf8_lossy(&r.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let pid = foam_pid(&out);
    let target = if to_master { child.id() } else { pid };
    // SAFETY: a signal to the run this test started, or to its solver.
    assert_eq!(unsafe { libc::kill(target as i32, signal) }, 0);
    let hit = Instant::now();
    let r = child.wait_with_output().unwrap();
    let took = hit.elapsed().as_secs_f64();
    (
        r.status.success(),
        String::from_utf8_lossy(&r.stderr).to_string(),
        took,
        out,
        pid,
    )
}

#[test]
fn killing_openfoam_mid_run_stops_the_master_with_its_log_and_keeps_the_outputs() {
    if !have_openfoam() {
        return;
    }
    let (ok, stderr, took, out, pid) = disturb("kill", 60.0, libc::SIGKILL, false);
    assert!(!ok, "the run must fail");
    assert!(stderr.contains("OpenFOAM stopped"), "{stderr}");
    assert!(stderr.contains("log.interFoam"), "{stderr}");
    assert!(took < 10.0, "the master took {took:.1} s to notice");
    assert!(gone(pid));
    // The windows exchanged so far are in the NetCDF file, readable.
    let times = nc_values(&out.join("run.nc"), "window_time");
    assert!(times.len() >= 6, "{} windows kept", times.len());
    let received = nc_values(&out.join("run.nc"), "exchange_dem_wave_force");
    assert!(received[1..].iter().all(|f| *f > 2e6), "{received:?}");
}

#[test]
fn a_stalled_openfoam_times_out_and_is_stopped() {
    if !have_openfoam() {
        return;
    }
    // SIGSTOP: the solver hangs without dying.
    let (ok, stderr, took, out, pid) = disturb("stall", 3.0, libc::SIGSTOP, false);
    assert!(!ok, "the run must fail");
    assert!(stderr.contains("within the timeout of 3 s"), "{stderr}");
    assert!(took < 15.0, "the master took {took:.1} s");
    // Stopped by the master (a stopped process still dies of SIGKILL).
    std::thread::sleep(Duration::from_millis(500));
    assert!(gone(pid));
    assert!(nc_values(&out.join("run.nc"), "window_time").len() >= 6);
}

#[test]
fn a_case_without_the_coupling_or_the_patch_is_refused_with_its_file() {
    if !have_openfoam() {
        return;
    }
    let d = scratch("bad");
    // A copy of the flume whose controlDict lacks the include.
    let case = d.join("case");
    for sub in ["system", "constant", "0.orig"] {
        std::fs::create_dir_all(case.join(sub)).unwrap();
        for f in std::fs::read_dir(Path::new(&flume()).join(sub)).unwrap() {
            let f = f.unwrap().path();
            std::fs::copy(&f, case.join(sub).join(f.file_name().unwrap())).unwrap();
        }
    }
    let control = case.join("system/controlDict");
    let text = std::fs::read_to_string(&control).unwrap();
    std::fs::write(
        &control,
        text.replace("#includeIfPresent \"breakwaterCoupling\"", ""),
    )
    .unwrap();
    let run = |scene_text: String, out: &str| {
        let file = d.join(format!("{out}.toml"));
        std::fs::write(&file, scene_text).unwrap();
        let r = Command::new(env!("CARGO_BIN_EXE_breakwater"))
            .arg("run")
            .arg(&file)
            .arg("--out")
            .arg(d.join(out))
            .output()
            .unwrap();
        assert!(!r.status.success());
        String::from_utf8_lossy(&r.stderr).to_string()
    };
    let case_s = case.display().to_string();
    let e = run(scene(1.0, 60.0).replace(&flume(), &case_s), "no_include");
    assert!(
        e.contains("controlDict") && e.contains("#includeIfPresent \"breakwaterCoupling\""),
        "{e}"
    );
    let e = run(
        scene(1.0, 60.0).replace("patch = \"caisson\"", "patch = \"seawall\""),
        "no_patch",
    );
    assert!(e.contains("has no patch \"seawall\""), "{e}");
    let e = run(
        scene(1.0, 60.0).replace("slice_width = ", "slice_width = -"),
        "bad_width",
    );
    assert!(e.contains("cosim.openfoam.slice_width"), "{e}");
}

#[test]
fn ctrl_c_stops_the_run_and_openfoam_and_keeps_the_outputs() {
    if !have_openfoam() {
        return;
    }
    let (ok, stderr, took, out, pid) = disturb("interrupt", 60.0, libc::SIGINT, true);
    assert!(!ok, "an interrupted run exits with an error");
    assert!(stderr.contains("interrupted"), "{stderr}");
    assert!(took < 10.0, "the run took {took:.1} s to stop");
    std::thread::sleep(Duration::from_millis(500));
    assert!(gone(pid), "OpenFOAM outlived the run");
    assert!(nc_values(&out.join("run.nc"), "window_time").len() >= 6);
}

#[test]
fn the_wave_pressure_is_openfoams_less_the_still_waters() {
    if !have_openfoam() {
        return;
    }
    // pressure = "wave": the still water's rho g (swl - z) is taken off every face, and its
    // force off OpenFOAM's. In the still flume (the waves take 24 s to arrive) both are left
    // with the case's own departure from the exact hydrostatic pressure: small against the
    // still water's force, and the same on both sides.
    let d = scratch("wave");
    let file = d.join("scene.toml");
    std::fs::write(
        &file,
        scene(0.25, 60.0).replace("pressure = \"total\"", "pressure = \"wave\""),
    )
    .unwrap();
    let out = d.join("out");
    let r = Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let nc = out.join("run.nc");
    let still = 1030.0 * 9.81 * 15.0 * 15.0 / 2.0 * SLICE_WIDTH;
    let received = nc_values(&nc, "exchange_dem_wave_force");
    let openfoam = nc_values(&nc, "exchange_flume_patch_force");
    let pressure = nc_values(&nc, "exchange_flume_wave_pressure");
    assert_eq!(received.len(), 6);
    for k in 1..6 {
        assert!(
            openfoam[k].abs() < 0.01 * still,
            "window {k}: {} N left of {still} N",
            openfoam[k]
        );
        assert!(
            (received[k] - openfoam[k]).abs() < 2e-3 * still,
            "window {k}: the DEM received {} N, OpenFOAM less the still water {} N",
            received[k],
            openfoam[k]
        );
        // Every face's pressure is within 1 kPa of zero (the still water's is up to 152 kPa).
        let row = &pressure[k * 100..(k + 1) * 100];
        assert!(
            row.iter().all(|p| p.abs() < 1e3),
            "window {k}: {:?}",
            row.iter().fold(0.0f64, |a, p| a.max(p.abs()))
        );
    }
}

#[test]
fn a_coupled_run_restarts_from_its_checkpoint_with_openfoam_at_the_same_time() {
    if !have_openfoam() {
        return;
    }
    let d = scratch("restart");
    let file = d.join("scene.toml");
    std::fs::write(&file, scene(1.0, 60.0)).unwrap();
    let run = |out: &Path, extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_breakwater"))
            .arg("run")
            .arg(&file)
            .arg("--out")
            .arg(out)
            .args(extra)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    // Uninterrupted.
    let whole = d.join("whole");
    let r = run(&whole, &[]).wait_with_output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    // Checkpoints every 0.5 s; the run is interrupted (SIGINT, as Ctrl-C) after 13 windows,
    // then restarted from the checkpoint at 0.5 s (an interrupted co-simulation writes no
    // checkpoint of its own: the fluid has no fields at that time). (A SIGKILL of the run left
    // run.nc unreadable to HDF5 in one try: NetCDF-4's own limit, see issue 14.)
    let cut = d.join("cut");
    let mut child = run(&cut, &["--checkpoint-every", "0.5"]);
    let csv = cut.join("openfoam/breakwater/exchange.csv");
    let start = Instant::now();
    while std::fs::read_to_string(&csv).map_or(0, |s| s.lines().count()) < 14 {
        assert!(start.elapsed() < Duration::from_secs(120), "no 13 windows");
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(cut.join("checkpoint.json").exists());
    let pid = foam_pid(&cut);
    // SAFETY: a signal to the run this test started.
    assert_eq!(unsafe { libc::kill(child.id() as i32, libc::SIGINT) }, 0);
    let r = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(stderr.contains("--restart"), "{stderr}");
    let since = Instant::now();
    while !gone(pid) {
        assert!(
            since.elapsed() < Duration::from_secs(5),
            "OpenFOAM outlived its master"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let r = Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .arg("run")
        .arg("--restart")
        .arg(cut.join("checkpoint.json"))
        .output()
        .unwrap();
    assert!(
        r.status.success(),
        "{}{}",
        String::from_utf8_lossy(&r.stdout),
        String::from_utf8_lossy(&r.stderr)
    );
    let nc = |dir: &Path, v: &str| nc_values(&dir.join("run.nc"), v);
    let times = nc(&cut, "window_time");
    assert_eq!(times.len(), 21, "{times:?}");
    for (k, t) in times.iter().enumerate() {
        assert!((t - 0.05 * k as f64).abs() < 1e-9, "window {k} at {t}");
    }
    // OpenFOAM went on from its fields at 0.5 s: its force is the uninterrupted run's.
    let (a, b) = (
        nc(&whole, "exchange_flume_patch_force"),
        nc(&cut, "exchange_flume_patch_force"),
    );
    let mut worst: f64 = 0.0;
    for k in 1..21 {
        let rel = (a[k] - b[k]).abs() / a[k];
        worst = worst.max(rel);
        assert!(
            rel < 1e-4,
            "window {k}: {} against {} ({rel:.1e})",
            b[k],
            a[k]
        );
    }
    eprintln!("restarted OpenFOAM's patch force against the uninterrupted run's: {worst:.1e}");
    let dem = nc(&cut, "exchange_dem_wave_force");
    for k in 1..21 {
        assert!(((dem[k] - b[k]) / b[k]).abs() < 5e-3, "window {k}");
    }
    // The exchange log: windows 1 to 13 or more, then 11 to 20 again after the restart.
    let log = std::fs::read_to_string(&csv).unwrap();
    let windows: Vec<u64> = log
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    let restart = windows.iter().rposition(|w| *w == 11).unwrap();
    assert_eq!(
        windows[restart..],
        (11..=20).collect::<Vec<u64>>()[..],
        "{log}"
    );
}

#[test]
fn openfoam_dies_with_a_killed_master() {
    if !have_openfoam() {
        return;
    }
    // SIGKILL leaves the master no clean-up: the solver goes by its parent-death signal.
    let (ok, _, _, _, pid) = disturb("orphan", 60.0, libc::SIGKILL, true);
    assert!(!ok);
    let since = Instant::now();
    while !gone(pid) {
        assert!(
            since.elapsed() < Duration::from_secs(5),
            "OpenFOAM outlived its killed master"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// A block of the DEM (8 m x 2 m x 4 m of 1 m particles, in a slice 4 m wide) in the steady
/// current of `cases/openfoam_channel/` (1 m/s, a closed channel full of water), coupled
/// with `armour = true` for 20 windows of 0.05 s after 5 s of the fluid alone.
fn channel_scene(alpha: f64, beta: f64) -> String {
    format!(
        r#"title = "a block in the channel's current, its forces from the fluid's field"
[time]
end = 1.0
output_interval = 0.05
[effects]
gravity = false
contacts = false
bonds = "elastic"
[[bodies]]
name = "block"
shape = "plate"
size = [8.0, 2.0, 4.0]
diameter = 1.0
position = [20.0, 0.0, -4.0]
[cosim]
window = 0.05
[cosim.dem]
armour = true
[cosim.openfoam]
name = "channel"
case = "{case}"
patch = "outlet"
still_water_level = 8.0
slice_width = 4.0
pressure = "total"
spin_up = 5.0
timeout = 60
armour = true
armour_x_origin = 0.0
van_gent_alpha = {alpha}
van_gent_beta = {beta}
[[cosim.connect]]
from = "channel.armour_force"
to = "dem.armour_force"
"#,
        case = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("cases/openfoam_channel")
            .display()
    )
}

/// The rows of a recorded exchange signal of `width` values per window.
fn nc_rows(path: &Path, var: &str, width: usize) -> Vec<Vec<f64>> {
    nc_values(path, var)
        .chunks(width)
        .map(|c| c.to_vec())
        .collect()
}

#[test]
fn the_blocks_take_the_fluids_field_and_it_matches_openfoams_own_forces() {
    if !have_openfoam() {
        return;
    }
    let run_on = |name: &str, alpha: f64, beta: f64, backend: &str, end: f64| {
        let d = scratch(name);
        let file = d.join("scene.toml");
        let text = channel_scene(alpha, beta).replace("end = 1.0", &format!("end = {end}"));
        std::fs::write(&file, text).unwrap();
        let out = d.join("out");
        let r = Command::new(env!("CARGO_BIN_EXE_breakwater"))
            .arg("run")
            .arg(&file)
            .arg("--out")
            .arg(&out)
            .arg("--backend")
            .arg(backend)
            .output()
            .unwrap();
        assert!(
            r.status.success(),
            "{}{}",
            String::from_utf8_lossy(&r.stdout),
            String::from_utf8_lossy(&r.stderr)
        );
        out
    };
    let run = |name: &str, alpha: f64, beta: f64| run_on(name, alpha, beta, "cpu", 1.0);
    let out = run("armour", 1000.0, 1.1);
    // The zone: 64 cells of 1 m x 0.5 m (32 m^2 of the 1 m deep flume, 128 m^3 in the 4 m
    // slice) around the block's 64 m^3: porosity 1 - 64 / 128 = 0.5.
    let porosity =
        std::fs::read_to_string(out.join("openfoam/breakwater/armour_porosity")).unwrap();
    let v: Vec<f64> = porosity
        .split_whitespace()
        .map(|w| w.parse().unwrap())
        .collect();
    assert!(
        (v[0] - 0.5).abs() < 1e-9 && (v[2] - 32.0).abs() < 1e-9,
        "{porosity}"
    );
    let nc = out.join("run.nc");
    let resistance = nc_rows(&nc, "exchange_channel_armour_resistance", 2);
    let fk = nc_rows(&nc, "exchange_channel_armour_froude_krylov", 2);
    let porous = nc_rows(&nc, "exchange_channel_porous_force", 2);
    let zone_fk = nc_values(&nc, "exchange_channel_zone_froude_krylov");
    let received = nc_rows(&nc, "exchange_dem_armour_received", 3);
    let velocity = nc_rows(&nc, "exchange_channel_armour_velocity", 2);
    assert_eq!(received.len(), 21, "the start and 20 windows");
    let (mut worst_r, mut worst_fk): (f64, f64) = (0.0, 0.0);
    for k in 1..21 {
        // The DEM held each window the mean of the field's forces at its start and end.
        let total = |k: usize| resistance[k][0] + fk[k][0];
        let held = 0.5 * (total(k - 1) + total(k));
        assert!(
            (received[k][0] - held).abs() < 1e-9 * held.abs(),
            "window {k}: the DEM applied {} N, the field gave {held} N",
            received[k][0]
        );
        // The resistance the particles take against OpenFOAM's own porous force, and their
        // Froude-Krylov force against -(1 - n) times the zone's integral of dp/dx: the gap is
        // the sampling (interpolated at the particles' centres against the cells' values).
        let r = resistance[k][0] / porous[k][0] - 1.0;
        let f = fk[k][0] / zone_fk[k] - 1.0;
        worst_r = worst_r.max(r.abs());
        worst_fk = worst_fk.max(f.abs());
        assert!(
            r.abs() < 0.05,
            "window {k}: resistance {:.4e} N against OpenFOAM's {:.4e} N",
            resistance[k][0],
            porous[k][0]
        );
        assert!(
            f.abs() < 0.05,
            "window {k}: Froude-Krylov {:.4e} N against the zone's {:.4e} N",
            fk[k][0],
            zone_fk[k]
        );
        // Downstream, both.
        assert!(resistance[k][0] > 0.0 && fk[k][0] > 0.0);
    }
    // The block, pushed downstream, gained the momentum of what it was given.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let (work, dissipated) = common::work_and_dissipated(&summary);
    assert!(work > 0.0, "the field's work on the block: {work} J");
    // The books close: with no damping or contacts nothing is dissipated, and the remainder is
    // the leapfrog's kinetic energy at the half step, F v dt / 2 (46 kN x 0.3 m/s x 4e-5 s / 2
    // = 0.3 J): within 1e-4 of the work, of either sign.
    assert!(
        dissipated.abs() < 1e-4 * work,
        "work {work} J, remainder {dissipated} J"
    );
    // The porous layer slows the current where the block stands; with a resistance 1e6 times
    // weaker the current there is the channel's own 1 m/s.
    let slow = velocity[20][0];
    let control = run("control", 1e-3, 1.1e-6);
    let free = nc_rows(
        &control.join("run.nc"),
        "exchange_channel_armour_velocity",
        2,
    )[20][0];
    assert!(
        (free - 1.0).abs() < 0.05,
        "the current without the layer's resistance: {free} m/s"
    );
    assert!(
        slow < 0.6 * free,
        "in the layer {slow} m/s, without it {free} m/s"
    );
    // The GPU applies the held forces as the CPU does: the field's work on the block over the
    // first two windows (the same steps, the same forces) agrees to 1e-9.
    let work_at = |out: &Path, t: f64| -> f64 {
        let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
        let row: Vec<f64> = csv
            .lines()
            .skip(1)
            .map(|l| {
                l.split(',')
                    .map(|v| v.parse().unwrap())
                    .collect::<Vec<f64>>()
            })
            .find(|r| (r[0] - t).abs() < 1e-9)
            .unwrap();
        row[6]
    };
    if common::gpu_available(true) {
        let gpu = run_on("armour-gpu", 1000.0, 1.1, "gpu", 0.1);
        let (c, g) = (work_at(&out, 0.1), work_at(&gpu, 0.1));
        assert!(
            c > 0.0 && (g - c).abs() < 1e-9 * c,
            "the field's work to 0.1 s: CPU {c} J, GPU {g} J"
        );
        eprintln!("the field's work to 0.1 s: CPU {c:.9e} J, GPU {g:.9e} J");
    }
    eprintln!(
        "armour in the current: porosity {:.3}, worst gaps to OpenFOAM's own forces {worst_r:.2e} (resistance) and {worst_fk:.2e} (Froude-Krylov); the current at the block {slow:.3} m/s in the layer, {free:.3} m/s without its resistance",
        v[0]
    );
}
