//! The stability suite (issue 32): hard cases under `cases/stability/`, each run at small size
//! on both backends (the GPU through lavapipe here), with what every one of them must show:
//!
//! - no NaN or infinity, and the instability detector (`engine::guard`) silent: the engine's
//!   own checks run every step, the energy check of the run driver at every record;
//! - the dissipated remainder E_0 + W_ext - E never negative beyond round-off
//!   ([`DISSIPATED_ROUND_OFF`] of the energy in play);
//! - momentum conserved where no external force acts ([`MOMENTUM_ROUND_OFF`]);
//! - bonds fail only where loaded: a block nothing touches fails none;
//! - fragments stay intact bodies: every bond not broken stays within 5 % of its rest length.
//!
//! And the detector itself: a scene made unstable on purpose (a fixed step 40 times its
//! elastic limit, the start-up check switched off) is stopped on both backends at the same
//! step with a message that names the particle, its block, the time and the cause, keeping its
//! outputs and a checkpoint of the last good record, from which a restart meets the same end.
//!
//! The long versions (the long run's full 1e6 steps on the GPU, the pile at twice its time)
//! are `#[ignore]`d benchmarks; their figures are in BENCHMARKS.md.

mod common;
use breakwater::engine::{self, guard, Backend, DtControl, Energy, EngineError, Simulator, Until};
use breakwater::physics::bond::status;
use breakwater::setup::Built;
use std::path::{Path, PathBuf};
use std::process::Command;

/// How far below zero the dissipated remainder may go, as a fraction of the energy in play
/// (`guard::energy_scale`): the leapfrog's synchronised kinetic energy wobbles by O(dt^2) about
/// the conserved value, and the largest dip measured over the suite is printed by each test.
const DISSIPATED_ROUND_OFF: f64 = 1e-4;

/// Drift of linear and angular momentum allowed, as a fraction of sum m |v| (and of
/// sum m |r x v| about the centre of mass).
const MOMENTUM_ROUND_OFF: f64 = 1e-10;

/// The largest strain of a bond that is not broken: a fragment that stays a body.
const INTACT_STRAIN: f64 = 0.05;

fn case(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("cases/stability")
        .join(format!("{name}.toml"))
}

fn load(name: &str, edit: &dyn Fn(&mut breakwater::scene::Scene)) -> Built {
    let path = case(name);
    let mut s = breakwater::scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    edit(&mut s);
    breakwater::setup::build(&s, &path.display().to_string()).unwrap_or_else(|e| panic!("{e}"))
}

/// What a case showed, record by record.
#[derive(Debug)]
struct Outcome {
    /// Energy at each record.
    energy: Vec<Energy>,
    /// Linear and angular momentum at each record.
    momentum: Vec<([f64; 3], [f64; 3])>,
    /// Failed bonds per body at the end.
    failed_per_body: Vec<usize>,
    /// Broken bonds at the end.
    broken: usize,
    /// Largest |strain| of a bond not broken, over the records.
    intact_strain: f64,
    /// Largest dip of the dissipated remainder below zero, in the energy in play.
    dissipated_dip: f64,
    /// Steps taken.
    steps: u64,
    /// Wall time \[s\].
    wall: f64,
}

