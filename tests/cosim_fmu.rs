//! FMUs as co-simulation partners, with the FMUs of fmus/ built from source
//! (`scripts/build-fmus.sh`, which the README's test command runs first):
//! - both FMUs are inspected and pass FMPy's validation and a stand-alone FMPy simulation;
//! - the Goda FMU drives the DEM like the built-in load (momentum within a stated tolerance);
//! - the FMI 2.0 caisson FMU takes the DEM's wall force and its displacement comes back into
//!   the DEM's wall, checked against the caisson's equation integrated here by the test;
//! - every bad FMU and bad connection is refused with its message.

mod common;
use breakwater::cosim::dem::{DemPartner, DemWall, DemWave, GodaPartner};
use breakwater::cosim::fmu::{fmu_log, inspect, FmiVersion, FmuPartner, FmuSpec};
use breakwater::cosim::{Connection, Extrapolation, Master, Ordering, Partner, Shared};
use breakwater::engine::{self, Backend, Simulator};
use std::cell::RefCell;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::rc::Rc;

fn fmu(name: &str) -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target/fmu")
        .join(format!("{name}.fmu"));
    assert!(
        p.is_file(),
        "{} is missing: build the FMUs first with scripts/build-fmus.sh (the README's test command does)",
        p.display()
    );
    p
}

