//! Outputs: NetCDF read back against the engine, CF attributes by ncdump, reading as a user
//! would (Python netCDF4), VTK frames by a VTK reader, restart bit for bit, SIGINT. The run
//! loop is the one driver for both backends: the frame, reader and restart tests run on each
//! (the GPU on lavapipe in CI; they skip without a Vulkan driver unless BREAKWATER_REQUIRE_GPU=1).

mod common;
use breakwater::driver::{run, Precision, RunOptions};
use breakwater::engine::{self, Backend};
use common::read_all;
use std::path::{Path, PathBuf};

const SCENE: &str = r#"
title = "output test"
[time]
end = 0.006
output_interval = 0.0005
frame_interval = 0.002
[[bodies]]
shape = "tetrapod"
type = "5t"
particles = 120
position = [0.0, 0.0, 0.77]
velocity = [0.2, 0.0, -4.0]
[[planes]]
name = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
"#;

/// The scene as `backend` runs it: the GPU (lavapipe in CI, about 2 ms a step for this block)
/// to 3 ms, the CPU to 6 ms. These tests check what the outputs hold, not the physics over a
/// horizon (`tests/drop.rs` and `tests/gpu_parity.rs` do that): 3 ms still has frames before
/// and after the first failed bonds (312 at 2 ms) and room for a checkpoint at 2.5 ms.
fn scene_text(backend: Backend) -> String {
    match backend {
        Backend::Cpu => SCENE.to_string(),
        Backend::Gpu => SCENE.replace("end = 0.006", "end = 0.003"),
    }
}

/// Debian's HDF5 is not built thread-safe: the tests that open NetCDF files in this process
/// take turns.
static HDF5: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn hdf5_turn() -> std::sync::MutexGuard<'static, ()> {
    HDF5.lock().unwrap_or_else(|e| e.into_inner())
}

fn ext3(k: usize) -> Vec<netcdf::Extent> {
    vec![k.into(), (..).into(), (..).into()]
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bw-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn opts(out: &Path, every: Option<f64>, backend: Backend) -> RunOptions {
    RunOptions {
        precision: Precision::F64,
        threads: 2,
        out: Some(out.to_path_buf()),
        progress: false,
        backend,
        checkpoint_every: every,
        stop: None,
        scene_text: scene_text(backend),
        scene_file: "test.toml".to_string(),
        overwrite: false,
    }
}

fn run_scene(out: &Path, every: Option<f64>, backend: Backend) {
    let (s, b) = common::scene(&scene_text(backend));
    run(&s, &b, &opts(out, every, backend)).unwrap();
}

/// The scene's run on `backend`, made once for the tests that only read it (the GPU's is 19 s
/// on lavapipe).
fn shared_run(backend: Backend) -> &'static Path {
    static RUNS: [std::sync::OnceLock<PathBuf>; 2] =
        [std::sync::OnceLock::new(), std::sync::OnceLock::new()];
    RUNS[(backend == Backend::Gpu) as usize].get_or_init(|| {
        let out = tmp(&format!("shared-{}", backend.name()));
        let _turn = hdf5_turn();
        run_scene(&out, None, backend);
        out
    })
}

#[test]
fn netcdf_frames_equal_the_engine_state() {
    netcdf_frames_equal_the_engine_state_on(Backend::Cpu);
}

#[test]
fn netcdf_frames_equal_the_engine_state_gpu() {
    if common::gpu_available(true) {
        netcdf_frames_equal_the_engine_state_on(Backend::Gpu);
    }
}

