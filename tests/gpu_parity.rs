//! GPU backend against the CPU backend, on lavapipe in CI (or any Vulkan adapter).
//!
//! Bounds: after a few hundred steps GPU f64 positions match CPU f64 to a few times what is
//! measured, each test its own bound (relative to the displacement scale, see `compare`), and
//! the failed and broken bond sets are identical. Both run the same formulas in the same order;
//! they differ only where the GPU rounds differently: its own x^N (exp/log in software, about
//! 1e-15 relative against libm's pow) and fused multiply-adds the shader compiler may form.
//! Such last-bit differences grow slowly in a few hundred steps. Measured on lavapipe
//! (2026-12-19), each bound 2 to 10 times that: 4.3e-12 the free fall with landing (the largest:
//! the landing's tensile time-step limit rounds 1e3 times worse, see `run_both`), 4.1e-14 to
//! 2.7e-13 breaking at 20 m/s, 1.2e-12 loose particles (1.7e-13 on 2026-12-15: contacts with
//! friction amplify last bits differently from one lavapipe build to the next), 1.0e-13 the
//! plate.
//! Without a Vulkan adapter these tests print why and pass, unless BREAKWATER_REQUIRE_GPU=1
//! (set by .ci/run), where they fail.

mod common;
use breakwater::engine::gpu::{GpuContext, GpuEngine};
use breakwater::engine::EngineError;
use breakwater::engine::{Backend, Engine};
use breakwater::engine::{Query, Step};
use breakwater::physics::bond::status;
use common::scene_above_floor;

fn gpu_available(f64_needed: bool) -> bool {
    match GpuContext::open(f64_needed) {
        Ok(c) => {
            eprintln!("GPU adapter: {} ({:?})", c.info.name, c.info.device_type);
            true
        }
        Err(e) => {
            if std::env::var("BREAKWATER_REQUIRE_GPU").as_deref() == Ok("1") {
                panic!("GPU required but not available: {e}");
            }
            eprintln!("skipping GPU test: {e}");
            false
        }
    }
}

