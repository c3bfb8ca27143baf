//! The OpenFOAM exchange's cost per window, and OpenFOAM on 2 MPI ranks against 1
//! (BENCHMARKS.md, "OpenFOAM coupling").
//!
//!     cargo run --release --example openfoam_overhead -- [REPEATS] [WINDOWS] [WINDOW]
//!
//! Each repeat runs, interleaved, on the flume of `cases/openfoam_flume/` from its still start
//! (WINDOWS windows of WINDOW s, defaults 5, 100, 0.05):
//! - `alone`: interFoam by itself with the coupling's `surfaces` and `forces` function
//!   objects writing at every window's end, but no handshake;
//! - `coupled 1`: the OpenFOAM partner (the same function objects, the handshake, the master
//!   reading and releasing every window), serial;
//! - `coupled 2`: the same on 2 MPI ranks (decomposePar, mpirun).
//!
//! The exchange's cost per window is (coupled 1 - alone) / WINDOWS; setup (meshing, the first
//! sample, decomposition, starting the solver) is not in either time (for `alone`, a run of
//! one window gives its start and end, taken off). It prints medians and the spread (min-max).

use breakwater::cosim::openfoam::{coupling_dict, OpenFoamPartner, OpenFoamSpec, PressureKind};
use breakwater::cosim::Partner;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

fn copy(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let dst = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy(&e.path(), &dst);
        } else {
            std::fs::copy(e.path(), dst).unwrap();
        }
    }
}

fn foam(dir: &Path, tool: &str) {
    let ok = Command::new(tool)
        .current_dir(dir)
        .env("WM_PROJECT_DIR", "/usr/share/openfoam")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .unwrap()
        .success();
    assert!(ok, "{tool} failed in {}", dir.display());
}

/// interFoam alone over `n` windows of `w` seconds: its wall time.
fn alone(case: &Path, scratch: &Path, n: usize, w: f64) -> f64 {
    let dir = scratch.join("alone");
    let _ = std::fs::remove_dir_all(&dir);
    copy(case, &dir);
    copy(&dir.join("0.orig"), &dir.join("0"));
    foam(&dir, "blockMesh");
    foam(&dir, "setFields");
    let dict = coupling_dict("caisson", w);
    // The surfaces and forces function objects, not the handshake.
    let cut = dict.find("breakwaterSync").unwrap();
    std::fs::write(dir.join("system/breakwaterCoupling"), &dict[..cut]).unwrap();
    let control = dir.join("system/controlDict");
    let text = std::fs::read_to_string(&control).unwrap();
    // As the partner sets them: the end, and one field write there.
    let text = text
        .replace("endTime         60;", &format!("endTime {};", n as f64 * w))
        .replace(
            "writeInterval   12;",
            &format!("writeInterval {};", n as f64 * w),
        );
    std::fs::write(&control, text).unwrap();
    let t = Instant::now();
    foam(&dir, "interFoam");
    t.elapsed().as_secs_f64()
}

/// The partner over `n` windows on `ranks`: its wall time (windows only).
fn coupled(case: &Path, scratch: &Path, n: usize, w: f64, ranks: usize) -> f64 {
    let work = scratch.join(format!("coupled{ranks}"));
    let _ = std::fs::remove_dir_all(&work);
    let spec = OpenFoamSpec {
        name: "flume".into(),
        case: case.to_path_buf(),
        work,
        patch: "caisson".into(),
        still_water_level: 15.0,
        flume_depth: 1.0,
        slice_width: 1.0,
        window: w,
        start_time: 0.0,
        end_time: n as f64 * w,
        spin_up: 0.0,
        write_interval: n as f64 * w,
        ranks,
        timeout: 120.0,
        pressure: PressureKind::Total,
        resume: false,
        armour: None,
    };
    let mut p = OpenFoamPartner::new(&spec).unwrap_or_else(|e| panic!("{e}"));
    let t = Instant::now();
    for k in 0..n {
        p.do_step(k as f64 * w, w).unwrap_or_else(|e| panic!("{e}"));
    }
    let s = t.elapsed().as_secs_f64();
    drop(p);
    s
}

fn stats(v: &mut [f64]) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    (v[v.len() / 2], v[0], v[v.len() - 1])
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let repeats: usize = args.first().map_or(5, |a| a.parse().unwrap());
    let n: usize = args.get(1).map_or(100, |a| a.parse().unwrap());
    let w: f64 = args.get(2).map_or(0.05, |a| a.parse().unwrap());
    let case = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("cases/openfoam_flume");
    let scratch = std::env::temp_dir().join(format!("bw-openfoam-bench-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).unwrap();
    let (mut a, mut c1, mut c2) = (Vec::new(), Vec::new(), Vec::new());
    for r in 0..repeats {
        // interFoam's start and end (the partner starts it before the timed windows): a run of
        // one window less the first window's share.
        let one = alone(&case, &scratch, 1, w);
        let whole = alone(&case, &scratch, n, w);
        a.push(whole - (one - (whole - one) / (n - 1) as f64));
        c1.push(coupled(&case, &scratch, n, w, 1));
        c2.push(coupled(&case, &scratch, n, w, 2));
        eprintln!(
            "repeat {r}: alone {:.2} s, coupled 1 rank {:.2} s, 2 ranks {:.2} s",
            a[r], c1[r], c2[r]
        );
    }
    let over: Vec<f64> = c1.iter().zip(&a).map(|(c, a)| (c - a) / n as f64).collect();
    let (am, a0, a1) = stats(&mut a);
    let (m1, l1, h1) = stats(&mut c1);
    let (m2, l2, h2) = stats(&mut c2);
    let (om, o0, o1) = stats(&mut over.clone());
    println!("{n} windows of {w} s, {repeats} interleaved repeats (median, min-max):");
    println!(
        "  interFoam alone            {am:.2} s ({a0:.2}-{a1:.2}): {:.1} ms per window",
        1e3 * am / n as f64
    );
    println!(
        "  coupled, 1 rank            {m1:.2} s ({l1:.2}-{h1:.2}): {:.1} ms per window",
        1e3 * m1 / n as f64
    );
    println!("  coupled, 2 ranks           {m2:.2} s ({l2:.2}-{h2:.2}): {:.1} ms per window (speed-up {:.2})", 1e3 * m2 / n as f64, m1 / m2);
    println!(
        "  exchange cost per window   {:.1} ms ({:.1}-{:.1}), paired per repeat",
        1e3 * om,
        1e3 * o0,
        1e3 * o1
    );
    let _ = std::fs::remove_dir_all(&scratch);
}
