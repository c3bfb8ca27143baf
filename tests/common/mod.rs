//! Helpers shared by the integration tests: models built directly, without a scene file.
#![allow(dead_code)]

use breakwater::engine::{BondMode, DtControl, Effects, Model, ParticleInit, Wall};
use breakwater::physics::concrete::Material;
use breakwater::physics::contact::ContactLaw;

/// A model with the given particles and no bonds or walls.
pub fn model(
    particles: Vec<ParticleInit>,
    law: ContactLaw<f64>,
    effects: Effects,
    dt: DtControl,
) -> Model {
    Model {
        particles,
        bonds: vec![],
        bond_classes: vec![],
        clumps: vec![],
        contact_laws: vec![law],
        walls: vec![],
        gravity: [0.0, 0.0, -9.81],
        effects,
        dt,
        skin_factor: 0.25,
        check_fixed_dt: true,
    }
}

/// A free particle.
pub fn particle(x: [f64; 3], v: [f64; 3], radius: f64, mass: f64) -> ParticleInit {
    ParticleInit {
        x,
        v,
        w: [0.0; 3],
        radius,
        mass,
        body: 0,
        material: 0,
        fixed: false,
    }
}

/// Two particles joined by one bond of the default concrete, particle 0 held fixed and particle 1
/// kinematic with velocity `v1` (displacement-controlled loading), bond dash-pots off.
pub fn bond_pair(v1: [f64; 3], tan_phi: f64) -> (Model, Material) {
    bond_pair_of(
        v1,
        Material {
            tan_phi: Some(tan_phi),
            tension_softening: breakwater::physics::concrete::TensionSoftening::Popovics,
            ..Material::default()
        },
    )
}

/// Two bonded particles of `mat` (its bond dash-pots off), 0.4 m apart, both kinematic:
/// particle 1 moves at `v1`.
pub fn bond_pair_of(v1: [f64; 3], mat: Material) -> (Model, Material) {
    let mat = Material {
        bond_damping_ratio: 0.0,
        ..mat
    };
    let d = 0.4;
    let m = 100.0;
    let mut p0 = particle([0.0; 3], [0.0; 3], 0.5 * d, m);
    p0.fixed = true;
    let mut p1 = particle([d, 0.0, 0.0], v1, 0.5 * d, m);
    p1.fixed = true;
    p1.body = 0;
    let mut mdl = model(
        vec![p0, p1],
        mat.contact_law(),
        Effects {
            gravity: false,
            contacts: false,
            bonds: BondMode::Fracture,
        },
        DtControl::Fixed(1e-6),
    );
    mdl.bonds = vec![(0, 1, 0)];
    mdl.bond_classes = vec![mat.bond_params(d, d, m)];
    (mdl, mat)
}

/// A floor plane at z = 0 of the particles' own material (the default wall).
pub fn floor() -> Wall<f64> {
    Wall {
        point: [0.0; 3],
        normal: [0.0, 0.0, 1.0],
        kind: breakwater::engine::model::WallKind::SameMaterial,
    }
}

/// Builds a scene from TOML text (panics on error).
pub fn scene(text: &str) -> (breakwater::scene::Scene, breakwater::setup::Built) {
    let s = breakwater::scene::parse(text, "test.toml").unwrap_or_else(|e| panic!("{e}"));
    let b = breakwater::setup::build(&s, "test.toml").unwrap_or_else(|e| panic!("{e}"));
    (s, b)
}

/// Height of the lowest particle surface above z = 0 in a built scene.
pub fn lowest_surface(b: &breakwater::setup::Built) -> f64 {
    b.model
        .particles
        .iter()
        .map(|p| p.x[2] - p.radius)
        .fold(f64::INFINITY, f64::min)
}

/// Builds `template` (with `{z}` for the body's centre height) so that its lowest particle
/// surface is `gap` above the floor z = 0.
pub fn scene_above_floor(
    template: &str,
    gap: f64,
) -> (breakwater::scene::Scene, breakwater::setup::Built) {
    let probe = 10.0;
    let (_, b) = scene(&template.replace("{z}", &probe.to_string()));
    let z = probe - (lowest_surface(&b) - gap);
    scene(&template.replace("{z}", &format!("{z:.9}")))
}

/// An 80t tetrapod falling at `speed` onto the floor z = 0, with `{z}` for its centre height
/// (for `scene_above_floor`) and extra body keys (an orientation).
pub fn drop_80t_template(bonds: &str, speed: f64, body_extra: &str) -> String {
    format!(
        "[effects]\nbonds = \"{bonds}\"\n[[bodies]]\nshape = \"tetrapod\"\ntype = \"80t\"\nposition = [0.0, 0.0, {{z}}]\nvelocity = [0.0, 0.0, -{speed}]\n{body_extra}\n[[planes]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n"
    )
}

/// Whether a Vulkan adapter (with f64 if asked) is there; without one the GPU tests print why
/// and pass, unless BREAKWATER_REQUIRE_GPU=1 (set by .ci/run), where they fail.
pub fn gpu_available(f64_needed: bool) -> bool {
    match breakwater::engine::gpu::GpuContext::open(f64_needed) {
        Ok(_) => true,
        Err(e) => {
            if std::env::var("BREAKWATER_REQUIRE_GPU").as_deref() == Ok("1") {
                panic!("GPU required but not available: {e}");
            }
            eprintln!("skipping GPU test: {e}");
            false
        }
    }
}

/// Every variable of a NetCDF file as raw bytes, by name (to compare two runs' files bit for
/// bit, whatever their attributes).
pub fn read_all(path: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let f = netcdf::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut out: Vec<(String, Vec<u8>)> = f
        .variables()
        .map(|v| {
            let data = v
                .get_raw_values(..)
                .unwrap_or_else(|e| panic!("{}: {}: {e}", path.display(), v.name()));
            (v.name(), data)
        })
        .collect();
    out.sort();
    out
}

/// The energy books of a run's `summary.json`: the external work done from start to end and
/// the dissipated remainder (that work less the growth of kinetic, gravity and elastic
/// energy), both in J.
pub fn work_and_dissipated(summary: &serde_json::Value) -> (f64, f64) {
    let total = |e: &serde_json::Value| {
        ["kinetic", "gravity", "bond_elastic", "contact_elastic"]
            .iter()
            .map(|k| e[k].as_f64().unwrap())
            .sum::<f64>()
    };
    let (e0, e1) = (&summary["energy_start"], &summary["energy_end"]);
    let work = e1["external_work"].as_f64().unwrap() - e0["external_work"].as_f64().unwrap();
    (work, work - (total(e1) - total(e0)))
}
