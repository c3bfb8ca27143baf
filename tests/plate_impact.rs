//! The paper's Fig. 8 cases (a 5t block against a reinforced concrete plate at 1.2 and 3.0 m/s)
//! at a coarse resolution: plate particles 0.08 m (3 layers through the 0.2 m thickness), block
//! 200 particles, to the cases' end (10 ms). Full resolution: `breakwater plate
//! cases/plate_impact_1.2.toml cases/plate_impact_3.0.toml` (VALIDATION.md).
//!
//! The paper finds bending at 1.2 m/s and punching shear at 3.0 m/s. Our classifier (defined in
//! `validation::failure_mode` before these runs and kept) finds neither at either speed, at this
//! resolution and at full resolution: the 0.2 m plate's cracking load (5.6e4 N by hand; the model
//! concrete's tensile strength is f_t, `validation::uniaxial`) is 7-16 times below the impact
//! force (~4e5-9e5 N), so bonds fail over the whole plate. The last assertions pin that
//! recorded disagreement, so a change of the physics that alters it shows.

use breakwater::scene;
use breakwater::studies::plate::{run_plate, PlateOptions, PlateRun};
use breakwater::validation::failure_mode::FailureMode;

fn coarse(case: &str) -> PlateRun {
    coarse_to(case, None)
}

/// The case at the coarse resolution, to `end` (the case's own, 10 ms, by default).
fn coarse_to(case: &str, end: Option<f64>) -> PlateRun {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(case);
    let s = scene::load(&path).unwrap();
    let opt = PlateOptions {
        plate_diameter: Some(0.08),
        block_particles: Some(200),
        end,
        ..PlateOptions::default()
    };
    let r = run_plate(s, case, opt).unwrap();
    let c = &r.classification;
    eprintln!(
        "{case}: peak force {:.4e} N, contact {:.3e} s, block at the end {:.3} m/s; failed {} of {} \
         (tension {}, shear {}, broken {}); {} (cone {:.3}, back {:.3}, line {:.3} at {} deg); {} steps in {:.1} s",
        r.peak_force,
        r.contact_duration,
        r.rebound_velocity,
        c.failed,
        r.plate_bonds,
        r.failure_modes[0],
        r.failure_modes[2],
        r.failure_modes[3],
        c.mode,
        c.f_cone,
        c.f_bending,
        c.line_fraction,
        c.line_angle_deg,
        r.steps,
        r.wall_time_s
    );
    for (t, h) in &r.history {
        eprintln!(
            "  {:.0} ms: {} (cone {:.3}, back {:.3}, line {:.3}; {} failed)",
            t * 1e3,
            h.mode,
            h.f_cone,
            h.f_bending,
            h.line_fraction,
            h.failed
        );
    }
    r
}

/// The first 3 ms of the 1.2 m/s case (1.2 s; CI runs it, the whole of both cases is the
/// ignored test below): bonds fail, the first verdict once they do is punching shear, at 2 ms,
/// as in the full run, and by 3 ms the failures have spread beyond the cone.
#[test]
fn the_slow_impact_fails_first_by_punching_shear() {
    let r = coarse_to("cases/plate_impact_1.2.toml", Some(0.003));
    assert!(r.time >= 0.003 && r.time < 0.003 + 1e-4, "{}", r.time);
    assert!(r.classification.failed > 0, "{:?}", r.classification);
    let first = r
        .history
        .iter()
        .find(|(_, h)| h.mode != FailureMode::None)
        .unwrap();
    assert_eq!(first.1.mode, FailureMode::PunchingShear, "{first:?}");
    assert!((first.0 - 0.002).abs() < 1e-4, "{first:?}");
    // By 3 ms (past the force peak) the failures have spread beyond the cone, as at the end
    // of the full run: 2426 of 7697 bonds failed, 28 % of the crack area in the cone.
    let c = &r.classification;
    assert_eq!(c.mode, FailureMode::Mixed, "{c:?}");
    assert!(c.f_cone < 0.3, "{c:?}");
}

#[test]
#[ignore = "long: both cases to 10 ms, 81 s on two cores (2026-12-23); CI runs their first 3 ms \
            (the_slow_impact_fails_first_by_punching_shear); run with --ignored"]
