//! The flume of `cases/openfoam_flume/` run through the OpenFOAM partner alone (no DEM): the
//! undisturbed wave at a gauge against its theory, and the caisson wall's pressure against
//! Goda's profile for the same wave (VALIDATION.md, "OpenFOAM flume").
//!
//!     cargo run --release --example openfoam_flume -- VARIANT [NX NZ] [END] [WINDOW] [RANKS]
//!
//! - VARIANT `absorbing`: the caisson patch made an absorbing outlet (waveVelocity with
//!   shallowWaterAbsorption): the wave the maker sends, at the gauges, against Stokes II
//!   (height, period, crest and trough).
//! - VARIANT `wall`: the caisson patch a wall (the case as shipped): the largest wave
//!   pressure over the hydrostatic at each face height and the largest wave force per metre,
//!   against Goda (H_D = 3 m, T = 12 s, h = h' = d = 15 m, h_c = 10 m, no mound).
//! - NX NZ: the mesh (default 108 100: 2.5 m x 0.25 m cells); END: simulated seconds (default
//!   96 absorbing, the last three periods analysed; 66 wall, the last 16 s analysed: the wave
//!   maker's active absorption of the wall's reflection drives alpha out of [0, 1] next to
//!   the inlet after 66 s, and interFoam fails near 85 s); WINDOW: the exchange window (default 0.1 s);
//!   RANKS: MPI ranks (default 1).
//!
//! It prints the wall time per window (the exchange's cost is in BENCHMARKS.md).

use breakwater::cosim::openfoam::{OpenFoamPartner, OpenFoamSpec};
use breakwater::cosim::Partner;
use std::path::{Path, PathBuf};

const H: f64 = 3.0;
const T: f64 = 12.0;
const DEPTH: f64 = 15.0;
const RHO: f64 = 1030.0;
const G: f64 = 9.81;
const GAUGES: [f64; 5] = [31.25, 66.25, 133.75, 201.25, 268.75];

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

fn edit(path: &Path, from: &str, to: &str) {
    let s = std::fs::read_to_string(path).unwrap();
    assert!(s.contains(from), "{}: no \"{from}\"", path.display());
    std::fs::write(path, s.replacen(from, to, 1)).unwrap();
}

/// Stokes II: the wavenumber, and the crest and trough elevations for height `H`.
fn stokes2() -> (f64, f64, f64) {
    let w = 2.0 * std::f64::consts::PI / T;
    let mut k = w * w / G;
    for _ in 0..100 {
        k = w * w / (G * (k * DEPTH).tanh());
    }
    let kh = k * DEPTH;
    let a2 = k * H * H / 16.0 * kh.cosh() * (2.0 + (2.0 * kh).cosh()) / kh.sinh().powi(3);
    (k, H / 2.0 + a2, -H / 2.0 + a2)
}