/// FMPy's command: BREAKWATER_FMPY, else target/fmpy/bin/fmpy (scripts/test.sh makes it).
fn fmpy() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("BREAKWATER_FMPY") {
        return Some(PathBuf::from(p));
    }
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fmpy/bin/fmpy");
    p.is_file().then_some(p)
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bw-cosim-fmu-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn both_fmus_describe_themselves_and_pass_fmpy() {
    let g = inspect(&fmu("goda_wave")).unwrap();
    assert_eq!(g.fmi_version, FmiVersion::V3);
    assert_eq!(g.model_name, "goda_wave");
    let cs = g.co_simulation.as_ref().expect("co-simulation");
    assert!(cs.can_handle_variable_communication_step_size);
    assert!(!g.model_exchange);
    assert_eq!(g.variable("pressure").unwrap().len, 3);
    assert_eq!(g.variable("pressure").unwrap().causality, "output");
    assert_eq!(g.variable("hd").unwrap().start.as_deref(), Some("10"));
    assert!(g
        .binaries
        .contains(&"binaries/x86_64-linux/goda_wave.so".to_string()));
    let c = inspect(&fmu("caisson")).unwrap();
    assert_eq!(c.fmi_version, FmiVersion::V2);
    let cs = c.co_simulation.as_ref().unwrap();
    assert!(!cs.can_handle_variable_communication_step_size);
    assert!(cs.can_get_and_set_fmu_state);
    assert_eq!(c.variable("force").unwrap().unit.as_deref(), Some("N"));
    assert_eq!(
        c.variable("displacement").unwrap().unit.as_deref(),
        Some("m")
    );
    assert_eq!(
        c.variable("damping").unwrap().unit.as_deref(),
        Some("N.s/m")
    );
    assert_eq!(
        c.default_experiment.as_ref().unwrap().step_size,
        Some(0.001)
    );
    // The command line: the table and JSON.
    let exe = env!("CARGO_BIN_EXE_breakwater");
    let out = std::process::Command::new(exe)
        .args(["fmu", "inspect"])
        .arg(fmu("caisson"))
        .output()
        .unwrap();
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{table}");
    assert!(table.contains("FMI version      2.0"), "{table}");
    assert!(
        table.contains("force                   5 input        continuous  Real        1 N"),
        "{table}"
    );
    let out = std::process::Command::new(exe)
        .args(["fmu", "inspect", "--json"])
        .arg(fmu("goda_wave"))
        .output()
        .unwrap();
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["fmi_version"], "3.0");
    assert_eq!(j["co_simulation"]["model_identifier"], "goda_wave");

    // FMPy: validation and a stand-alone simulation of each.
    let Some(fmpy) = fmpy() else {
        assert!(
            std::env::var("BREAKWATER_REQUIRE_FMPY").is_err(),
            "FMPy is required (BREAKWATER_REQUIRE_FMPY) but neither BREAKWATER_FMPY nor target/fmpy/bin/fmpy exists"
        );
        eprintln!("FMPy not found: its checks are skipped (scripts/test.sh installs it)");
        return;
    };
    for name in ["goda_wave", "caisson"] {
        let out = std::process::Command::new(&fmpy)
            .arg("validate")
            .arg(fmu(name))
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success() && text.contains("No problems found"),
            "{name}: {text}{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let d = scratch("fmpy");
    let csv = d.join("goda.csv");
    let out = std::process::Command::new(&fmpy)
        .args([
            "simulate",
            "--stop-time",
            "1",
            "--output-interval",
            "0.25",
            "--output-file",
        ])
        .arg(&csv)
        .arg(fmu("goda_wave"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // At t = 0.5 s the pulse is at its peak: Goda's p2 and p1 (evaluated here by the crate).
    let p =
        breakwater::physics::goda::goda(&breakwater::physics::goda::GodaInput::paper()).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let row = text
        .lines()
        .find(|l| l.starts_with("0.5,"))
        .expect("a row at 0.5 s");
    let pressure: Vec<f64> = row
        .split(',')
        .nth(2)
        .unwrap()
        .split(' ')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(
        (pressure[0] / p.p2 - 1.0).abs() < 1e-12 && (pressure[1] / p.p1 - 1.0).abs() < 1e-12,
        "{row}"
    );
    let csv = d.join("caisson.csv");
    let out = std::process::Command::new(&fmpy)
        .args([
            "simulate",
            "--stop-time",
            "2",
            "--output-interval",
            "0.001",
            "--start-values",
            "force",
            "1e6",
            "--output-file",
        ])
        .arg(&csv)
        .arg(fmu("caisson"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // A steady 1 MN below the 5 MN sliding force settles on the spring: F / k = 1 mm.
    let text = std::fs::read_to_string(&csv).unwrap();
    let last = text.lines().last().unwrap();
    let x: f64 = last.split(',').nth(1).unwrap().parse().unwrap();
    assert!((x - 1.0e-3).abs() < 1e-8, "{last}");
}

/// A free concrete slab (no gravity, no contacts) facing the paper's Goda wave along +x.
const SLAB: &str = r#"
[effects]
gravity = false
contacts = false
bonds = "elastic"
[[bodies]]
name = "slab"
shape = "plate"
size = [0.5, 1.5, 4.0]
diameter = 0.25
position = [0.0, 0.0, 0.0]
[wave]
direction = [1.0, 0.0, 0.0]
[wave.goda]
hd = 10.0
t = 12.0
h = 15.0
h_prime = 10.0
d = 8.0
hc = 5.0
"#;

fn momentum_x(sim: &dyn Simulator<f64>) -> f64 {
    sim.momentum().0[0]
}

#[test]
fn the_goda_fmu_drives_the_dem_like_the_built_in_load() {
    let s = breakwater::scene::parse(SLAB, "<slab>").unwrap();
    let b = breakwater::setup::build(&s, "<slab>").unwrap();
    let wave = breakwater::loads::wave::wave_load(&s.loads, &b.load_context())
        .unwrap()
        .unwrap();
    // What the run applies: the scene's built loads.
    let active: Vec<&dyn breakwater::loads::model::ActiveLoad> =
        b.loads.iter().map(|l| &**l).collect();
    let (end, window): (f64, f64) = (0.3, 0.01);
    let n = (end / window).round() as usize;
    // (1) The built-in load: exposure refreshed every window, as the run does at each record.
    let mut direct = engine::build::<f64>(&b.model, Backend::Cpu).unwrap();
    for k in 1..=n {
        breakwater::driver::refresh_loads(&mut *direct, &active).unwrap();
        direct.advance_to(k as f64 * window).unwrap();
    }
    let p_direct = momentum_x(&*direct);
    assert!(p_direct > 0.0);
    // (2), (3): the DEM as a partner, its profile from the built-in Goda partner or the FMU.
    let run = |source: Box<dyn Partner>| -> (f64, Vec<f64>, f64) {
        let sim = engine::build::<f64>(&b.model, Backend::Cpu).unwrap();
        let dem = Rc::new(RefCell::new(
            DemPartner::new(
                "dem",
                sim,
                Some(DemWave {
                    exposure: wave.clone(),
                    swl: 0.0,
                    points: 3,
                    factor: false,
                }),
                None,
            )
            .unwrap(),
        ));
        let src = source.name().to_string();
        let mut m = Master::new(
            vec![source, Box::new(Shared::new(&dem))],
            &[
                Connection::new(&src, "elevation", "dem", "wave_elevation"),
                Connection::new(&src, "pressure", "dem", "wave_pressure"),
            ],
            window,
            Ordering::GaussSeidel,
            Extrapolation::Linear,
        )
        .unwrap();
        m.run_to(end).unwrap();
        // The test keeps its own handle on the DEM partner the master steps.
        let dem = dem.borrow();
        let (partners, master) = m.cost();
        (momentum_x(dem.sim()), partners, master)
    };
    let pressure = wave.pressure.clone();
    let (p_builtin, ..) = run(Box::new(GodaPartner::new(
        "goda",
        pressure,
        wave.schedule.clone(),
        0.0,
    )));
    let spec = FmuSpec {
        name: "wave".into(),
        file: fmu("goda_wave"),
        units: [("elevation", "m"), ("pressure", "Pa")]
            .into_iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect(),
        outputs: vec!["elevation".into(), "pressure".into()],
        stop_time: end,
        ..Default::default()
    };
    let (p_fmu, cost, master) = run(Box::new(FmuPartner::new(&spec).unwrap()));
    let rel = |a: f64| (a / p_direct - 1.0).abs();
    println!(
        "x momentum after {end} s: built-in load {p_direct:.6e}, built-in Goda partner {p_builtin:.6e} ({:.2e}), goda_wave FMU {p_fmu:.6e} ({:.2e}); FMU {:.3} ms, DEM {:.3} s, master {:.3} ms",
        rel(p_builtin),
        rel(p_fmu),
        1e3 * cost[0],
        cost[1],
        1e3 * master
    );
    // Stated tolerance 1e-3: the built-in pulse is a chord table of the sine (within 3e-4 of
    // it), the partners' pressure is straight between window ends (a chord of 0.01 s).
    assert!(rel(p_builtin) < 1e-3, "{p_builtin} vs {p_direct}");
    assert!(rel(p_fmu) < 1e-3, "{p_fmu} vs {p_direct}");
}

/// The caisson's equation, integrated here (semi-implicit Euler with the return mapping of an
/// elastic-perfectly-plastic foundation, fmus/caisson's documented scheme) from the forces
/// the DEM gave in each window.
fn caisson_displacements(forces: &[f64], h: f64, p: [f64; 5]) -> Vec<f64> {
    let [m, k, fy, c, hi] = p;
    let (mut x, mut v, mut xp) = (0.0f64, 0.0f64, 0.0f64);
    let mut out = Vec::new();
    for f in forces {
        let n = (h / hi * (1.0 - 1e-12)).ceil().max(1.0) as usize;
        let dt = h / n as f64;
        for _ in 0..n {
            v += dt * (f - c * v - k * (x - xp)) / m;
            x += dt * v;
            let trial = k * (x - xp);
            if trial.abs() > fy {
                xp = x - trial.signum() * fy / k;
            }
        }
        out.push(x);
    }
    out
}

/// A 0.5 x 1 x 1 m slab centred at x = `x` (no gravity, elastic bonds) before a plane at
/// x = 0 facing -x ("caisson_face").
fn slab_before_a_face(x: f64) -> String {
    format!(
        r#"
[effects]
gravity = false
bonds = "elastic"
[[bodies]]
name = "slab"
shape = "plate"
size = [0.5, 1.0, 1.0]
diameter = 0.25
position = [{x}, 0.0, 0.0]
[[planes]]
name = "caisson_face"
point = [0.0, 0.0, 0.0]
normal = [-1.0, 0.0, 0.0]
"#
    )
}

#[test]
fn the_caisson_fmu_moves_the_wall_the_dem_pushes() {
    // A slab pressed against the caisson's face (a plane at x = 0, the domain at x < 0) by a
    // steady load; the caisson slides on its foundation (the load is above its sliding force).
    let text = slab_before_a_face(-0.4);
    let s = breakwater::scene::parse(&text, "<caisson>").unwrap();
    let b = breakwater::setup::build(&s, "<caisson>").unwrap();
    let mut sim = engine::build::<f64>(&b.model, Backend::Cpu).unwrap();
    // The slab starts a little clear of the face; the load closes the gap.
    let x_max = b
        .model
        .particles
        .iter()
        .map(|p| p.x[0] + p.radius)
        .fold(f64::MIN, f64::max);
    assert!(x_max < 0.0, "the slab starts clear of the face ({x_max})");
    let weight: Vec<f64> = b.model.particles.iter().map(|p| p.mass).collect();
    let push = 2.0e5;
    sim.add_load(breakwater::loads::SurfaceLoad::constant_force(
        "push",
        [push, 0.0, 0.0],
        &weight,
    ))
    .unwrap();
    let dem = DemPartner::new(
        "dem",
        sim,
        None,
        Some(DemWall {
            index: 0,
            direction: [1.0, 0.0, 0.0],
        }),
    )
    .unwrap();
    // mass, stiffness, yield force, damping, internal step.
    let params = [2.0e4, 5.0e7, 1.0e5, 1.0e6, 1.0e-4];
    let names = [
        "mass",
        "stiffness",
        "yield_force",
        "damping",
        "internal_step",
    ];
    let spec = FmuSpec {
        name: "caisson".into(),
        file: fmu("caisson"),
        parameters: names
            .iter()
            .zip(params)
            .map(|(n, v)| (n.to_string(), v))
            .collect(),
        inputs: vec!["force".into()],
        outputs: vec!["displacement".into()],
        stop_time: 0.2,
        ..Default::default()
    };
    let caisson = FmuPartner::new(&spec).unwrap();
    let window = 0.002;
    let mut m = Master::new(
        vec![Box::new(dem), Box::new(caisson)],
        &[
            Connection::new("dem", "wall_force", "caisson", "force"),
            Connection::new("caisson", "displacement", "dem", "wall_displacement"),
        ],
        window,
        Ordering::GaussSeidel,
        Extrapolation::Constant,
    )
    .unwrap();
    let (mut forces, mut fmu_x, mut wall_x) = (Vec::new(), Vec::new(), Vec::new());
    for k in 1..=100 {
        m.run_to(k as f64 * window).unwrap();
        forces.push(m.partners()[0].output(0)[0]);
        wall_x.push(m.partners()[0].output(1)[0]);
        fmu_x.push(m.partners()[1].output(0)[0]);
    }
    let expected = caisson_displacements(&forces, window, params);
    let scale = expected.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let worst = expected
        .iter()
        .zip(&fmu_x)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!(
        "caisson: force at the end {:.4e} N (push {push:.1e}), displacement {:.4e} m, worst difference from the equation {worst:.2e} m",
        forces.last().unwrap(),
        fmu_x.last().unwrap()
    );
    // The slab pushes: the force reaches the load's size.
    assert!(forces.iter().any(|f| *f > 0.5 * push), "{forces:?}");
    // The FMU's displacement is its equation's for the DEM's forces (to rounding: 1e-9 of it).
    assert!(scale > 1e-4, "the caisson moved ({scale} m)");
    assert!(worst < 1e-9 * scale, "{worst} of {scale}");
    // And it came back into the DEM: the wall stood where the FMU put it a window earlier.
    for k in 1..wall_x.len() {
        assert_eq!(wall_x[k], fmu_x[k - 1], "window {k}");
    }
    assert_eq!(wall_x[0], 0.0);
}

/// `caisson.fmu` with its model description changed by `edit` (or its binary left out).
fn doctored(name: &str, edit: &dyn Fn(&str) -> String, keep_binary: bool) -> PathBuf {
    doctored_fmu("caisson", name, edit, keep_binary)
}

/// FMU `source` with its model description changed by `edit` (or its binary left out).
fn doctored_fmu(
    source: &str,
    name: &str,
    edit: &dyn Fn(&str) -> String,
    keep_binary: bool,
) -> PathBuf {
    let src = std::fs::File::open(fmu(source)).unwrap();
    let mut z = zip::ZipArchive::new(src).unwrap();
    let d = scratch(name);
    let path = d.join(format!("{source}.fmu"));
    let mut w = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    for i in 0..z.len() {
        let mut f = z.by_index(i).unwrap();
        let fname = f.name().to_string();
        let mut bytes = Vec::new();
        f.read_to_end(&mut bytes).unwrap();
        if fname.starts_with("binaries/") && !keep_binary {
            continue;
        }
        if fname == "modelDescription.xml" {
            bytes = edit(&String::from_utf8(bytes).unwrap()).into_bytes();
        }
        w.start_file(fname, zip::write::SimpleFileOptions::default())
            .unwrap();
        w.write_all(&bytes).unwrap();
    }
    w.finish().unwrap();
    path
}

fn caisson_spec(file: PathBuf) -> FmuSpec {
    FmuSpec {
        name: "caisson".into(),
        file,
        inputs: vec!["force".into()],
        outputs: vec!["displacement".into()],
        stop_time: 1.0,
        ..Default::default()
    }
}

fn refused(spec: &FmuSpec) -> String {
    match FmuPartner::new(spec) {
        Ok(_) => panic!("{spec:?} was accepted"),
        Err(e) => e,
    }
}

#[test]
fn bad_fmus_and_bad_connections_are_refused_with_their_message() {
    let good = caisson_spec(fmu("caisson"));
    let cases: Vec<(&str, FmuSpec, &str)> = vec![
        (
            "missing variable",
            FmuSpec {
                outputs: vec!["rotation".into()],
                ..good.clone()
            },
            "has no variable \"rotation\" (output); its variables are mass, stiffness",
        ),
        (
            "wrong causality",
            FmuSpec {
                inputs: vec!["displacement".into()],
                ..good.clone()
            },
            "variable \"displacement\" has causality output, but the scene connects it as an input",
        ),
        (
            "a parameter set that is an input",
            FmuSpec {
                parameters: [("force".to_string(), 1.0)].into_iter().collect(),
                ..good.clone()
            },
            "\"force\" has causality input; only parameters can be set in parameters",
        ),
        (
            "wrong variability",
            caisson_spec(doctored(
                "variability",
                &|x| x.replace(
                    r#"name="displacement" valueReference="6" causality="output" variability="continuous""#,
                    r#"name="displacement" valueReference="6" causality="output" variability="constant""#,
                ),
                true,
            )),
            "variable \"displacement\" has variability constant; an exchanged signal must be continuous or discrete",
        ),
        (
            "wrong type",
            caisson_spec(doctored(
                "type",
                &|x| x.replace(r#"<Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 8 -->"#, r#"<Integer start="0"/>
    </ScalarVariable>
    <!-- index 8 -->"#),
                true,
            )),
            "variable \"displacement\" is of type Integer; only Real (FMI 2) and Float64 (FMI 3) variables are exchanged",
        ),
        (
            "model exchange only",
            caisson_spec(doctored(
                "me",
                &|x| {
                    let a = x.find("<CoSimulation").unwrap();
                    let b = a + x[a..].find("/>").unwrap() + 2;
                    format!("{}<ModelExchange modelIdentifier=\"caisson\"/>{}", &x[..a], &x[b..])
                },
                true,
            )),
            "is a model-exchange FMU without a co-simulation interface",
        ),
        (
            "no binary",
            caisson_spec(doctored("nobinary", &|x| x.to_string(), false)),
            "has no binary for this platform: binaries/linux64/caisson.so is missing (the archive has no binaries)",
        ),
        (
            "unit mismatch",
            FmuSpec {
                units: [("displacement".to_string(), "mm".to_string())].into_iter().collect(),
                ..good.clone()
            },
            "variable \"displacement\" is in m, but the scene's units give it mm",
        ),
        (
            "no unit",
            FmuSpec {
                name: "wave".into(),
                file: fmu("goda_wave"),
                outputs: vec!["pressure".into()],
                stop_time: 1.0,
                ..Default::default()
            },
            "variable \"pressure\" declares no unit; give it in the partner's units (units = { pressure = \"...\" })",
        ),
    ];
    for (what, spec, want) in cases {
        let e = refused(&spec);
        assert!(e.contains(want), "{what}: {e}");
        println!("{what}: {e}");
    }
    // A corrupt archive: the first half of a good one.
    let d = scratch("corrupt");
    let bytes = std::fs::read(fmu("caisson")).unwrap();
    let bad = d.join("half.fmu");
    std::fs::write(&bad, &bytes[..bytes.len() / 2]).unwrap();
    let e = refused(&caisson_spec(bad.clone()));
    assert!(
        e.contains("half.fmu: not an FMU: the archive cannot be read as a zip file"),
        "{e}"
    );
    // A zip without a model description.
    let nomd = d.join("nomd.fmu");
    let mut w = zip::ZipWriter::new(std::fs::File::create(&nomd).unwrap());
    w.start_file("readme.txt", zip::write::SimpleFileOptions::default())
        .unwrap();
    w.write_all(b"not an FMU").unwrap();
    w.finish().unwrap();
    let e = refused(&caisson_spec(nomd));
    assert!(
        e.contains("not an FMU: the archive has no modelDescription.xml"),
        "{e}"
    );

    // A parameter the FMU rejects at initialisation: the error, and the FMU's own log line
    // with the instance name; the instance is freed (no terminate after an error).
    let e = refused(&FmuSpec {
        name: "caisson_bad_mass".into(),
        parameters: [("mass".to_string(), -1.0)].into_iter().collect(),
        ..good.clone()
    });
    assert!(
        e.contains("FMU \"caisson_bad_mass\": leaving initialisation failed"),
        "{e}"
    );
    let log = fmu_log();
    assert!(
        log.iter().any(|l| l.contains("fmu \"caisson_bad_mass\"")
            && l.contains("mass [kg] must be positive and finite (got -1)")),
        "{log:?}"
    );

    // The fixed communication step: a window that changes is refused in the step.
    let mut p = FmuPartner::new(&good).unwrap();
    p.do_step(0.0, 0.01).unwrap();
    let e = p.do_step(0.01, 0.005).unwrap_err();
    assert!(e.contains("the FMU needs every communication step to be 0.01 s (canHandleVariableCommunicationStepSize is false), but this window is 0.005 s"), "{e}");
}

#[test]
fn the_caisson_fmu_saves_and_restores_its_state() {
    let spec = FmuSpec {
        parameters: [("yield_force".to_string(), 1.0e9)].into_iter().collect(),
        ..caisson_spec(fmu("caisson"))
    };
    let mut p = FmuPartner::new(&spec).unwrap();
    assert!(p.can_save());
    let f = breakwater::cosim::WindowInput {
        value: vec![1.0e6],
        slope: vec![0.0],
    };
    p.set_input(0, &f).unwrap();
    p.do_step(0.0, 0.01).unwrap();
    p.save().unwrap();
    p.do_step(0.01, 0.01).unwrap();
    let once = p.output(0);
    p.restore().unwrap();
    p.do_step(0.01, 0.01).unwrap();
    assert_eq!(
        p.output(0),
        once,
        "the step from the restored state repeats exactly"
    );
    // The goda_wave FMU (FMI 3) cannot save: fmi 0.8 has no FMI 3 state calls.
    let g = FmuPartner::new(&FmuSpec {
        name: "wave".into(),
        file: fmu("goda_wave"),
        outputs: vec!["factor".into()],
        units: [("factor".to_string(), "1".to_string())]
            .into_iter()
            .collect(),
        stop_time: 1.0,
        ..Default::default()
    })
    .unwrap();
    assert!(!g.can_save());
}

#[test]
fn a_moved_wall_acts_the_same_on_both_backends() {
    // The slab of the caisson test clear of the face, the face moved 1 mm into it after
    // the first millisecond: the backends agree on the wall force and the positions.
    match breakwater::engine::gpu::GpuContext::open(true) {
        Ok(_) => {}
        Err(e) => {
            assert!(
                std::env::var("BREAKWATER_REQUIRE_GPU").as_deref() != Ok("1"),
                "GPU required but not available: {e}"
            );
            eprintln!("skipping the GPU half: {e}");
            return;
        }
    }
    let text = slab_before_a_face(-0.38);
    let s = breakwater::scene::parse(&text, "<wall>").unwrap();
    let b = breakwater::setup::build(&s, "<wall>").unwrap();
    let front = b
        .model
        .particles
        .iter()
        .map(|p| p.x[0] + p.radius)
        .fold(f64::MIN, f64::max);
    let moved = [front - 0.001, 0.0, 0.0];
    let run = |backend: Backend| {
        let mut sim = engine::build::<f64>(&b.model, backend).unwrap();
        sim.advance_to(1e-3).unwrap();
        sim.set_wall_point(0, moved).unwrap();
        assert_eq!(sim.wall_points()[0], moved);
        sim.advance_to(1.00001e-3).unwrap();
        let x: Vec<[f64; 3]> = sim.state().x.to_vec();
        (sim.wall_forces()[0], x)
    };
    let (fc, xc) = run(Backend::Cpu);
    let (fg, xg) = run(Backend::Gpu);
    assert!(fc[0] > 0.0, "the moved wall pushes back ({fc:?})");
    assert!(
        (fc[0] - fg[0]).abs() < 1e-9 * fc[0].abs(),
        "{fc:?} vs {fg:?}"
    );
    let worst = xc
        .iter()
        .zip(&xg)
        .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).abs()))
        .fold(0.0, f64::max);
    assert!(worst < 1e-12, "{worst}");
    assert!(engine::build::<f64>(&b.model, Backend::Cpu)
        .unwrap()
        .set_wall_point(3, [0.0; 3])
        .unwrap_err()
        .to_string()
        .contains("wall 3 does not exist (the model has 1 walls)"));
}

#[test]
fn the_built_in_goda_partner_equals_the_direct_run_bit_for_bit() {
    // The slab under the built-in load, directly (exposure refreshed at each record, as the
    // run does) and through the master with the Goda partner handing over its pulse's
    // schedule; windows land on the records. Both backends where a GPU is there.
    let s = breakwater::scene::parse(SLAB, "<slab>").unwrap();
    let b = breakwater::setup::build(&s, "<slab>").unwrap();
    let wave = breakwater::loads::wave::wave_load(&s.loads, &b.load_context())
        .unwrap()
        .unwrap();
    // What the run applies: the scene's built loads.
    let active: Vec<&dyn breakwater::loads::model::ActiveLoad> =
        b.loads.iter().map(|l| &**l).collect();
    let window = 0.01;
    let mut backends = vec![Backend::Cpu];
    match breakwater::engine::gpu::GpuContext::open(true) {
        Ok(_) => backends.push(Backend::Gpu),
        Err(e) => {
            assert!(
                std::env::var("BREAKWATER_REQUIRE_GPU").as_deref() != Ok("1"),
                "GPU required but not available: {e}"
            );
        }
    }
    for backend in backends {
        // lavapipe (the CI's GPU) is slow: fewer windows there.
        let n = if backend == Backend::Cpu { 12 } else { 3 };
        let mut direct = engine::build::<f64>(&b.model, backend).unwrap();
        for k in 1..=n {
            breakwater::driver::refresh_loads(&mut *direct, &active).unwrap();
            direct.advance_to(k as f64 * window).unwrap();
        }
        let dem = Rc::new(RefCell::new(
            DemPartner::new(
                "dem",
                engine::build::<f64>(&b.model, backend).unwrap(),
                Some(DemWave {
                    exposure: wave.clone(),
                    swl: 0.0,
                    points: 3,
                    factor: true,
                }),
                None,
            )
            .unwrap(),
        ));
        let goda = GodaPartner::new("goda", wave.pressure.clone(), wave.schedule.clone(), 0.0);
        let mut m = Master::new(
            vec![Box::new(goda), Box::new(Shared::new(&dem))],
            &[
                Connection::new("goda", "elevation", "dem", "wave_elevation"),
                Connection::new("goda", "peak_pressure", "dem", "wave_pressure"),
                Connection::new("goda", "factor", "dem", "wave_factor"),
            ],
            window,
            Ordering::GaussSeidel,
            Extrapolation::Linear,
        )
        .unwrap();
        for k in 1..=n {
            m.run_to(k as f64 * window).unwrap();
        }
        // The test keeps its own handle on the DEM partner the master steps.
        let dem = dem.borrow();
        let (a, c) = (direct.state(), dem.sim().state());
        assert_eq!(direct.time(), dem.sim().time());
        assert_eq!(direct.stats().steps, dem.sim().stats().steps, "{backend:?}");
        assert!(
            a.x == c.x && a.v == c.v && a.w == c.w,
            "{backend:?}: the states differ"
        );
        assert!(momentum_x(&*direct) > 0.0);
        println!(
            "{backend:?}: {} steps, equal bit for bit",
            direct.stats().steps
        );
    }
}

/// Writes scene `text` to a scratch folder `name` and runs it with `breakwater run --out`;
/// returns the folder, the scene, the output folder and what the run printed.
fn run_scene(name: &str, text: &str) -> (PathBuf, PathBuf, PathBuf, String) {
    let d = scratch(name);
    let scene = d.join(format!("{name}.toml"));
    std::fs::write(&scene, text).unwrap();
    let out = d.join("out");
    let r = std::process::Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .arg("run")
        .arg(&scene)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&r.stdout).to_string();
    assert!(
        r.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&r.stderr)
    );
    (d, scene, out, stdout)
}