fn netcdf_frames_equal_the_engine_state_on(backend: Backend) {
    let out = shared_run(backend);
    // The same output loop by hand: advance to each output time, frame every 4th. The energy
    // read between windows does not step, so an engine that never reads it matches bit for bit.
    let (s, b) = common::scene(&scene_text(backend));
    let mut e = engine::build::<f64>(&b.model, backend).unwrap();
    let mut frames: Vec<Vec<f64>> = Vec::new();
    let mut cracks = Vec::new();
    let n_out = (s.time.end / s.time.output_interval).ceil() as u64;
    for k in 0..=n_out {
        let t = (k as f64 * s.time.output_interval).min(s.time.end);
        e.advance_to(t).unwrap();
        assert!((e.time() - t).abs() <= 1e-12 * t, "{} for {t}", e.time());
        if k % 4 == 0 || t >= s.time.end {
            frames.push(e.state().x.iter().flatten().copied().collect());
            cracks.push(engine::cracks::bond_cracks(&e.state(), &b.model));
        }
    }
    // The loop by hand opens no file: other tests may use HDF5 meanwhile (on lavapipe the
    // GPU's loop takes half of this test).
    let _turn = hdf5_turn();
    let f = netcdf::open(out.join("run.nc")).unwrap();
    let pos = f.variable("position").unwrap();
    let n_frames = f.dimension_len("time").unwrap();
    assert_eq!(n_frames, frames.len());
    for (k, want) in frames.iter().enumerate() {
        let got: Vec<f64> = pos.get_values(ext3(k)).unwrap();
        assert!(
            got.iter()
                .zip(want)
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "frame {k} differs"
        );
    }
    // The cracks of each frame, a ragged array: counts, then the rows in bond order.
    let count: Vec<u32> = f.variable("crack_count").unwrap().get_values(..).unwrap();
    let want: Vec<u32> = cracks.iter().map(|c| c.len() as u32).collect();
    assert_eq!(count, want);
    assert!(
        want.iter().any(|&n| n > 0),
        "the impact must fail bonds: {want:?}"
    );
    let flat: Vec<_> = cracks.iter().flatten().collect();
    let pos: Vec<f64> = f
        .variable("crack_position")
        .unwrap()
        .get_values(..)
        .unwrap();
    let nrm: Vec<f64> = f.variable("crack_normal").unwrap().get_values(..).unwrap();
    let mode: Vec<u8> = f.variable("crack_mode").unwrap().get_values(..).unwrap();
    let bond: Vec<i32> = f.variable("crack_bond").unwrap().get_values(..).unwrap();
    let area: Vec<f64> = f.variable("crack_area").unwrap().get_values(..).unwrap();
    assert_eq!(mode.len(), flat.len());
    for (r, c) in flat.iter().enumerate() {
        assert_eq!(&pos[3 * r..3 * r + 3], &c.position);
        assert_eq!(&nrm[3 * r..3 * r + 3], &c.normal);
        assert_eq!(
            (mode[r], bond[r] as u32, area[r]),
            (c.status, c.bond, c.area)
        );
        assert!(c.area > 0.0);
    }
    let ids: Vec<i32> = f.variable("block_id").unwrap().get_values(..).unwrap();
    assert_eq!(ids.len(), e.n_particles());
    let t: Vec<f64> = f.variable("series_time").unwrap().get_values(..).unwrap();
    assert_eq!(t.len() as u64, n_out + 1);
    let wall: Vec<f64> = f.variable("wall_force").unwrap().get_values(..).unwrap();
    assert!(
        wall.iter().skip(2).step_by(3).any(|fz| *fz < 0.0),
        "the floor must feel the block (force along -z)"
    );
}

#[test]
fn ncdump_shows_the_cf_attributes() {
    let _turn = hdf5_turn();
    let out = tmp("cf");
    run_scene(&out, None, Backend::Cpu);
    let o = std::process::Command::new("ncdump")
        .arg("-h")
        .arg(out.join("run.nc"))
        .output()
        .expect("ncdump (netcdf-bin) installed");
    let h = String::from_utf8_lossy(&o.stdout);
    for want in [
        ":Conventions = \"CF-1.8\"",
        "time:units = \"s\"",
        "time:standard_name = \"time\"",
        "position:units = \"m\"",
        "time = UNLIMITED",
        ":scene = ",
        ":precision = \"f64\"",
        ":backend = \"cpu\"",
        "wall_force(series_time, wall, spatial)",
    ] {
        assert!(h.contains(want), "ncdump -h lacks {want}:\n{h}");
    }
}

#[test]
fn python_netcdf4_reads_the_file_like_a_user() {
    python_netcdf4_reads_the_file_like_a_user_on(Backend::Cpu);
}

#[test]
fn python_netcdf4_reads_the_gpu_file_like_a_user() {
    if common::gpu_available(true) {
        python_netcdf4_reads_the_file_like_a_user_on(Backend::Gpu);
    }
}