/// Zero up-crossings of `eta` over `t` (linearly interpolated).
fn upcrossings(t: &[f64], eta: &[f64]) -> Vec<f64> {
    let mean = eta.iter().sum::<f64>() / eta.len() as f64;
    (1..t.len())
        .filter(|&i| eta[i - 1] - mean < 0.0 && eta[i] - mean >= 0.0)
        .map(|i| {
            let (a, b) = (eta[i - 1] - mean, eta[i] - mean);
            t[i - 1] + (t[i] - t[i - 1]) * (-a) / (b - a)
        })
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let variant = args.first().map(String::as_str).unwrap_or("wall");
    let nx: usize = args.get(1).map_or(108, |a| a.parse().unwrap());
    let nz: usize = args.get(2).map_or(100, |a| a.parse().unwrap());
    let end: f64 = args
        .get(3)
        .map_or(if variant == "absorbing" { 96.0 } else { 66.0 }, |a| {
            a.parse().unwrap()
        });
    let window: f64 = args.get(4).map_or(0.1, |a| a.parse().unwrap());
    let ranks: usize = args.get(5).map_or(1, |a| a.parse().unwrap());
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let scratch = std::env::temp_dir().join(format!(
        "bw-flume-{variant}-{nx}x{nz}-{ranks}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&scratch);
    let case = scratch.join("case");
    copy(&root.join("cases/openfoam_flume"), &case);
    edit(
        &case.join("system/blockMeshDict"),
        "nx      108;",
        &format!("nx      {nx};"),
    );
    edit(
        &case.join("system/blockMeshDict"),
        "nz      100;",
        &format!("nz      {nz};"),
    );
    if variant == "absorbing" {
        edit(
            &case.join("0.orig/U"),
            "    caisson\n    {\n        type            noSlip;",
            "    caisson\n    {\n        type            waveVelocity;\n        value           uniform (0 0 0);",
        );
        let wp = case.join("constant/waveProperties");
        let mut s = std::fs::read_to_string(&wp).unwrap();
        s.push_str("caisson\n{\n    alpha           alpha.water;\n    waveModel       shallowWaterAbsorption;\n    nPaddle         1;\n}\n");
        std::fs::write(&wp, s).unwrap();
    }
    let spec = OpenFoamSpec {
        name: "flume".into(),
        case: case.clone(),
        work: scratch.join("work"),
        patch: "caisson".into(),
        still_water_level: DEPTH,
        flume_depth: 1.0,
        slice_width: 1.0,
        window,
        start_time: 0.0,
        end_time: end,
        spin_up: 0.0,
        write_interval: end,
        ranks,
        timeout: 600.0,
        pressure: breakwater::cosim::openfoam::PressureKind::Total,
        resume: false,
        armour: None,
    };
    let wall = std::time::Instant::now();
    let mut p = OpenFoamPartner::new(&spec).unwrap_or_else(|e| panic!("{e}"));
    let setup = wall.elapsed().as_secs_f64();
    let n = (end / window).round() as usize;
    // Per window: time, the profile, the force per metre.
    let mut rows: Vec<(f64, Vec<f64>, Vec<f64>, f64)> = Vec::new();
    let run = std::time::Instant::now();
    for k in 0..n {
        let t = k as f64 * window;
        p.do_step(t, window).unwrap_or_else(|e| panic!("{e}"));
        rows.push((t + window, p.output(0), p.output(1), p.output(2)[0]));
    }
    let run_s = run.elapsed().as_secs_f64();
    // The still water's pressure and force (the first window, before the waves arrive): the
    // reference of the wave pressure.
    let still = rows[0].2.clone();
    let still_force = rows[0].3;
    let (waited, mine) = p.exchange_cost();
    let work = p.work().to_path_buf();
    drop(p);
    println!(
        "flume {variant}, {nx} x {nz} cells, {ranks} rank(s): {n} windows of {window} s in {run_s:.1} s ({:.2} ms per window; setup {setup:.1} s; waiting on OpenFOAM {waited:.1} s, the master's side {:.3} ms per window)",
        1e3 * run_s / n as f64,
        1e3 * mine / n as f64
    );
    // The gauges: the elevation from alpha's column sums (see the case's controlDict).
    let gauges =
        std::fs::read_to_string(work.join("postProcessing/gauges/0/alpha.water")).expect("gauges");
    let mut tg = Vec::new();
    let mut eta: Vec<Vec<f64>> = vec![Vec::new(); GAUGES.len()];
    for line in gauges.lines().filter(|l| !l.starts_with('#')) {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|w| w.parse().unwrap())
            .collect();
        if v.len() != 1 + 40 * GAUGES.len() {
            continue;
        }
        tg.push(v[0]);
        for (g, e) in eta.iter_mut().enumerate() {
            let sum: f64 = v[1 + 40 * g..1 + 40 * (g + 1)].iter().sum();
            e.push(10.0 + 0.25 * sum - DEPTH);
        }
    }
    let (k, crest, trough) = stokes2();
    println!(
        "Stokes II: H = {H} m, T = {T} s, L = {:.2} m, crest {crest:.3} m, trough {trough:.3} m",
        2.0 * std::f64::consts::PI / k
    );
    // The analysed span: the last three periods (absorbing), the last 16 s (wall).
    let span = if variant == "absorbing" {
        3.0 * T + 1.0
    } else {
        16.0
    };
    let from = end - span;
    for (g, x) in GAUGES.iter().enumerate() {
        let (t, e): (Vec<f64>, Vec<f64>) = tg
            .iter()
            .zip(&eta[g])
            .filter(|(t, _)| **t >= from)
            .map(|(t, e)| (*t, *e))
            .unzip();
        if t.is_empty() {
            continue;
        }
        let up = upcrossings(&t, &e);
        let period = if up.len() >= 2 {
            (up[up.len() - 1] - up[0]) / (up.len() - 1) as f64
        } else {
            f64::NAN
        };
        // Height per wave between up-crossings, averaged.
        let mut heights = Vec::new();
        let (mut crests, mut troughs) = (Vec::new(), Vec::new());
        for w in up.windows(2) {
            let seg: Vec<f64> = t
                .iter()
                .zip(&e)
                .filter(|(t, _)| **t >= w[0] && **t < w[1])
                .map(|(_, e)| *e)
                .collect();
            let mx = seg.iter().copied().fold(f64::MIN, f64::max);
            let mn = seg.iter().copied().fold(f64::MAX, f64::min);
            heights.push(mx - mn);
            crests.push(mx);
            troughs.push(mn);
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
        println!(
            "gauge x = {x:7.2} m: H = {:.3} m ({:+.1} %), T = {period:.3} s ({:+.2} %), crest {:.3} m, trough {:.3} m ({} waves)",
            mean(&heights),
            100.0 * (mean(&heights) / H - 1.0),
            100.0 * (period / T - 1.0),
            mean(&crests),
            mean(&troughs),
            heights.len()
        );
    }
    // The wall: the largest pressure over the hydrostatic per height, and the largest force.
    let goda = breakwater_goda::goda(&breakwater_goda::GodaInput {
        hd: Some(H),
        t: T,
        h: DEPTH,
        h_prime: DEPTH,
        d: DEPTH,
        hc: 10.0,
        rho: RHO,
        ..breakwater_goda::GodaInput::paper()
    })
    .expect("Goda");
    let last: Vec<&(f64, Vec<f64>, Vec<f64>, f64)> = rows.iter().filter(|r| r.0 >= from).collect();
    let z = &rows[0].1;
    let f_hydro = RHO * G * DEPTH * DEPTH / 2.0;
    let (t_peak, f_peak) = last
        .iter()
        .map(|r| (r.0, r.3))
        .fold((0.0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
    let f_hydro_case = still_force;
    println!(
        "wall: the largest force per metre {:.4e} N/m at t = {t_peak:.1} s; over the still water's ({f_hydro_case:.4e} N/m in the case's first window, {f_hydro:.4e} exact): {:.4e} N/m; Goda's F_H = {:.4e} N/m (ratio {:.3})",
        f_peak,
        f_peak - f_hydro_case,
        goda.fh,
        (f_peak - f_hydro_case) / goda.fh
    );
    println!(
        "Goda: p1 = {:.4e} Pa, p2 = {:.4e} Pa, p3 = {:.4e} Pa, eta* = {:.3} m",
        goda.p1, goda.p2, goda.p3, goda.eta_star
    );
    let at_peak = last
        .iter()
        .find(|r| r.0 == t_peak)
        .map(|r| r.2.clone())
        .unwrap_or_default();
    println!("  z - swl [m]   max p - still water's [Pa]   at the peak force [Pa]   Goda [Pa]");
    for (i, zi) in z.iter().enumerate() {
        if i % (z.len() / 20).max(1) != 0 {
            continue;
        }
        let mx = last
            .iter()
            .map(|r| r.2[i] - still[i])
            .fold(f64::MIN, f64::max);
        println!(
            "  {zi:10.3}   {mx:24.4e}   {:22.4e}   {:9.4e}",
            at_peak.get(i).map_or(f64::NAN, |p| p - still[i]),
            goda.pressure_at(*zi)
        );
    }
    let _ = std::fs::remove_dir_all(&scratch);
}