#[test]
fn a_scene_runs_as_a_cosimulation_and_records_every_exchanged_signal() {
    // cases/cosim_caisson.toml with the FMUs' absolute paths: the goda_wave FMU pushes a slab
    // onto the caisson FMU's face.
    let case = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/cosim_caisson.toml"),
    )
    .unwrap();
    let text = case
        .replace(
            "\"../target/fmu/goda_wave.fmu\"",
            &format!("{:?}", fmu("goda_wave").display().to_string()),
        )
        .replace(
            "\"../target/fmu/caisson.fmu\"",
            &format!("{:?}", fmu("caisson").display().to_string()),
        );
    let (d, scene, out, stdout) = run_scene("scene", &text);
    let exe = env!("CARGO_BIN_EXE_breakwater");
    assert!(
        stdout.contains("co-simulation: 100 windows; wave "),
        "{stdout}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["coupling"]["windows"], 100);
    // The energy books, the moved wall's work counted: what is left is dissipated (impacts,
    // damping), not created.
    let (work, dissipated) = common::work_and_dissipated(&summary);
    assert!(
        dissipated >= 0.0 && work > 0.0,
        "work {work} J, dissipated {dissipated} J"
    );

    let f = netcdf::open(out.join("run.nc")).unwrap();
    let get = |name: &str| -> Vec<f64> { f.variable(name).unwrap().get_values(..).unwrap() };
    let t = get("window_time");
    assert_eq!(t.len(), 101, "the start and 100 windows");
    assert!((t[100] - 0.2).abs() < 1e-12);
    let units = |name: &str| -> String {
        match f
            .variable(name)
            .unwrap()
            .attribute_value("units")
            .unwrap()
            .unwrap()
        {
            netcdf::AttributeValue::Str(s) => s,
            v => panic!("{v:?}"),
        }
    };
    assert_eq!(units("exchange_caisson_displacement"), "m");
    assert_eq!(units("exchange_dem_wall_force"), "N");
    assert_eq!(units("exchange_wave_pressure"), "Pa");
    assert_eq!(get("exchange_wave_pressure").len(), 3 * 101);
    let force = get("exchange_dem_wall_force");
    let x = get("exchange_caisson_displacement");
    assert!(
        force.iter().cloned().fold(0.0, f64::max) > 1e4,
        "the slab reached the face"
    );
    // The caisson steps before the DEM (Gauss-Seidel, FMUs first): in window k it holds the
    // force extrapolated linearly from the last two window ends to the window's middle.
    let held: Vec<f64> = (1..101)
        .map(|k| {
            let prev = if k >= 2 { force[k - 2] } else { force[0] };
            force[k - 1] + 0.5 * (force[k - 1] - prev)
        })
        .collect();
    let expected = caisson_displacements(&held, 0.002, [2.0e4, 5.0e7, 1.0e5, 1.0e6, 1.0e-4]);
    let scale = x.iter().cloned().fold(0.0, f64::max);
    assert!(scale > 1e-4, "the caisson moved ({scale} m)");
    for k in 1..101 {
        assert!(
            (x[k] - expected[k - 1]).abs() <= 1e-9 * scale,
            "window {k}: {} vs {}",
            x[k],
            expected[k - 1]
        );
    }
    println!(
        "scene: peak force on the face {:.3e} N, caisson displacement at 0.2 s {:.4e} m",
        force.iter().cloned().fold(0.0, f64::max),
        x[100]
    );

    // What a co-simulation run with FMUs cannot do yet is refused, with the reason.
    let r = std::process::Command::new(exe)
        .arg("run")
        .arg(&scene)
        .args(["--checkpoint-every", "0.05", "--out"])
        .arg(d.join("out2"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success());
    assert!(
        err.contains(
            "a co-simulation run with FMUs writes no checkpoints (it cannot resume from one)"
        ),
        "{err}"
    );
    // A scene error: a window that does not divide the output interval.
    let bad = d.join("bad.toml");
    std::fs::write(&bad, text.replace("window = 0.002", "window = 0.003")).unwrap();
    let r = std::process::Command::new(exe)
        .arg("check")
        .arg(&bad)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("cosim.window") && err.contains("must divide time.output_interval"),
        "{err}"
    );
}

