//! Every bad input gets an error naming the file, the key and what is allowed.

use breakwater::scene;

const BLOCK: &str = r#"
[[bodies]]
shape = "tetrapod"
type = "0.5t"
particles = 60
position = [0.0, 0.0, 2.0]
"#;

/// Parses and builds `text` as "bad.toml" and returns the error text.
fn error_of(text: &str) -> String {
    match scene::parse(text, "bad.toml")
        .and_then(|s| breakwater::setup::build(&s, "bad.toml").map(|_| ()))
    {
        Ok(()) => panic!("expected an error for:\n{text}"),
        Err(e) => {
            let msg = e.to_string();
            assert!(
                msg.starts_with("bad.toml: "),
                "error must name the file: {msg}"
            );
            msg
        }
    }
}

fn assert_has(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "{msg:?} lacks {p:?}");
    }
}

#[test]
fn a_good_scene_builds() {
    let s = scene::parse(BLOCK, "good.toml").unwrap();
    breakwater::setup::build(&s, "good.toml").unwrap();
    let s = scene::parse(scene::DEFAULT_SCENE, "default").unwrap();
    breakwater::setup::build(&s, "default").unwrap();
}

#[test]
fn unknown_keys_are_rejected() {
    let m = error_of(&format!("{BLOCK}colour = \"red\"\n"));
    assert_has(&m, &["unknown field `colour`", "line 7", "expected one of"]);
    let m = error_of(&format!("[time]\nend = 1.0\nstep = 1e-6\n{BLOCK}"));
    assert_has(&m, &["unknown field `step`", "line 3", "fixed_dt"]);
    let m = error_of(&format!(
        "[materials.concrete]\nyoungs_modulus = 3e10\n{BLOCK}"
    ));
    assert_has(&m, &["unknown field `youngs_modulus`", "contact_e"]);
}

#[test]
fn negative_or_zero_young_modulus() {
    let m = error_of(&format!("[materials.concrete]\ncontact_e = -90e9\n{BLOCK}"));
    assert_has(
        &m,
        &["materials.concrete.contact_e", "positive", "-90000000000"],
    );
    let m = error_of(&format!("[materials.concrete]\nyoung = 0.0\n{BLOCK}"));
    assert_has(&m, &["materials.concrete.young", "positive"]);
}

#[test]
fn zero_or_negative_lattice_calibration_factors() {
    for key in [
        "bond_area_factor",
        "bond_tensile_factor",
        "bond_compressive_factor",
        "bond_cohesion_factor",
        "bond_fracture_factor",
        "fracture_energy",
    ] {
        for v in ["0.0", "-0.5"] {
            let m = error_of(&format!("[materials.concrete]\n{key} = {v}\n{BLOCK}"));
            assert_has(&m, &[&format!("materials.concrete.{key}"), "positive"]);
        }
    }
}

#[test]
fn an_interaction_range_outside_one_to_two_and_a_half() {
    for v in ["0.9", "2.6", "nan"] {
        let m = error_of(&format!(
            "[materials.concrete]\nbond_interaction_range = {v}\n{BLOCK}"
        ));
        assert_has(
            &m,
            &["materials.concrete.bond_interaction_range", "[1, 2.5]"],
        );
    }
}

#[test]
fn zero_or_negative_mass_through_density() {
    let m = error_of(&format!("[materials.concrete]\ndensity = 0.0\n{BLOCK}"));
    assert_has(&m, &["materials.concrete.density", "positive"]);
    let m = error_of(&format!("[materials.concrete]\ndensity = -2300.0\n{BLOCK}"));
    assert_has(&m, &["materials.concrete.density", "positive"]);
}

#[test]
fn zero_or_negative_diameter() {
    let m = error_of(&format!("[resolution]\ndiameter = 0.0\n{BLOCK}"));
    assert_has(&m, &["resolution.diameter", "positive"]);
    let m = error_of(&BLOCK.replace("particles = 60", "diameter = -0.1"));
    assert_has(&m, &["bodies[0].diameter", "positive"]);
}

#[test]
fn poisson_ratio_outside_minus_one_to_half() {
    for nu in ["0.5", "-1.0", "0.7"] {
        let m = error_of(&format!("[materials.concrete]\ncontact_nu = {nu}\n{BLOCK}"));
        assert_has(&m, &["materials.concrete.contact_nu", "(-1, 0.5)"]);
    }
    let m = error_of(&format!("[materials.concrete]\nbond_nu = 0.5\n{BLOCK}"));
    assert_has(&m, &["materials.concrete.bond_nu", "(-1, 0.5)"]);
}