fn python_netcdf4_reads_the_file_like_a_user_on(backend: Backend) {
    let out = shared_run(backend);
    let _turn = hdf5_turn();
    let script = format!(
        r#"
import netCDF4
d = netCDF4.Dataset("{}")
x = d["position"][:]
assert x.shape[1:] == ({}, 3), x.shape
assert d["time"].units == "s" and d.Conventions == "CF-1.8"
ke = d["kinetic_energy"][:]
assert ke[0] > 0
assert d.backend == "{}", d.backend
import numpy as np
for v in ("bond_elastic_energy", "contact_elastic_energy", "external_work", "wall_force", "block_centroid"):
    assert np.all(np.isfinite(np.ma.filled(d[v][:], np.nan))), v
assert float(np.ma.filled(d["bond_elastic_energy"][:], 0).max()) > 0
print("ok", x.shape, len(d["series_time"][:]), float(ke[-1]))
"#,
        out.join("run.nc").display(),
        common::scene(&scene_text(backend)).1.model.particles.len(),
        backend.name()
    );
    python(&script);
}

#[test]
fn vtk_reader_opens_the_pvd_series() {
    let _turn = hdf5_turn();
    let out = tmp("vtk");
    run_scene(&out, None, Backend::Cpu);
    let script = format!(
        r#"
import xml.etree.ElementTree as ET, os, vtk
pvd = "{}"
sets = ET.parse(pvd).getroot().find("Collection").findall("DataSet")
assert len(sets) >= 3, len(sets)
for s in sets:
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(os.path.join(os.path.dirname(pvd), s.get("file")))
    r.Update()
    p = r.GetOutput()
    assert p.GetNumberOfPoints() > 100
    for a in ("failed", "block_id", "speed", "radius"):
        assert p.GetPointData().GetArray(a) is not None, a
# The crack surfaces: a square (4 points, 1 polygon) per failed or broken bond, with its data.
sets = ET.parse("{}").getroot().find("Collection").findall("DataSet")
assert len(sets) >= 3, len(sets)
cells = 0
for s in sets:
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(os.path.join(os.path.dirname(pvd), s.get("file")))
    r.Update()
    p = r.GetOutput()
    assert p.GetNumberOfPoints() == 4 * p.GetNumberOfPolys()
    cells += p.GetNumberOfPolys()
    for a in ("broken", "mode", "block_id", "area"):
        assert p.GetCellData().GetArray(a) is not None, a
    if p.GetNumberOfPolys() > 0:
        # Each square's area is its bond's.
        m = vtk.vtkMassProperties()
        t = vtk.vtkTriangleFilter()
        t.SetInputData(p)
        m.SetInputConnection(t.GetOutputPort())
        m.Update()
        a = p.GetCellData().GetArray("area")
        want = sum(a.GetValue(k) for k in range(a.GetNumberOfTuples()))
        assert abs(m.GetSurfaceArea() / want - 1) < 1e-6, (m.GetSurfaceArea(), want)
assert cells > 0
print("ok", len(sets), cells)
"#,
        out.join("frames.pvd").display(),
        out.join("cracks.pvd").display()
    );
    python(&script);
}