#[test]
fn an_iterated_cosimulation_converges_to_the_implicit_exchange() {
    // cases/cosim_caisson.toml with the built-in Goda partner as the wave (the goda_wave FMU
    // is FMI 3, which fmi 0.8 cannot save) and [cosim.iterate]: every window is repeated from
    // saved states until the exchanged values reproduce themselves. Converged, the caisson
    // held the mean of the DEM's forces at the window's two ends (the line from the start
    // value to the end value, at the middle).
    let case = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/cosim_caisson.toml"),
    )
    .unwrap();
    let a = case.find("[[cosim.fmu]]\nname = \"wave\"").unwrap();
    let b = case.find("[[cosim.fmu]]\nname = \"caisson\"").unwrap();
    let text = format!("{}{}", &case[..a], &case[b..])
        .replace(
            "[cosim]\nwindow = 0.002",
            "[cosim]\nwindow = 0.002\ngoda = \"wave\"",
        )
        .replace(
            "\"../target/fmu/caisson.fmu\"",
            &format!("{:?}", fmu("caisson").display().to_string()),
        )
        + "\n[cosim.iterate]\nmax = 30\ntol = 1e-10\n";
    let (_, _, out, _) = run_scene("iterated", &text);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let passes = summary["coupling"]["passes"].as_u64().unwrap();
    assert_eq!(summary["coupling"]["windows"], 100);
    assert!(
        passes > 100,
        "some windows needed more than one pass ({passes})"
    );
    let f = netcdf::open(out.join("run.nc")).unwrap();
    let get = |name: &str| -> Vec<f64> { f.variable(name).unwrap().get_values(..).unwrap() };
    let force = get("exchange_dem_wall_force");
    let x = get("exchange_caisson_displacement");
    let held: Vec<f64> = (1..101).map(|k| 0.5 * (force[k - 1] + force[k])).collect();
    let expected = caisson_displacements(&held, 0.002, [2.0e4, 5.0e7, 1.0e5, 1.0e6, 1.0e-4]);
    let scale = x.iter().cloned().fold(0.0, f64::max);
    assert!(scale > 1e-4, "the caisson moved ({scale} m)");
    let worst = (1..101)
        .map(|k| (x[k] - expected[k - 1]).abs())
        .fold(0.0, f64::max);
    println!(
        "iterated: 100 windows in {passes} passes; displacement {:.4e} m; worst difference from the implicit exchange {worst:.2e} m",
        x[100]
    );
    assert!(worst < 1e-6 * scale, "{worst} of {scale}");
}