fn drop_model(speed: f64, extra: &str) -> breakwater::engine::Model {
    let t = format!(
        r#"
[[bodies]]
shape = "tetrapod"
type = "80t"
particles = 300
position = [0.0, 0.0, {{z}}]
velocity = [0.3, 0.0, -{speed}]
{extra}
[[planes]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
"#
    );
    scene_above_floor(&t, 2e-3).1.model
}

/// Largest position difference relative to the largest displacement from the start.
fn compare<A: breakwater::real::Real, B: breakwater::real::Real>(
    x0: &[[f64; 3]],
    cpu: &[[A; 3]],
    gpu: &[[B; 3]],
) -> f64 {
    let mut disp: f64 = 0.0;
    let mut diff: f64 = 0.0;
    for i in 0..cpu.len() {
        for k in 0..3 {
            disp = disp.max((cpu[i][k].f64() - x0[i][k]).abs());
            diff = diff.max((cpu[i][k].f64() - gpu[i][k].f64()).abs());
        }
    }
    diff / disp
}

/// Position difference, CPU and GPU bond status, CPU and GPU (failed, broken) counts.
type Outcome = (f64, Vec<u8>, Vec<u8>, (usize, usize), (usize, usize));

fn run_both<T: breakwater::engine::gpu::GpuReal>(
    m: &breakwater::engine::Model,
    steps: u64,
) -> Outcome {
    let mut cpu = Engine::<T>::new(m).unwrap();
    for _ in 0..steps {
        cpu.step().unwrap();
    }
    let mut gpu = GpuEngine::<T>::new(m).unwrap();
    gpu.steps(steps).unwrap();
    let g = gpu.state();
    let x0: Vec<[f64; 3]> = m.particles.iter().map(|p| p.x).collect();
    let rel = compare(&x0, &cpu.state().x, &g.x);
    let cs: Vec<u8> = cpu.bond_status().collect();
    // Same steps: the times agree to the rounding of the dt sequence. While the elastic limit
    // binds that is a few ulps per dt; after a landing the tensile limit q_t / |v_rel| binds,
    // and v_rel is a difference of particle velocities some 1e3 times larger, so its rounding
    // (and the dt's) is 1e3 ulps: 2.9e-12 (f64) and 3e-4 (f32) here (measured on lavapipe).
    let tol = if T::NAME == "f64" { 1e-10 } else { 2e-3 };
    assert!(
        (gpu.time() - cpu.time()).abs() <= tol * cpu.time(),
        "time {} vs {}",
        gpu.time(),
        cpu.time()
    );
    let gs: Vec<u8> = g.bond_state.iter().map(|b| b.status).collect();
    (rel, cs, gs, cpu.bond_counts(), gpu.bond_counts())
}

#[test]
fn free_fall_gpu_f64_matches_cpu_f64() {
    if !gpu_available(true) {
        return;
    }
    let m = drop_model(1.0, "");
    let (rel, cs, gs, cc, gc) = run_both::<f64>(&m, 300);
    eprintln!("free fall + landing, 300 steps: max position difference {rel:.3e} of the displacement; bonds cpu {cc:?} gpu {gc:?}");
    // Measured on lavapipe (2026-12-19): 4.3e-12.
    assert!(rel < 1e-11, "{rel}");
    assert_eq!(cs, gs, "bond status differs");
}

#[test]
fn breaking_case_gpu_f64_matches_cpu_f64_with_identical_failed_and_broken_sets() {
    if !gpu_available(true) {
        return;
    }
    let m = drop_model(20.0, "axis = [1.0, 1.0, 0.0]\nangle_deg = 25.0");
    let (rel, cs, gs, cc, gc) = run_both::<f64>(&m, 1500);
    let broken = cs.iter().filter(|s| **s & status::BROKEN != 0).count();
    eprintln!("20 m/s impact, 1500 steps: max position difference {rel:.3e}; failed/broken cpu {cc:?} gpu {gc:?}");
    assert!(broken > 0, "the case must break bonds");
    assert_eq!(cs, gs, "failed and broken sets differ");
    assert_eq!(cc, gc);
    // Measured on lavapipe (2026-12-19): 4.1e-14.
    assert!(rel < 3e-13, "{rel}");
}

/// The same impact with the strain-rate effect (fib MC2010's dynamic increase factors on the
/// bond strengths, `physics::rate`): the same failed and broken sets.
#[test]
fn breaking_case_with_the_rate_effect_matches_cpu_f64() {
    if !gpu_available(true) {
        return;
    }
    let m = drop_model(
        20.0,
        "axis = [1.0, 1.0, 0.0]\nangle_deg = 25.0\n[materials.concrete]\nstrain_rate_effect = true",
    );
    assert!(m.bond_classes[0].rate_effect);
    let (rel, cs, gs, cc, gc) = run_both::<f64>(&m, 1500);
    eprintln!("20 m/s impact with the rate effect, 1500 steps: max position difference {rel:.3e}; failed/broken cpu {cc:?} gpu {gc:?}");
    assert!(cs.iter().any(|s| *s & status::BROKEN != 0));
    assert_eq!(cs, gs, "failed and broken sets differ");
    // Measured on lavapipe (2026-12-19): 4.6e-14.
    assert!(rel < 3e-13, "{rel}");
}

/// The same impact with a random packing (one bond law per bond, polydisperse radii, Laguerre
/// areas) and the area-scaled contact (reference diameter 0.5 m, the block's particles about
/// 0.56 m): the same failed and broken sets.
#[test]
fn breaking_case_with_a_random_packing_area_contact_and_the_linear_interaction_matches_cpu_f64() {
    if !gpu_available(true) {
        return;
    }
    let m = drop_model(
        20.0,
        "axis = [1.0, 1.0, 0.0]\nangle_deg = 25.0\n[resolution]\npacking = \"random\"\n[materials.concrete]\ncontact_reference_diameter = 0.5\ntension_shear = \"linear\"\nbond_cohesion_factor = 4.0",
    );
    // The linear tension-shear interaction and a strong cohesion: the shear cap in tension is
    // the GPU's too.
    assert!(m.bond_classes.len() > 1000 && m.contact_laws[0].r_ref > 0.0);
    assert!(m.bond_classes.iter().all(|c| c.tension_cap));
    let (rel, cs, gs, cc, gc) = run_both::<f64>(&m, 1500);
    eprintln!("20 m/s impact, random packing, area contact, 1500 steps: max position difference {rel:.3e}; failed/broken cpu {cc:?} gpu {gc:?}");
    assert!(cs.iter().any(|s| *s & status::BROKEN != 0));
    assert_eq!(cs, gs, "failed and broken sets differ");
    // Measured on lavapipe (2026-12-19): 5.1e-14.
    assert!(rel < 3e-13, "{rel}");
}

/// The random packing with a larger interaction range (`bond_interaction_range`): the added
/// bonds, between particles without a Laguerre face, break on the GPU as on the CPU.
#[test]
fn breaking_case_with_a_random_packing_and_an_interaction_range_matches_cpu_f64() {
    if !gpu_available(true) {
        return;
    }
    let scene = |extra: &str| {
        drop_model(
            20.0,
            &format!("axis = [1.0, 1.0, 0.0]\nangle_deg = 25.0\n[resolution]\npacking = \"random\"\n[materials.concrete]\n{extra}"),
        )
    };
    let (base, m) = (scene(""), scene("bond_interaction_range = 1.6"));
    assert!(
        m.bonds.len() > base.bonds.len() * 11 / 10,
        "{} bonds against {}",
        m.bonds.len(),
        base.bonds.len()
    );
    let (rel, cs, gs, cc, gc) = run_both::<f64>(&m, 1500);
    eprintln!("20 m/s impact, random packing, interaction range 1.6, 1500 steps: max position difference {rel:.3e}; failed/broken cpu {cc:?} gpu {gc:?}");
    assert!(cs.iter().any(|s| *s & status::BROKEN != 0));
    assert_eq!(cs, gs, "failed and broken sets differ");
    // Measured on lavapipe (2026-12-19): 2.7e-13.
    assert!(rel < 2e-12, "{rel}");
}

/// A small reinforced plate on its edge supports hit hard by a block: fixed support particles,
/// the never-failing rebar class beside fracture bonds, contacts between different diameters.
#[test]
fn reinforced_plate_impact_gpu_f64_matches_cpu_f64() {
    if !gpu_available(true) {
        return;
    }
    let (_, b) = common::scene(
        r#"
[effects]
gravity = false
[[bodies]]
shape = "plate"
size = [0.48, 0.48, 0.12]
diameter = 0.04
axis = [0.0, 1.0, 0.0]
angle_deg = 90.0
supports = { edges = "y", width = 0.08 }
rebar = { spacing = 0.16 }
[[bodies]]
shape = "tetrapod"
type = "0.5t"
particles = 100
position = [0.70, 0.0, 0.0]
axis = [0.0, 1.0, 0.0]
angle_deg = -90.0
velocity = [-8.0, 0.0, 0.0]
"#,
    );
    let m = &b.model;
    let (rel, cs, gs, cc, gc) = run_both::<f64>(m, 1500);
    eprintln!("plate impact, 1500 steps: max position difference {rel:.3e}; failed/broken cpu {cc:?} gpu {gc:?}");
    assert!(cc.0 > 0, "the case must fail bonds");
    let rebar: Vec<usize> = (0..m.bonds.len())
        .filter(|&k| !m.bond_classes[m.bonds[k].2 as usize].fracture)
        .collect();
    assert!(!rebar.is_empty());
    for &k in &rebar {
        assert_eq!(cs[k], 0, "a rebar bond failed on the CPU");
        assert_eq!(gs[k], 0, "a rebar bond failed on the GPU");
    }
    assert_eq!(cs, gs, "failed and broken sets differ");
    // Measured on lavapipe (2026-12-19): 1.0e-13 (8.4e-14 on 2026-12-15).
    assert!(rel < 8e-13, "{rel}");
}

/// Loose particles (no bonds) hitting the floor: many particle-particle contacts with history
/// (friction, damping), the contact search of the GPU against the CPU's Verlet list.
#[test]
fn loose_particles_gpu_f64_matches_cpu_f64() {
    if !gpu_available(true) {
        return;
    }
    let t = r#"
[effects]
bonds = "none"
[[bodies]]
shape = "tetrapod"
type = "5t"
particles = 150
position = [0.0, 0.0, {z}]
velocity = [0.5, 0.2, -3.0]
[[planes]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
"#;
    let m = scene_above_floor(t, 2e-3).1.model;
    let (rel, _, _, _, _) = run_both::<f64>(&m, 2000);
    eprintln!("loose particles onto the floor, 2000 steps: max position difference {rel:.3e} of the displacement");
    // Measured on lavapipe (2026-12-19): 1.2e-12 (1.7e-13 on 2026-12-15).
    assert!(rel < 1e-11, "{rel}");
}

#[test]
fn gpu_f32_matches_cpu_f32_and_stays_near_f64() {
    if !gpu_available(false) {
        return;
    }
    let m = drop_model(1.0, "");
    let mut cpu64 = Engine::<f64>::new(&m).unwrap();
    for _ in 0..300 {
        cpu64.step().unwrap();
    }
    let (rel32, _, _, cc, gc) = run_both::<f32>(&m, 300);
    let mut gpu = GpuEngine::<f32>::new(&m).unwrap();
    gpu.steps(300).unwrap();
    let x0: Vec<[f64; 3]> = m.particles.iter().map(|p| p.x).collect();
    let rel64 = compare(&x0, &cpu64.state().x, &gpu.state().x);
    eprintln!("GPU f32, 300 steps: {rel32:.3e} of the displacement from CPU f32, {rel64:.3e} from CPU f64; bonds cpu {cc:?} gpu {gc:?}");
    // f32 positions of ~2 m resolve 2.4e-7 m; the displacement here is a few mm, so a few
    // ulps of difference are ~1e-4 of it, and GPU pow/FMA rounding differs from the CPU's.
    assert!(rel32 < 2e-3, "{rel32}");
    assert!(rel64 < 5e-3, "{rel64}");
}

#[test]
fn advance_to_lands_on_the_end_time() {
    if !gpu_available(false) {
        return;
    }
    let m = drop_model(1.0, "");
    let mut gpu = GpuEngine::<f32>::new(&m).unwrap();
    gpu.advance_to(1e-3).unwrap();
    let t = gpu.time();
    assert!((t - 1e-3).abs() < 1e-9, "{t}");
    gpu.advance_to(2.5e-3).unwrap();
    assert!((gpu.time() - 2.5e-3).abs() < 1e-9, "{}", gpu.time());
}

#[test]
fn clumps_get_a_clear_unsupported_error() {
    if !gpu_available(false) {
        return;
    }
    let m = drop_model(1.0, "rigid = true");
    match GpuEngine::<f32>::new(&m) {
        Err(EngineError::Unsupported(what)) => assert!(what.contains("clumps")),
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("clumps must be refused"),
    }
}

#[test]
fn f64_on_an_adapter_without_it_gets_the_clear_message() {
    let e = breakwater::engine::gpu::check_f64("test adapter", wgpu::Features::empty(), true)
        .unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("\"test adapter\" does not support double precision"),
        "{msg}"
    );
    assert!(
        msg.contains("--precision f32") && msg.contains("--backend cpu"),
        "{msg}"
    );
    assert!(breakwater::engine::gpu::check_f64("a", wgpu::Features::empty(), false).is_ok());
    assert!(breakwater::engine::gpu::check_f64("a", wgpu::Features::SHADER_F64, true).is_ok());
}

fn cli(envs: &[(&str, &str)], args: &[&str]) -> (Option<i32>, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .args(args)
        .envs(envs.iter().copied())
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

#[test]
fn cli_without_a_vulkan_driver_exits_with_a_clear_message() {
    let dir = std::env::temp_dir().join(format!("bw-nogpu-{}", std::process::id()));
    // A fresh folder: an earlier run with the same process id may have left one.
    let _ = std::fs::remove_dir_all(&dir);
    let (code, err) = cli(
        &[
            ("VK_ICD_FILENAMES", "/nonexistent/icd.json"),
            ("VK_DRIVER_FILES", "/nonexistent/icd.json"),
        ],
        &[
            "run",
            "--default",
            "--backend",
            "gpu",
            "--out",
            dir.to_str().unwrap(),
        ],
    );
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("no GPU adapter found") && err.contains("--backend cpu"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    // The GPU is opened before the default breakwater is packed: the run fails at once and
    // leaves no outputs.
    assert!(!dir.exists(), "{} was written", dir.display());
}

#[test]
fn cli_f64_on_an_adapter_without_f64_exits_with_a_clear_message() {
    if !gpu_available(false) {
        return;
    }
    let dir = std::env::temp_dir().join(format!("bw-nof64-{}", std::process::id()));
    // A fresh folder: an earlier run with the same process id may have left one.
    let _ = std::fs::remove_dir_all(&dir);
    let (code, err) = cli(
        &[("BREAKWATER_GPU_MASK_F64", "1")],
        &[
            "run",
            "--default",
            "--backend",
            "gpu",
            "--precision",
            "f64",
            "--out",
            dir.to_str().unwrap(),
        ],
    );
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("does not support double precision") && err.contains("--precision f32"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    // The GPU is opened before the default breakwater is packed: the run fails at once and
    // leaves no outputs.
    assert!(!dir.exists(), "{} was written", dir.display());
}

/// Numbers in scientific notation, for the printed differences.
fn sci(d: &[f64]) -> String {
    d.iter()
        .map(|x| format!("{x:.2e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The relative difference of two results (0 when both are 0).
fn rel_diff(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        ((a - b) / a.abs().max(b.abs())).abs()
    }
}

/// The tension bar of the calibration (`validation::uniaxial`), of a quarter of its section
/// (0.8 x 0.15 x 0.15 m, particles of 0.05 m), pulled five times faster (lavapipe's steps are
/// slow) to just past its peak, on the GPU against the CPU: its modulus, peak and work of fracture, and the failure
/// modes at the peak.
#[test]
fn the_tension_bar_calibrates_on_the_gpu_as_on_the_cpu() {
    use breakwater::validation::uniaxial::{uniaxial_test_on, Bar};
    if !gpu_available(true) {
        return;
    }
    let m = breakwater::physics::concrete::Material::default();
    let run = |be| {
        uniaxial_test_on(
            &m,
            [0.8, 0.15, 0.15],
            0.05,
            Bar::Lattice(0.0),
            0.025,
            0.002,
            be,
        )
        .unwrap()
    };
    let (c, g) = (run(Backend::Cpu), run(Backend::Gpu));
    let d = [
        rel_diff(c.modulus, g.modulus),
        rel_diff(c.peak.0, g.peak.0),
        rel_diff(c.work_per_area, g.work_per_area),
    ];
    eprintln!("tension bar: modulus {:.4e} / {:.4e} Pa, peak {:.6e} / {:.6e} Pa, work {:.6e} / {:.6e} J/m^2 (CPU / GPU): differences {}; modes at the peak {:?} / {:?}", c.modulus, g.modulus, c.peak.0, g.peak.0, c.work_per_area, g.work_per_area, sci(&d), c.modes_at_peak, g.modes_at_peak);
    assert!(
        d[0] < TENSION_BOUND[0] && d[1] < TENSION_BOUND[1] && d[2] < TENSION_BOUND[2],
        "{d:?}"
    );
    assert_eq!(c.modes_at_peak, g.modes_at_peak);
    // Past the peak: the bar softens.
    assert!(
        c.final_stress < 0.9 * c.peak.0,
        "{} of {}",
        c.final_stress,
        c.peak.0
    );
}

/// The splitting disc (`validation::brazilian`), 0.1 m across, 0.03 m long, particles of
/// 0.015 m, loaded five times faster than the calibration through its peak, on both backends: the peak load and its time, where it failed first.
#[test]
fn the_splitting_disc_calibrates_on_the_gpu_as_on_the_cpu() {
    use breakwater::validation::brazilian::{splitting_test_on, ASTM_STRIP};
    if !gpu_available(true) {
        return;
    }
    let m = breakwater::physics::concrete::Material::default();
    let run = |be| {
        splitting_test_on(
            &m,
            (0.1, 0.03, 0.015),
            ("random", 1),
            (0.01, 0.004, ASTM_STRIP),
            be,
        )
        .unwrap()
    };
    let (c, g) = (run(Backend::Cpu), run(Backend::Gpu));
    let d = [
        rel_diff(c.peak_load, g.peak_load),
        rel_diff(c.strip_failure_load.unwrap(), g.strip_failure_load.unwrap()),
        rel_diff(c.failed_fraction, g.failed_fraction),
    ];
    eprintln!("splitting disc: peak {:.6e} / {:.6e} N at {:.4e} / {:.4e} s, first failure near a strip at {:?} / {:?} N (CPU / GPU): differences {}", c.peak_load, g.peak_load, c.peak_time, g.peak_time, c.strip_failure_load, g.strip_failure_load, sci(&d));
    assert!(
        d[0] < SPLITTING_BOUND[0] && d[1] < SPLITTING_BOUND[1] && d[2] < SPLITTING_BOUND[2],
        "{d:?}"
    );
}

/// The notched beam (`validation::bending`, 139 particles) loaded past its peak, the loader
/// five times faster once the load has fallen (the speed set between two advances): the peak,
/// the work and the failure modes on both backends.
#[test]
fn the_notched_beam_calibrates_on_the_gpu_as_on_the_cpu() {
    use breakwater::validation::bending::{notched_beam_on, BeamLoading};
    if !gpu_available(true) {
        return;
    }
    let m = breakwater::physics::concrete::Material::default();
    let loading = BeamLoading {
        v0: 0.1,
        v_post: 0.5,
        deflection_end: 6e-4,
    };
    let run = |be| notched_beam_on(&m, 0.2, 0.05, ("random", 1), loading, be).unwrap();
    let (c, g) = (run(Backend::Cpu), run(Backend::Gpu));
    let d = [
        rel_diff(c.peak.0, g.peak.0),
        rel_diff(c.work, g.work),
        rel_diff(c.nominal_strength, g.nominal_strength),
    ];
    eprintln!("notched beam: peak {:.6e} / {:.6e} N, work {:.6e} / {:.6e} J, modes {:?} / {:?} (CPU / GPU): differences {}", c.peak.0, g.peak.0, c.work, g.work, c.modes, g.modes, sci(&d));
    assert!(
        d[0] < BEAM_BOUND[0] && d[1] < BEAM_BOUND[1] && d[2] < BEAM_BOUND[2],
        "{d:?}"
    );
    // The load fell below 80 % of the peak with bonds failed: the loader's speed was switched.
    let last = c.curve.last().unwrap().1;
    assert!(
        last < 0.8 * c.peak.0 && c.modes[3] > 0,
        "{last} of {}",
        c.peak.0
    );
    assert_eq!(c.modes, g.modes);
}

/// Bounds on the relative differences, in the order each test lists them. Measured on lavapipe
/// (2026-12-19): the bar's modulus 9.3e-16, its peak and work 0 (the sums agree to the last
/// bit), so 1e-13; the disc's peak 6.0e-12 and first strip failure 4.0e-12, and the same
/// failed bonds; the beam's peak 6.6e-12, work 5.5e-12, nominal strength 6.6e-12.
const TENSION_BOUND: [f64; 3] = [1e-13, 1e-13, 1e-13];
const SPLITTING_BOUND: [f64; 3] = [5e-11, 4e-11, 1e-15];
const BEAM_BOUND: [f64; 3] = [5e-11, 5e-11, 5e-11];