/// Runs a script with Debian's Python (which has python3-netcdf4 and python3-vtk9).
fn python(script: &str) {
    let o = std::process::Command::new("/usr/bin/python3")
        .arg("-c")
        .arg(script)
        .output()
        .expect("/usr/bin/python3");
    assert!(
        o.status.success(),
        "python: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn restart_from_a_checkpoint_continues_bit_for_bit() {
    restart_from_a_checkpoint_continues_bit_for_bit_on(Backend::Cpu);
}

#[test]
fn restart_from_a_gpu_checkpoint_continues_bit_for_bit() {
    if common::gpu_available(true) {
        restart_from_a_checkpoint_continues_bit_for_bit_on(Backend::Gpu);
    }
}

fn restart_from_a_checkpoint_continues_bit_for_bit_on(backend: Backend) {
    let _turn = hdf5_turn();
    // A: uninterrupted to its end (6 ms, 3 ms on the GPU), a checkpoint every 2.5 ms.
    let a = tmp(&format!("restart-a-{}", backend.name()));
    run_scene(&a, Some(0.0025), backend);
    let ck = a.join("checkpoint.json");
    assert!(ck.exists());
    // B: A's folder as it stood at t0 - its records after the checkpoint spoiled - restarted.
    let bdir = tmp(&format!("restart-b-{}", backend.name()));
    for f in ["checkpoint.json", "run.nc", "timeseries.csv"] {
        std::fs::copy(a.join(f), bdir.join(f)).unwrap();
    }
    // A torn last line, as a kill in the middle of a write leaves it: the restart cuts the CSV
    // back to the checkpoint's length.
    {
        use std::io::Write;
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(bdir.join("timeseries.csv"))
            .unwrap();
        f.write_all(b"6.1e-3,1.0e-6,12").unwrap();
    }
    {
        let c: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&ck).unwrap()).unwrap();
        let (frames, records) = (
            c["nc_frames"].as_u64().unwrap() as usize,
            c["nc_records"].as_u64().unwrap() as usize,
        );
        assert!(records > 2 && frames > 0);
        let mut f = netcdf::append(bdir.join("run.nc")).unwrap();
        let n = f.dimension_len("particle").unwrap();
        let mut v = f.variable_mut("position").unwrap();
        v.put_values(&vec![f64::NAN; 3 * n], ext3(frames)).unwrap();
        let mut v = f.variable_mut("kinetic_energy").unwrap();
        v.put_values(&[f64::NAN], vec![netcdf::Extent::from(records)])
            .unwrap();
    }
    let (s, b) = common::scene(&scene_text(backend));
    breakwater::driver::restart(
        &s,
        &b,
        &opts(&bdir, Some(0.0025), backend),
        &bdir.join("checkpoint.json"),
    )
    .unwrap();
    let (va, vb) = (read_all(&a.join("run.nc")), read_all(&bdir.join("run.nc")));
    assert_eq!(va.len(), vb.len());
    let differ: Vec<&String> = va
        .iter()
        .zip(&vb)
        .filter(|((_, da), (_, db))| da != db)
        .map(|((n, _), _)| n)
        .collect();
    assert!(
        differ.is_empty(),
        "variables differing after restart: {differ:?}"
    );
    assert_eq!(
        std::fs::read(a.join("timeseries.csv")).unwrap(),
        std::fs::read(bdir.join("timeseries.csv")).unwrap()
    );
}

#[test]
fn sigint_writes_a_checkpoint_and_leaves_a_readable_netcdf_file() {
    sigint_on(Backend::Cpu);
}

#[test]
fn sigint_on_the_gpu_writes_a_checkpoint_and_the_run_goes_on() {
    if common::gpu_available(true) {
        sigint_on(Backend::Gpu);
    }
}