#[test]
fn an_fmi3_fmu_that_gives_its_units_directly_is_loaded_with_them() {
    // FMI 3 allows unit="..." on a Float64 variable; fmi-schema 0.8's strict parser refuses
    // the attribute, so the description is given to it without, and the units are read here.
    let file = doctored_fmu(
        "goda_wave",
        "units",
        &|x| {
            x.replace(
                r#"<Float64 name="pressure""#,
                r#"<Float64 name="pressure" unit="Pa""#,
            )
            .replace(
                r#"<Float64 name="elevation""#,
                r#"<Float64 name="elevation" unit="m" quantity="Length""#,
            )
        },
        true,
    );
    // As written, fmi-schema refuses it (what this works around).
    let mut xml = String::new();
    zip::ZipArchive::new(std::fs::File::open(&file).unwrap())
        .unwrap()
        .by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut xml)
        .unwrap();
    assert!(fmi::schema::deserialize::<fmi::schema::fmi3::Fmi3ModelDescription>(&xml).is_err());
    let info = inspect(&file).unwrap();
    assert_eq!(
        info.variable("pressure").unwrap().unit.as_deref(),
        Some("Pa")
    );
    assert_eq!(
        info.variable("elevation").unwrap().unit.as_deref(),
        Some("m")
    );
    let mut p = FmuPartner::new(&FmuSpec {
        name: "wave".into(),
        file,
        outputs: vec!["elevation".into(), "pressure".into()],
        stop_time: 1.0,
        ..Default::default()
    })
    .unwrap();
    assert_eq!(p.outputs()[1].unit, "Pa");
    p.do_step(0.0, 0.5).unwrap();
    let g =
        breakwater::physics::goda::goda(&breakwater::physics::goda::GodaInput::paper()).unwrap();
    assert!((p.output(1)[1] / g.p1 - 1.0).abs() < 1e-12);
}