#[test]
fn unknown_block_type() {
    let m = error_of(&BLOCK.replace("\"0.5t\"", "\"7t\""));
    assert_has(
        &m,
        &[
            "bodies[0].type",
            "unknown block type \"7t\"",
            "\"0.5t\", \"5t\", \"80t\"",
        ],
    );
    let m = error_of(&BLOCK.replace("shape = \"tetrapod\"", "shape = \"dolos\""));
    assert_has(&m, &["unknown variant `dolos`", "tetrapod", "plate"]);
}

#[test]
fn fixed_dt_above_the_stability_limit() {
    let m = error_of(&format!("[time]\nfixed_dt = 1e-3\n{BLOCK}"));
    assert_has(
        &m,
        &[
            "time.fixed_dt",
            "above the bonds' elastic stability limit",
            "adaptive",
        ],
    );
    // A stable one is accepted.
    let s = scene::parse(&format!("[time]\nfixed_dt = 1e-7\n{BLOCK}"), "ok.toml").unwrap();
    breakwater::setup::build(&s, "ok.toml").unwrap();
}

#[test]
fn overlapping_bodies_at_start() {
    let m = error_of(&format!(
        "{BLOCK}{}",
        BLOCK.replace("[0.0, 0.0, 2.0]", "[0.3, 0.0, 2.0]")
    ));
    assert_has(
        &m,
        &["bodies[1].position", "overlaps bodies[0]", "at start"],
    );
}

#[test]
fn body_through_a_plane_at_start() {
    let m = error_of(&format!(
        "{}[[planes]]\nname = \"floor\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n",
        BLOCK.replace("2.0]", "0.1]")
    ));
    assert_has(&m, &["bodies[0].position", "penetrates plane \"floor\""]);
}

#[test]
fn non_finite_and_degenerate_values() {
    let m = error_of(&BLOCK.replace("[0.0, 0.0, 2.0]", "[nan, 0.0, 2.0]"));
    assert_has(&m, &["bodies[0].position", "finite"]);
    let m = error_of(&format!(
        "{BLOCK}[[planes]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 0.0]\n"
    ));
    assert_has(&m, &["planes[0].normal", "non-zero"]);
    let m = error_of("title = \"empty\"\n");
    assert_has(&m, &["bodies", "no bodies"]);
    let m = error_of(&format!("[time]\nend = 0.0\n{BLOCK}"));
    assert_has(&m, &["time.end", "positive"]);
}

#[test]
fn impossible_popovics_curve() {
    // A peak strain so small that the secant modulus exceeds E: no N > 1 exists.
    let m = error_of(&format!(
        "[materials.concrete]\ntensile_peak_strain = 1e-5\n{BLOCK}"
    ));
    assert_has(
        &m,
        &[
            "materials.concrete.tensile_peak_strain",
            "must be below young",
        ],
    );
}

#[test]
fn unknown_material() {
    let m = error_of(&format!("{BLOCK}material = \"steel\"\n"));
    assert_has(
        &m,
        &[
            "bodies[0].material",
            "unknown material \"steel\"",
            "concrete",
        ],
    );
}

#[test]
fn missing_file() {
    let e = scene::load(std::path::Path::new("/nonexistent/scene.toml"))
        .unwrap_err()
        .to_string();
    assert_has(&e, &["/nonexistent/scene.toml", "cannot read"]);
}

#[test]
fn the_cli_reports_the_error_and_exits_non_zero() {
    let dir = std::env::temp_dir().join(format!("bw-cli-{}", std::process::id()));
    // A fresh folder: an earlier run with the same process id may have left one.
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(&path, BLOCK.replace("\"0.5t\"", "\"7t\"")).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .args([
            "run",
            path.to_str().unwrap(),
            "--out",
            dir.join("out").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_has(&err, &["bad.toml", "bodies[0].type", "unknown block type"]);
    assert!(!err.contains("panicked"));
}

#[test]
fn every_shipped_case_builds() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) == Some("toml") {
            let s = scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
            breakwater::setup::build(&s, &path.display().to_string())
                .unwrap_or_else(|e| panic!("{e}"));
            n += 1;
        }
    }
    assert!(n >= 6, "{n} cases");
}

#[test]
fn reinforcement_cover_outside_the_plate() {
    const PLATE: &str = r#"
[[bodies]]
shape = "plate"
size = [1.0, 1.0, 0.2]
diameter = 0.05
position = [0.0, 0.0, 0.0]
"#;
    let m = error_of(&format!(
        "{PLATE}rebar = {{ spacing = 0.2, cover = 0.1 }}\n"
    ));
    assert_has(
        &m,
        &[
            "bodies[0].rebar.cover",
            "less than half the plate's thickness",
        ],
    );
    let m = error_of(&format!(
        "{PLATE}rebar = {{ spacing = 0.2, cover = -0.03 }}\n"
    ));
    assert_has(&m, &["bodies[0].rebar.cover", "positive"]);
    let s = scene::parse(
        &format!("{PLATE}rebar = {{ spacing = 0.2, cover = 0.03 }}\n"),
        "ok.toml",
    )
    .unwrap();
    breakwater::setup::build(&s, "ok.toml").unwrap();
}