/// Runs a built case on `backend` to its end (or `end`), record by record, checking at each.
fn run(b: &Built, backend: Backend, end: f64, interval: f64) -> Result<Outcome, EngineError> {
    let t0 = std::time::Instant::now();
    let mut sim: Box<dyn Simulator<f64>> = engine::build::<f64>(&b.model, backend)?;
    let rest: Vec<f64> = b
        .model
        .bonds
        .iter()
        .map(|&(i, j, _)| {
            dist(
                b.model.particles[i as usize].x,
                b.model.particles[j as usize].x,
            )
        })
        .collect();
    let mut out = Outcome {
        energy: vec![],
        momentum: vec![],
        failed_per_body: vec![],
        broken: 0,
        intact_strain: 0.0,
        dissipated_dip: 0.0,
        steps: 0,
        wall: 0.0,
    };
    let times = breakwater::driver::output_times(end, interval);
    for t in times {
        engine::advance_uninterrupted(&mut *sim, Until::Time(t), None)?;
        let e = sim.energy()?;
        let e0 = *out.energy.first().unwrap_or(&e);
        // The run driver's energy check, here at every record too.
        if let Some((created, scale)) = guard::energy_created(&e0, &e, f64::EPSILON) {
            return Err(EngineError::Unstable {
                time: t,
                step: sim.stats().steps,
                particle: 0,
                what: format!("created {created:.3e} J of {scale:.3e} J in play"),
                cause: "see the energy record".into(),
            });
        }
        let dissipated = e0.total() + e.external_work - e.total();
        let scale = guard::energy_scale(&e0, &e, f64::EPSILON);
        out.dissipated_dip = out.dissipated_dip.max(-dissipated / scale);
        out.energy.push(e);
        out.momentum.push(sim.momentum());
        let s = sim.state();
        assert!(
            s.x.iter()
                .chain(s.v.iter())
                .all(|a| a.iter().all(|c| c.is_finite())),
            "a non-finite state at t = {t} the engine let through"
        );
        for (k, st) in s.bond_state.iter().enumerate() {
            if st.status & status::BROKEN == 0 {
                let (i, j) = (s.bond_i[k] as usize, s.bond_j[k] as usize);
                let strain = (dist(s.x[i], s.x[j]) - rest[k]) / rest[k];
                out.intact_strain = out.intact_strain.max(strain.abs());
            }
        }
    }
    let s = sim.state();
    out.failed_per_body = vec![0; b.bodies.len()];
    for (k, st) in s.bond_state.iter().enumerate() {
        if st.status & status::FAILED != 0 {
            out.failed_per_body[s.body[s.bond_i[k] as usize] as usize] += 1;
        }
        if st.status & status::BROKEN != 0 {
            out.broken += 1;
        }
    }
    out.steps = sim.stats().steps;
    out.wall = t0.elapsed().as_secs_f64();
    Ok(out)
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The invariants every case must show, and the report line of the run.
fn assert_stable(name: &str, backend: Backend, b: &Built, o: &Outcome) {
    let body = |k: usize| &b.bodies[k].name;
    eprintln!(
        "{name} ({backend:?}): {} steps, {:.1} s; failed bonds per body {:?}, broken {}; largest intact strain {:.2e}; dissipated dip {:.2e} of the energy in play; dissipated at the end {:.4e} J",
        o.steps,
        o.wall,
        o.failed_per_body,
        o.broken,
        o.intact_strain,
        o.dissipated_dip,
        {
            let (e0, e) = (o.energy[0], o.energy[o.energy.len() - 1]);
            e0.total() + e.external_work - e.total()
        }
    );
    assert!(
        o.dissipated_dip <= DISSIPATED_ROUND_OFF,
        "{name}: the dissipated remainder fell to -{:.2e} of the energy in play (round-off allows {DISSIPATED_ROUND_OFF:e})",
        o.dissipated_dip
    );
    assert!(
        o.intact_strain < INTACT_STRAIN,
        "{name}: a bond not broken is strained {:.3}: a fragment came apart without breaking",
        o.intact_strain
    );
    for (k, &f) in o.failed_per_body.iter().enumerate() {
        if body(k).starts_with("bystander") {
            assert_eq!(
                f,
                0,
                "{name}: {} fails {f} bonds with nothing touching it",
                body(k)
            );
        }
    }
}

/// Linear and angular momentum conserved to rounding over the records.
fn assert_momentum_conserved(name: &str, b: &Built, o: &Outcome) {
    let ps = &b.model.particles;
    let scale_p: f64 = ps.iter().map(|p| p.mass * norm(p.v)).sum();
    // Angular momentum about the origin, scaled by the largest lever arm times sum m |v|.
    let arm = ps.iter().map(|p| norm(p.x)).fold(1.0, f64::max);
    let (p0, l0) = o.momentum[0];
    for (k, (p, l)) in o.momentum.iter().enumerate() {
        let dp = norm(sub(*p, p0)) / scale_p;
        let dl = norm(sub(*l, l0)) / (scale_p * arm);
        assert!(
            dp < MOMENTUM_ROUND_OFF && dl < MOMENTUM_ROUND_OFF,
            "{name}: momentum drifts at record {k}: linear {dp:.2e}, angular {dl:.2e} (round-off allows {MOMENTUM_ROUND_OFF:e})"
        );
    }
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Runs a case as its file says on the CPU, and on the GPU to `gpu_end` (lavapipe is slow),
/// asserting the invariants on each.
fn check_case(name: &str, gpu_end: Option<f64>) -> (Built, Outcome) {
    check_case_to(name, None, gpu_end)
}

/// [`check_case`] with the CPU's run ended at `cpu_end` (CI's small size of a long case).
fn check_case_to(name: &str, cpu_end: Option<f64>, gpu_end: Option<f64>) -> (Built, Outcome) {
    let b = load(name, &|_| {});
    let s = breakwater::scene::load(&case(name)).unwrap();
    let (end, interval) = (cpu_end.unwrap_or(s.time.end), s.time.output_interval);
    let cpu = run(&b, Backend::Cpu, end, interval)
        .unwrap_or_else(|e| panic!("{name} on the CPU: the detector fired: {e}"));
    assert_stable(name, Backend::Cpu, &b, &cpu);
    if let Some(gpu_end) = gpu_end {
        if common::gpu_available(true) {
            let gpu = run(&b, Backend::Gpu, gpu_end, interval)
                .unwrap_or_else(|e| panic!("{name} on the GPU: the detector fired: {e}"));
            assert_stable(name, Backend::Gpu, &b, &gpu);
        }
    }
    (b, cpu)
}

#[test]
fn a_wall_impact_at_10_m_per_s_stays_stable() {
    let (_, o) = check_case("impact_10", Some(0.0022));
    assert!(o.failed_per_body[0] > 0, "the striker cracks at 10 m/s");
}

#[test]
fn a_wall_impact_at_20_m_per_s_stays_stable() {
    let (_, o) = check_case("impact_20", Some(0.0012));
    assert!(o.broken > 0, "the striker breaks bonds at 20 m/s");
}

#[test]
fn fragments_that_collide_again_stay_bodies() {
    // (On the GPU its first 1.2 ms are impact_20's.)
    check_case("fragments", None);
}

#[test]
fn a_head_on_collision_in_free_space_conserves_momentum() {
    let (b, o) = check_case("head_on", Some(0.0025));
    assert_momentum_conserved("head_on", &b, &o);
}

#[test]
fn a_dense_pile_of_twelve_blocks_stays_stable() {
    check_case_to("dense_pile", Some(0.15), Some(0.01));
}

#[test]
fn very_stiff_and_very_soft_blocks_stay_stable() {
    check_case("stiff", Some(0.0022));
    check_case("soft", Some(0.0025));
}

#[test]
fn particles_of_strongly_different_sizes_stay_stable() {
    check_case("sizes", Some(0.001));
}

#[test]
fn blocks_touching_the_floor_and_a_wall_settle_without_failing_a_bond() {
    let (b, o) = check_case("edge", Some(0.005));
    assert!(
        o.failed_per_body.iter().all(|&f| f == 0),
        "settling under gravity fails bonds: {:?} ({:?})",
        o.failed_per_body,
        b.bodies.iter().map(|b| &b.name).collect::<Vec<_>>()
    );
}

/// The long run, undamped: 1.0e6 steps of a spinning, vibrating block in free space on the
/// CPU (1e4 on the GPU). The energy is conserved within [`LONG_RUN_DRIFT`] of the energy in
/// play over the whole run, and momentum to rounding.
#[test]
fn a_long_undamped_run_conserves_energy_and_momentum() {
    let (b, o) = check_case("long_run_undamped", Some(0.1));
    assert!(o.steps >= 1_000_000, "{} steps", o.steps);
    let drift = energy_drift(&o);
    eprintln!("long_run_undamped: energy drift {drift:.2e} of the energy in play");
    assert!(drift < LONG_RUN_DRIFT, "energy drifts {drift:.2e}");
    assert_momentum_conserved("long_run_undamped", &b, &o);
}

/// The long run with the bonds' default damping, 2e5 steps on the CPU (1e4 on the GPU; the
/// full 1e6 are the benchmark's): the energy decays and stays bounded (no record above the one
/// before it beyond round-off), momentum is conserved.
#[test]
fn a_long_damped_run_keeps_its_energy_bounded_and_decaying() {
    let (b, o) = check_case_to("long_run", Some(2.2), Some(0.1));
    let e0 = o.energy[0].total();
    for w in o.energy.windows(2) {
        assert!(
            w[1].total() <= w[0].total() + DISSIPATED_ROUND_OFF * e0,
            "the damped energy grows from {} to {} J at t = {}",
            w[0].total(),
            w[1].total(),
            w[1].time
        );
    }
    assert!(o.energy.last().unwrap().total() < e0);
    assert_momentum_conserved("long_run", &b, &o);
}

/// The largest |E - E_0| over the records (no work is done), in the energy in play.
fn energy_drift(o: &Outcome) -> f64 {
    let e0 = o.energy[0];
    o.energy
        .iter()
        .map(|e| (e.total() - e0.total()).abs() / guard::energy_scale(&e0, e, f64::EPSILON))
        .fold(0.0, f64::max)
}

/// Drift of the undamped long run's energy allowed over 1e6 steps, in the energy in play.
const LONG_RUN_DRIFT: f64 = 1e-3;

/// The elastic limit of a case's bonds as the start-up check computes it (its refusal of a
/// 1 s step states it).
fn startup_limit(b: &Built) -> f64 {
    let mut m = b.model.clone();
    m.dt = DtControl::Fixed(1.0);
    m.check_fixed_dt = true;
    match breakwater::engine::Engine::<f64>::new(&m) {
        Err(EngineError::FixedDtUnstable { limit, .. }) => limit,
        other => panic!("a 1 s step is not refused: {:?}", other.err()),
    }
}

/// A fixed step at the start-up limit runs (and conserves energy); just past it the scene is
/// refused naming time.fixed_dt; with the check switched off the step is stable up to the
/// Gershgorin factor sqrt(2) and the detector stops it well past that, on both backends.
#[test]
fn a_fixed_step_at_the_limit_runs_and_past_it_is_refused_or_stopped() {
    let name = "long_run_undamped";
    let limit = startup_limit(&load(name, &|_| {}));
    let with_step = |factor: f64, checked: bool| {
        let path = case(name);
        let mut s = breakwater::scene::load(&path).unwrap();
        s.time.fixed_dt = Some(factor * limit);
        s.time.check_fixed_dt = checked;
        breakwater::setup::build(&s, "long_run_undamped.toml")
    };
    // At the limit: 2e4 steps, energy conserved.
    let b = with_step(0.999, true).unwrap_or_else(|e| panic!("{e}"));
    let o = run(&b, Backend::Cpu, 2e4 * 0.999 * limit, 1e3 * limit).unwrap();
    let drift = energy_drift(&o);
    eprintln!("fixed step at 0.999 of the limit {limit:.3e} s: drift {drift:.2e}");
    assert!(drift < LONG_RUN_DRIFT);
    // Just past it: refused, naming the key and the limit.
    let e = with_step(1.01, true)
        .err()
        .expect("1.01 x the limit is refused")
        .to_string();
    assert!(
        e.contains("time.fixed_dt") && e.contains("elastic stability limit"),
        "{e}"
    );
    // The check off: stable within the Gershgorin factor, stopped far past it.
    let backends: &[Backend] = if common::gpu_available(true) {
        &[Backend::Cpu, Backend::Gpu]
    } else {
        &[Backend::Cpu]
    };
    for &backend in backends {
        // (2e4 steps on the CPU, 5e3 on lavapipe.)
        let steps = if backend == Backend::Cpu { 2e4 } else { 5e3 };
        let b = with_step(1.3, false).unwrap();
        let o = run(&b, backend, steps * 1.3 * limit, 1e3 * limit)
            .unwrap_or_else(|e| panic!("1.3 x the limit on {backend:?}: {e}"));
        let drift = energy_drift(&o);
        eprintln!("{backend:?}: fixed step at 1.3 of the limit: drift {drift:.2e}");
        assert!(
            drift < LONG_RUN_DRIFT,
            "{backend:?}: 1.3 x drifts {drift:.2e}"
        );
        let b = with_step(3.0, false).unwrap();
        match run(&b, backend, steps * 3.0 * limit, 1e3 * limit) {
            Err(e @ (EngineError::Unstable { .. } | EngineError::NonFinite { .. })) => {
                eprintln!("{backend:?}: fixed step at 3 x the limit: {e}")
            }
            other => panic!("{backend:?}: 3 x the limit is not stopped: {other:?}"),
        }
    }
}

fn bw(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .args(args)
        .output()
        .unwrap()
}

/// The stderr of a run the detector stopped (exit status 3), which says each of `wants`.
fn stopped_saying(o: &std::process::Output, wants: &[&str]) -> String {
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    eprintln!("{e}");
    assert_eq!(o.status.code(), Some(3), "{e}");
    for want in wants {
        assert!(e.contains(want), "no {want:?} in: {e}");
    }
    e
}

/// "at t = T s (step N)" of a detector's message.
fn time_and_step(message: &str) -> (String, String) {
    let at = message.find("at t = ").expect("a time") + 7;
    let rest = &message[at..];
    let t = rest[..rest.find(' ').unwrap()].to_string();
    let st = rest.find("(step ").expect("a step") + 6;
    let n = rest[st..st + rest[st..].find(')').unwrap()].to_string();
    (t, n)
}

/// The detector on a scene made unstable on purpose, through the command line on both
/// backends: stopped at the same step with its message (exit status 3), the outputs so far and
/// a checkpoint of the last good record kept; a restart from that checkpoint meets the same end
/// at the same step (the checkpoint is the state the run had there).
#[test]
fn the_detector_stops_a_scene_made_unstable_on_purpose_on_both_backends() {
    let dir = std::env::temp_dir().join(format!("bw-unstable-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let scene = case("unstable_on_purpose");
    let mut seen = vec![];
    let backends: &[&str] = if common::gpu_available(true) {
        &["cpu", "gpu"]
    } else {
        &["cpu"]
    };
    for &backend in backends {
        let out = dir.join(backend);
        let o = bw(&[
            "run",
            "--backend",
            backend,
            "--out",
            out.to_str().unwrap(),
            scene.to_str().unwrap(),
        ]);
        let e = stopped_saying(
            &o,
            &[
                "numerical instability at t = ",
                "particle ",
                "(of block)",
                "of its radius",
                "likely cause: fixed_dt 4.680e-4 s is ",
                "x the elastic limit",
                "are kept, flushed; the state of the last good record",
            ],
        );
        // The outputs so far are there and readable, the checkpoint stands at a record.
        let ck: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("checkpoint.json")).unwrap())
                .unwrap();
        let t_good = ck["time"].as_f64().unwrap();
        assert!(t_good > 0.0, "{backend}: the last good record is the start");
        let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
        let last: f64 = csv
            .lines()
            .last()
            .unwrap()
            .split(',')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(
            last >= t_good,
            "{backend}: the CSV ends at {last} before {t_good}"
        );
        let nc = std::process::Command::new("ncdump")
            .args(["-h", out.join("run.nc").to_str().unwrap()])
            .output();
        if let Ok(nc) = nc {
            assert!(nc.status.success(), "{backend}: run.nc unreadable");
        }
        let (t, step) = time_and_step(&e);
        seen.push((t.clone(), step.clone()));
        if backend == "cpu" {
            let ck_path = out.join("checkpoint.json");
            let r = bw(&["run", "--restart", ck_path.to_str().unwrap()]);
            let re = String::from_utf8_lossy(&r.stderr).into_owned();
            assert_eq!(r.status.code(), Some(3), "restart: {re}");
            assert_eq!(time_and_step(&re), (t, step), "restart: {re}");
        }
    }
    assert!(
        seen.windows(2).all(|w| w[0] == w[1]),
        "the backends stop at different steps: {seen:?}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A co-simulation with a stiff partner at a window too long for it: the caisson FMU 1000
/// times lighter diverges within a few windows; the run stops as unstable (exit status 3)
/// naming the wall's jump and the window, with its outputs so far kept (a co-simulation writes
/// no checkpoint), never running on with nonsense.
#[test]
fn a_stiff_partner_at_a_window_too_long_for_it_stops_the_run_with_its_cause() {
    let fmu = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fmu/caisson.fmu");
    assert!(
        fmu.exists(),
        "{} is missing: build the FMUs first with scripts/build-fmus.sh (the README's test command does)",
        fmu.display()
    );
    let dir = std::env::temp_dir().join(format!("bw-stiff-partner-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = bw(&[
        "run",
        "--out",
        dir.to_str().unwrap(),
        case("cosim_stiff").to_str().unwrap(),
    ]);
    stopped_saying(
        &o,
        &[
            "numerical instability at t = ",
            "the wall's displacement input moves it by",
            "a partner too stiff for the window of 2.000e-3 s",
            "no checkpoint (a co-simulation run writes none)",
        ],
    );
    let csv = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    assert!(csv.lines().count() > 2, "the records so far are kept");
    std::fs::remove_dir_all(&dir).ok();
}

/// The suite's long and large versions (benchmarks, `cargo test --release --test stability --
/// --ignored --nocapture`; figures in BENCHMARKS.md): the long runs' full 1e6 steps on both
/// backends, the dense pile to its end (twice CI's time) and with 100 particles per block.
#[test]
#[ignore = "a benchmark: minutes on lavapipe"]
fn long_and_large_versions() {
    let gpu = common::gpu_available(true);
    for name in ["long_run_undamped", "long_run"] {
        let b = load(name, &|_| {});
        for backend in [Backend::Cpu, Backend::Gpu] {
            if backend == Backend::Gpu && !gpu {
                continue;
            }
            let o = run(&b, backend, 10.9, 0.02).unwrap_or_else(|e| panic!("{e}"));
            assert_stable(name, backend, &b, &o);
            eprintln!(
                "{name} ({backend:?}): energy drift {:.2e}",
                energy_drift(&o)
            );
        }
    }
    let o = check_case("dense_pile", None).1;
    eprintln!("dense_pile to 0.3 s: {} steps, {:.1} s", o.steps, o.wall);
    let big = |s: &mut breakwater::scene::Scene| {
        for body in &mut s.bodies {
            body.particles = Some(100);
        }
    };
    let b = load("dense_pile", &big);
    let o = run(&b, Backend::Cpu, 0.3, 1e-3).unwrap_or_else(|e| panic!("{e}"));
    assert_stable("dense_pile (100 per block)", Backend::Cpu, &b, &o);
}