fn sigint_on(backend: Backend) {
    let _turn = hdf5_turn();
    let dir = tmp(&format!("sigint-{}", backend.name()));
    let scene = dir.join("long.toml");
    std::fs::write(
        &scene,
        scene_text(backend).replace(
            match backend {
                Backend::Cpu => "end = 0.006",
                Backend::Gpu => "end = 0.003",
            },
            "end = 5.0",
        ),
    )
    .unwrap();
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .args([
            "run",
            scene.to_str().unwrap(),
            "--backend",
            backend.name(),
            "--out",
            dir.join("out").to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until a few records are on disk.
    let csv = dir.join("out").join("timeseries.csv");
    let t0 = std::time::Instant::now();
    while std::fs::read_to_string(&csv)
        .map(|s| s.lines().count())
        .unwrap_or(0)
        < 5
    {
        assert!(t0.elapsed().as_secs() < 120, "no records after 120 s");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let ok = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("checkpoint written"), "{err}");
    assert!(dir.join("out").join("checkpoint.json").exists());
    let f = netcdf::open(dir.join("out").join("run.nc")).unwrap();
    let t: Vec<f64> = f.variable("series_time").unwrap().get_values(..).unwrap();
    assert!(t.len() >= 4);
    // HDF5 locks the file: close it before a writer reopens it.
    drop(f);
    // And the run goes on from the checkpoint, for 2 ms more on the CPU, 0.5 ms on the GPU
    // (the CSV reaches the disk in batches at least every second, so the checkpoint's time
    // varies).
    let ck: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("out").join("checkpoint.json")).unwrap(),
    )
    .unwrap();
    let more = match backend {
        Backend::Cpu => 0.002,
        Backend::Gpu => 0.0005,
    };
    let end = format!("{}", ck["time"].as_f64().unwrap() + more);
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .args([
            "run",
            "--restart",
            dir.join("out").join("checkpoint.json").to_str().unwrap(),
            "--end",
            &end,
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn block_orientation_follows_a_spinning_block_and_frames_can_be_f32() {
    let _turn = hdf5_turn();
    let out = tmp("orient");
    let text = r#"
[time]
end = 0.01
output_interval = 0.005
[effects]
gravity = false
bonds = "elastic"
[output]
frames_f32 = true
[[bodies]]
shape = "tetrapod"
type = "5t"
particles = 100
position = [0.0, 0.0, 0.0]
angular_velocity = [0.0, 0.0, 20.0]
"#;
    let (s, b) = common::scene(text);
    let mut o = opts(&out, None, Backend::Cpu);
    o.scene_text = text.into();
    run(&s, &b, &o).unwrap();
    let f = netcdf::open(out.join("run.nc")).unwrap();
    let q: Vec<f64> = f
        .variable("block_orientation")
        .unwrap()
        .get_values(..)
        .unwrap();
    let t: Vec<f64> = f.variable("series_time").unwrap().get_values(..).unwrap();
    // Spinning at 20 rad/s about z: the best-fit rotation is about z by 20 t.
    let k = t.len() - 1;
    let angle = 2.0 * q[4 * k].acos();
    eprintln!(
        "t = {} s: orientation {:?}, angle {angle:.6} rad (20 t = {:.6})",
        t[k],
        &q[4 * k..4 * k + 4],
        20.0 * t[k]
    );
    assert!((angle - 20.0 * t[k]).abs() < 2e-3 && q[4 * k + 3] > 0.0 && q[4 * k + 1].abs() < 1e-3);
    let pos = f.variable("position").unwrap();
    assert_eq!(
        pos.vartype(),
        netcdf::types::NcVariableType::Float(netcdf::types::FloatType::F32)
    );
}

#[test]
fn an_unwritable_output_folder_is_a_clear_error() {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .args([
            "run",
            "--default",
            "--end",
            "0.001",
            "--out",
            "/proc/breakwater-cannot-write-here",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("/proc/breakwater-cannot-write-here") && !err.contains("panicked"),
        "{err}"
    );
}

#[test]
fn a_run_with_output_intervals_below_dt_ends_at_its_end_time() {
    // Found as a new user: with the adaptive step, an output_interval below dt and end 0.0012 s
    // the run went on to 0.0127 s. The cause: the energy of each record was read by taking one
    // more step. Now the energy is read without stepping and every record lands on its time.
    let _turn = hdf5_turn();
    let out = tmp("short-interval");
    let text = SCENE
        .replace("end = 0.006", "end = 0.0012")
        .replace("output_interval = 0.0005", "output_interval = 2e-6")
        .replace("frame_interval = 0.002", "frame_interval = 0.0012");
    let (s, b) = common::scene(&text);
    let summary = run(&s, &b, &opts(&out, None, Backend::Cpu)).unwrap();
    assert_eq!(summary.simulated_time, 0.0012);
    let f = netcdf::open(out.join("run.nc")).unwrap();
    let t: Vec<f64> = f.variable("series_time").unwrap().get_values(..).unwrap();
    assert_eq!(t.len(), 601);
    for (k, tk) in t.iter().enumerate() {
        let want = (k as f64 * 2e-6).min(0.0012);
        assert!(
            (tk - want).abs() <= 1e-12 * want.max(1e-9),
            "record {k} at {tk}, want {want}"
        );
    }
    // Every record is a landing: more steps than records, each at most the record spacing.
    assert!(
        summary.stats.dt_max <= 2e-6 * (1.0 + 1e-9),
        "{}",
        summary.stats.dt_max
    );
}