#[test]
fn plane_contact_kinds_and_their_moduli() {
    let plane = |extra: &str| {
        format!("{BLOCK}\n[[planes]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n{extra}\n")
    };
    assert_has(
        &error_of(&plane("contact = \"soft\"")),
        &[
            "planes[0].contact",
            "\"soft\"",
            "same_material",
            "rigid",
            "elastic",
        ],
    );
    assert_has(
        &error_of(&plane("contact = \"elastic\"\npoisson = 0.2")),
        &["planes[0].young", "Young's modulus"],
    );
    assert_has(
        &error_of(&plane("contact = \"elastic\"\nyoung = 3e10")),
        &["planes[0].poisson"],
    );
    assert_has(
        &error_of(&plane("contact = \"elastic\"\nyoung = -1.0\npoisson = 0.2")),
        &["planes[0].young", "positive"],
    );
    assert_has(
        &error_of(&plane("contact = \"elastic\"\nyoung = 3e10\npoisson = 0.6")),
        &["planes[0].poisson", "between -1 and 0.5"],
    );
    assert_has(
        &error_of(&plane("contact = \"rigid\"\nyoung = 3e10")),
        &["planes[0].young", "only used with contact = \"elastic\""],
    );
    // The good ones build, and name their kind in the model.
    for (extra, kind) in [
        ("", breakwater::engine::model::WallKind::SameMaterial),
        (
            "contact = \"rigid\"",
            breakwater::engine::model::WallKind::Rigid,
        ),
        (
            "contact = \"elastic\"\nyoung = 3e10\npoisson = 0.2",
            breakwater::engine::model::WallKind::Elastic {
                young: 3e10,
                poisson: 0.2,
            },
        ),
    ] {
        let s = scene::parse(&plane(extra), "good.toml").unwrap();
        let b = breakwater::setup::build(&s, "good.toml").unwrap();
        assert_eq!(b.model.walls[0].kind, kind);
    }
}

#[test]
fn lowest_surface_places_the_particles_and_rejects_nonsense() {
    let text = BLOCK.replace(
        "position = [0.0, 0.0, 2.0]",
        "position = [0.0, 0.0, 2.0]\nlowest_surface = 0.25",
    );
    let s = scene::parse(&text, "good.toml").unwrap();
    let b = breakwater::setup::build(&s, "good.toml").unwrap();
    let low = b
        .model
        .particles
        .iter()
        .map(|p| p.x[2] - p.radius)
        .fold(f64::INFINITY, f64::min);
    assert!((low - 0.25).abs() < 1e-12, "{low}");
    let bad = BLOCK.replace(
        "position = [0.0, 0.0, 2.0]",
        "position = [0.0, 0.0, 2.0]\nlowest_surface = nan",
    );
    assert_has(&error_of(&bad), &["bodies[0].lowest_surface", "finite"]);
}

#[test]
fn the_concrete_keys_of_the_new_envelope() {
    let m = error_of(&format!("[materials.concrete]\ntan_phi = -0.1\n{BLOCK}"));
    assert_has(&m, &["materials.concrete.tan_phi", "zero or positive"]);
    // The default tensile strength (fib MC2010) needs f_cm above 8 MPa.
    let m = error_of(&format!(
        "[materials.concrete]\ncompressive_strength = 6e6\n{BLOCK}"
    ));
    assert_has(&m, &["materials.concrete.tensile_strength", "8 MPa"]);
    let m = error_of(&format!(
        "[materials.concrete]\ntension_softening = \"linear\"\n{BLOCK}"
    ));
    assert_has(
        &m,
        &["unknown variant `linear`", "fracture_energy", "popovics"],
    );
    let m = error_of(&format!(
        "[materials.concrete]\nstrain_rate_effect = \"yes\"\n{BLOCK}"
    ));
    assert_has(&m, &["line 2", "expected a boolean"]);
}