/// The built-in Goda wave as the partner "wave" of the DEM, its pulse's schedule handed over
/// (a coupled run then equals the direct one bit for bit, windows on the records).
const GODA_PARTNER: &str =
    "\n[cosim]\nwindow = 0.01\ngoda = \"wave\"\n[cosim.dem]\nwave = true\nwave_factor = true\n\
    [[cosim.connect]]\nfrom = \"wave.elevation\"\nto = \"dem.wave_elevation\"\n\
    [[cosim.connect]]\nfrom = \"wave.peak_pressure\"\nto = \"dem.wave_pressure\"\n\
    [[cosim.connect]]\nfrom = \"wave.factor\"\nto = \"dem.wave_factor\"\n";

/// Runs the scene `text` through the driver on the CPU in f64, with no outputs, `observer`
/// seeing every step.
fn run_slab_observed(
    text: &str,
    observer: &mut (dyn engine::StepObserver<f64> + Send),
) -> breakwater::output::summary::Summary {
    let s = breakwater::scene::parse(text, "<slab>").unwrap();
    let b = breakwater::setup::build(&s, "<slab>").unwrap();
    let opts = breakwater::driver::RunOptions {
        precision: breakwater::driver::Precision::F64,
        threads: 2,
        out: None,
        progress: false,
        backend: Backend::Cpu,
        checkpoint_every: None,
        stop: None,
        scene_text: text.into(),
        scene_file: "<slab>".into(),
        overwrite: false,
    };
    breakwater::driver::run_observed(&s, &b, &opts, observer).unwrap()
}