fn plate_impacts_at_1_2_and_3_0_m_s() {
    // The two cases at once, each with a pool of two threads (the results do not depend on
    // the thread count). Side by side they share the two cores; the case that runs longer
    // then has both to itself. On a thread each, it kept one core idle for two thirds of the
    // test (153 s against about 100 s).
    let on_two_threads = |case: &'static str| {
        move || {
            rayon::ThreadPoolBuilder::new()
                .num_threads(2)
                .build()
                .unwrap()
                .install(|| coarse(case))
        }
    };
    let (slow, fast) = std::thread::scope(|s| {
        let slow = s.spawn(on_two_threads("cases/plate_impact_1.2.toml"));
        let fast = s.spawn(on_two_threads("cases/plate_impact_3.0.toml"));
        (slow.join().unwrap(), fast.join().unwrap())
    });
    for r in [&slow, &fast] {
        assert!(r.time >= 0.01 && r.time < 0.01 + 1e-4, "{}", r.time);
        assert!(r.rebar_bonds > 0 && r.plate_bonds > 5000);
        // The block was in contact for most of the run and lost speed to the plate.
        assert!(r.contact_duration > 5e-3, "{}", r.contact_duration);
        assert!(r.rebound_velocity > -r.velocity, "{}", r.rebound_velocity);
        // Front and back faces: one lattice layer each, every particle drawn.
        assert!(r.front.len() > 200 && r.back.len() > 200);
        assert!(r.back.iter().any(|p| p.supported));
        let png = std::env::temp_dir().join(format!(
            "bw-plate-{}-{}.png",
            r.velocity,
            std::process::id()
        ));
        for broken_only in [false, true] {
            r.write_faces(&png, broken_only).unwrap();
            let bytes = std::fs::read(&png).unwrap();
            assert_eq!(&bytes[1..4], b"PNG");
        }
        let _ = std::fs::remove_file(&png);
    }
    // The faster block does more damage and keeps more of its speed (it is breaking through):
    // 6503 vs 6048 of 7697 bonds failed and -2.82 vs -0.88 m/s at this resolution. The slow
    // block fails 79 % of the plate's bonds already, so the difference is small.
    assert!(
        fast.classification.failed > slow.classification.failed,
        "{} vs {}",
        fast.classification.failed,
        slow.classification.failed
    );
    assert!(fast.rebound_velocity < -0.5 * fast.velocity);
    assert!(fast.peak_force > slow.peak_force);
    // Failure starts under the load: the first verdict once bonds have failed is punching shear
    // (1.2 m/s, 2 ms: 53 % of the failures in the cone); it spreads after the force peak.
    let first = slow
        .history
        .iter()
        .find(|(_, h)| h.mode != FailureMode::None)
        .unwrap();
    assert_eq!(first.1.mode, FailureMode::PunchingShear, "{first:?}");
    // The recorded disagreement with the paper (VALIDATION.md): neither bending nor punching.
    // The failures spread beyond the cone (under 30 % in it) and over the front half too (the
    // back half outside the cone holds under 45 %).
    for r in [&slow, &fast] {
        let c = &r.classification;
        assert_eq!(c.mode, FailureMode::Mixed, "{} m/s", r.velocity);
        assert!(c.f_cone < 0.3 && c.f_bending < 0.45, "{c:?}");
    }
}

/// `breakwater plate --velocities`: one run per speed and the mode map's table; the plate's
/// thickness and reinforcement overrides reach the built plate; bad speeds are refused.
#[test]
fn the_mode_map_runs_each_speed_and_writes_its_table() {
    let out = std::env::temp_dir().join(format!("bw-modes-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let case = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/plate_impact_1.2.toml");
    let run = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_breakwater"))
            .args(["plate", case.to_str().unwrap(), "--plate-diameter", "0.08"])
            .args([
                "--block-particles",
                "200",
                "--end",
                "0.002",
                "--threads",
                "1",
            ])
            .args(["--out", out.to_str().unwrap()])
            .args(extra)
            .output()
            .unwrap()
    };
    let o = run(&["--velocities", "0.5,2"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = std::fs::read_to_string(out.join("plate_impact_1.2_modes.csv")).unwrap();
    let rows: Vec<Vec<&str>> = table
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 2, "{table}");
    assert_eq!((rows[0][0], rows[1][0]), ("0.5", "2"));
    // The faster block pushes harder (Hertz: F ~ v^1.2).
    let force = |r: &Vec<&str>| r[1].parse::<f64>().unwrap();
    assert!(force(&rows[1]) > 2.0 * force(&rows[0]), "{table}");
    let json = |name: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join(name)).unwrap()).unwrap()
    };
    assert_eq!(json("plate_impact_1.2_v2.json")["velocity"], 2.0);
    assert!(out.join("plate_impact_1.2_v0.5_faces.png").exists());
    // A thicker plate (5 layers at 0.08 m instead of 3) with bars near both faces: more
    // particles, two mats of bars instead of one.
    let base = json("plate_impact_1.2_v0.5.json");
    let o = run(&[
        "--velocities",
        "0.5",
        "--plate-thickness",
        "0.3",
        "--rebar-cover",
        "0.04",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let thick = json("plate_impact_1.2_v0.5.json");
    let n = |v: &serde_json::Value, k: &str| v[k].as_u64().unwrap();
    let layers = |v: &serde_json::Value| n(v, "plate_particles") as f64 / 612.0;
    assert!((layers(&base) - 3.0).abs() < 0.05 && (layers(&thick) - 5.0).abs() < 0.1);
    let (bars, bars_thick) = (n(&base, "rebar_bonds"), n(&thick, "rebar_bonds"));
    assert!(
        bars_thick.abs_diff(2 * bars) <= bars / 10,
        "{bars} {bars_thick}"
    );
    let o = run(&["--velocities", "1,-2"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--velocities must be positive"));
}