#[test]
fn cylinders_random_packings_and_area_contacts_are_checked() {
    let cyl = |size: &str, extra: &str| {
        format!("[[bodies]]\nshape = \"cylinder\"\nsize = {size}\nparticles = 200\nposition = [0.0, 0.0, 1.0]\n{extra}")
    };
    let m = error_of(&cyl("[0.15, 0.2, 0.3]", ""));
    assert_has(&m, &["bodies[0].size", "circular", "0.15", "0.2"]);
    let m = error_of(&cyl("[0.15, 0.15, -0.3]", ""));
    assert_has(&m, &["bodies[0].size (L)", "positive"]);
    let m = error_of("[[bodies]]\nshape = \"cylinder\"\nposition = [0.0, 0.0, 1.0]\n");
    assert_has(&m, &["bodies[0].size", "[D, D, L]"]);
    let m = error_of(&cyl("[0.15, 0.15, 0.3]", "type = \"5t\"\n"));
    assert_has(&m, &["bodies[0].shape", "only a size"]);
    // A good cylinder builds, in both fills.
    for fill in ["fcc", "random"] {
        let text = format!(
            "[resolution]\npacking = \"{fill}\"\n{}",
            cyl("[0.15, 0.15, 0.3]", "")
        );
        let s = scene::parse(&text, "good.toml").unwrap();
        let b = breakwater::setup::build(&s, "good.toml").unwrap();
        assert!(
            b.bodies[0].particles > 150,
            "{fill}: {}",
            b.bodies[0].particles
        );
    }
    let m = error_of(&format!("[resolution]\nsize_ratio = 5.0\n{BLOCK}"));
    assert_has(&m, &["resolution.size_ratio", "[1, 4]", "5"]);
    let m = error_of(&format!(
        "[materials.concrete]\ncontact_reference_diameter = 0.0\n{BLOCK}"
    ));
    assert_has(
        &m,
        &["materials.concrete.contact_reference_diameter", "positive"],
    );
    let m = error_of(&format!(
        "[materials.concrete]\nweibull_modulus = -3.0\n{BLOCK}"
    ));
    assert_has(&m, &["materials.concrete.weibull_modulus", "at least 1"]);
}

/// `[cosim]` keeps the registered partner models' keys (`cosim::PARTNERS`) and refuses any
/// other; a partner's table is read by its model from the text, so a wrong key in it is
/// reported at its line; partner names are unique.
#[test]
fn cosim_partner_tables_are_checked_by_their_models() {
    let cosim = |rest: &str| {
        format!(
            "[time]\nend = 0.02\noutput_interval = 0.01\n{BLOCK}\n[cosim]\nwindow = 0.01\n{rest}"
        )
    };
    let m = error_of(&cosim("fluent = { case = \"x\" }\n"));
    assert_has(
        &m,
        &[
            "cosim: unknown field `fluent`",
            "`window`",
            "`goda`",
            "`openfoam`",
            "`fmu`",
        ],
    );
    // Line 17 of the scene (3 of [time], 7 of the block and a blank, 2 of [cosim], 4 before
    // it in [cosim.openfoam]): slice_widht.
    let m = error_of(&cosim(
        "[cosim.openfoam]\ncase = \"c\"\npatch = \"p\"\nstill_water_level = 15.0\nslice_widht = 20.0\n",
    ));
    assert_has(
        &m,
        &["line 17", "unknown field `slice_widht`", "slice_width"],
    );
    let m = error_of(&cosim(
        "[cosim.openfoam]\ncase = \"c\"\npatch = \"p\"\nstill_water_level = 15.0\nslice_width = -2.0\n",
    ));
    assert_has(
        &m,
        &["cosim.openfoam.slice_width", "must be a positive number"],
    );
    let m = error_of(&cosim("[[cosim.fmu]]\nname = \"dem\"\nfile = \"x.fmu\"\n"));
    assert_has(&m, &["cosim: two partners are named \"dem\""]);
    // The built-in Goda partner needs the scene's [wave].
    let m = error_of(&cosim("goda = \"wave\"\n"));
    assert_has(&m, &["cosim.goda", "needs the scene's [wave] table"]);
}

/// A scene with partner tables is written back (`scene::to_toml`) with them, and reads back
/// to the same tables.
#[test]
fn cosim_partner_tables_are_written_back() {
    let text = format!(
        "[time]\nend = 0.02\noutput_interval = 0.01\n{BLOCK}\n[cosim]\nwindow = 0.01\n\
         [cosim.openfoam]\ncase = \"c\"\npatch = \"p\"\nstill_water_level = 15.0\nslice_width = 20.0\n\
         [[cosim.fmu]]\nname = \"caisson\"\nfile = \"x.fmu\"\nparameters = {{ mass = 2e6 }}\n\
         [[cosim.connect]]\nfrom = \"dem.wall_force\"\nto = \"caisson.force\"\n"
    );
    let s = scene::parse(&text, "good.toml").unwrap();
    let back = scene::to_toml(&s).unwrap();
    let again = scene::parse(&back, "again.toml").unwrap();
    let (a, b) = (s.cosim.unwrap(), again.cosim.unwrap());
    assert_eq!(a.partners, b.partners, "{back}");
    assert_eq!(
        a.partners.keys().collect::<Vec<_>>(),
        ["fmu", "openfoam"],
        "{back}"
    );
}