/// A study's step observer in a co-simulation: the slab under the built-in Goda partner (its
/// pulse's schedule handed over, so the coupled run equals the direct one bit for bit), run
/// through the driver with an observer that logs every step. The observer is lent to the DEM
/// partner for the run: it sees the same steps as in the direct run (windows on the records),
/// and when it asks to end, the run ends at that window's end.
#[test]
fn a_step_observer_sees_every_dem_step_of_a_cosimulation() {
    let cosim = GODA_PARTNER;
    let time = "[time]\nend = 0.03\noutput_interval = 0.01\n";
    // A log of (time, x-momentum) after every step; `stop_at` steps end the run.
    struct Log {
        steps: Vec<(f64, f64)>,
        stop_at: usize,
        finished: bool,
    }
    impl engine::StepObserver<f64> for Log {
        fn after_step(&mut self, sim: &dyn Simulator<f64>) -> bool {
            self.steps.push((sim.time(), momentum_x(sim)));
            self.steps.len() < self.stop_at
        }
        fn finish(&mut self, _: &dyn Simulator<f64>) {
            self.finished = true;
        }
    }
    let run = |text: &str, stop_at: usize| {
        let mut log = Log {
            steps: Vec::new(),
            stop_at,
            finished: false,
        };
        let summary = run_slab_observed(text, &mut log);
        assert!(log.finished, "the observer's finish was called");
        (log.steps, summary.simulated_time)
    };
    let direct_text = format!("{time}{SLAB}");
    let coupled_text = format!("{time}{SLAB}{cosim}");
    let (direct, t_direct) = run(&direct_text, usize::MAX);
    let (coupled, t_coupled) = run(&coupled_text, usize::MAX);
    assert_eq!(t_direct, 0.03);
    assert_eq!(t_coupled, 0.03);
    assert!(direct.len() > 10, "{} steps", direct.len());
    assert!(direct.last().unwrap().1 > 0.0, "the wave pushed the slab");
    let first_difference = direct.iter().zip(&coupled).position(|(a, b)| a != b);
    assert!(
        direct.len() == coupled.len() && first_difference.is_none(),
        "the observer saw other steps: {} and {} steps, first difference at {first_difference:?}",
        direct.len(),
        coupled.len()
    );
    // Ended by the observer in the first window: the run stops at that window's end.
    let (ended, t_ended) = run(&coupled_text, 3);
    assert_eq!(ended.len(), 3);
    assert_eq!(ended[..], direct[..3]);
    assert!(ended[2].0 < 0.01 && t_ended == 0.01, "ended at {t_ended} s");
    println!(
        "observer in a co-simulation: {} steps seen, equal to the direct run's; ended after 3 steps at {t_ended} s",
        coupled.len()
    );
}

/// The scene's own loads (here `[water]`'s buoyancy) act in a co-simulation as in the direct
/// run: the DEM partner replaces only its wave loads each window, and the run's refresh at a
/// record only the scene's loads. The slab, its lower part under water, falls slower by its
/// buoyancy while the Goda partner pushes it; the coupled run's steps equal the direct run's
/// bit for bit (the pulse's schedule handed over, windows on the records), over several records.
#[test]
fn the_scenes_own_loads_act_in_a_cosimulation_as_in_the_direct_run() {
    let cosim = GODA_PARTNER;
    let time = "[time]\nend = 0.05\noutput_interval = 0.01\n";
    let water = "[water]\ndensity = 1030.0\nlevel = 0.5\n";
    struct Log(Vec<(f64, [f64; 3])>);
    impl engine::StepObserver<f64> for Log {
        fn after_step(&mut self, sim: &dyn Simulator<f64>) -> bool {
            self.0.push((sim.time(), sim.momentum().0));
            true
        }
    }
    let run = |text: &str| {
        let mut log = Log(Vec::new());
        run_slab_observed(text, &mut log);
        log.0
    };
    // With gravity: the buoyancy is rho_w g V of the wet part.
    let slab = SLAB.replace("gravity = false", "gravity = true");
    let direct = run(&format!("{time}{slab}{water}"));
    let coupled = run(&format!("{time}{slab}{water}{cosim}"));
    let dry = run(&format!("{time}{slab}{cosim}"));
    let (p_wet, p_dry) = (direct.last().unwrap().1[2], dry.last().unwrap().1[2]);
    assert!(
        // (1030 kg/m^3 over 2.5 m of the 4 m slab of concrete: a ratio near 0.72.)
        p_dry < 0.0 && (0.6..0.8).contains(&(p_wet / p_dry)),
        "the water carries part of the slab's weight: p_z = {p_wet} wet, {p_dry} dry"
    );
    let first_difference = direct.iter().zip(&coupled).position(|(a, b)| a != b);
    assert!(
        direct.len() == coupled.len() && first_difference.is_none(),
        "{} and {} steps, first difference at {first_difference:?}: {:?} against {:?}",
        direct.len(),
        coupled.len(),
        first_difference.map(|k| direct[k]),
        first_difference.map(|k| coupled[k]),
    );
}
