//! Setup: a [`Scene`] (the file's data) turned into the engine's [`Model`] through the geometry:
//! bodies filled with particle lattices, bonds and their classes, materials' contact laws,
//! walls, supports and reinforcement, with a report per body. Both backends consume the model.

use crate::engine::{
    ClumpInit, DtControl, Effects, Engine, EngineError, Model, ParticleInit, Wall,
};
use crate::geometry::cylinder::cylinder;
use crate::geometry::lattice::pairs_within;
use crate::geometry::packing::{Fill, RandomSpec, SplitMix64};
use crate::geometry::plate::{plate_with, rebar_bonds, rebar_layers, support_mask, Edges};
use crate::geometry::tetrapod::TetrapodDims;
use crate::geometry::BodyGeometry;
use crate::physics::concrete::{weibull_strength_factor, Material};
use crate::real::{mat_vec, rotation_matrix};
use crate::scene::*;

pub mod estimate;

/// What `build` reports per body.
#[derive(Clone, Debug, serde::Serialize)]
pub struct BodyReport {
    /// Name.
    pub name: String,
    /// Shape and type.
    pub kind: String,
    /// Particles.
    pub particles: usize,
    /// Bonds.
    pub bonds: usize,
    /// Particle diameter \[m\].
    pub diameter: f64,
    /// Geometric volume [m^3].
    pub volume: f64,
    /// Mass of the particles \[kg\] (density times geometric volume).
    pub mass: f64,
    /// Nominal mass of the type \[kg\], if any.
    pub nominal_mass: Option<f64>,
    /// Index range of its particles.
    pub first_particle: usize,
    /// Particles held fixed by the body's supports.
    pub supported_particles: usize,
    /// Reinforcement bonds (linear elastic, never failing).
    pub rebar_bonds: usize,
    /// The force that cracks one of a tetrapod's legs \[N\] (when it is rigid until loaded).
    pub crack_force: Option<f64>,
    /// The load at which it turns deformable \[N\] (`deform_at` times the crack force).
    pub release_force: Option<f64>,
}

/// A validated tetrapod body's dimensions.
fn tetrapod_dims(b: &crate::scene::BodySpec) -> TetrapodDims {
    match (&b.block_type, &b.dimensions_mm) {
        (Some(ty), _) => TetrapodDims::of_type(ty).expect("validated"),
        (None, Some(dims)) => TetrapodDims::from_mm(*dims),
        _ => unreachable!("validated"),
    }
}

/// A built scene: the model and the per-body report.
pub struct Built {
    /// The engine model.
    pub model: Model,
    /// Per-body report.
    pub bodies: Vec<BodyReport>,
    /// The scene's load models, built (the run asks them for the engine's loads at the
    /// current positions at its start and at every record).
    pub loads: Vec<Box<dyn crate::loads::model::ActiveLoad>>,
    /// A breakwater's slice width over its caisson wall plate's width (the plate stops a gap
    /// short of each side wall so that it never touches them; the caisson's face there is
    /// the slice's, and the wall takes the pressure over the slice's width). 1 without a
    /// breakwater.
    pub caisson_face_scale: f64,
}

impl Built {
    /// What a load model is built against: the particles' radii, fixity and bodies.
    pub fn load_context(&self) -> crate::loads::model::LoadContext {
        let p = &self.model.particles;
        // Volume per mass of each body: its geometric volume over its mass (see `BodyReport`);
        // a body without a geometric volume counts its spheres'.
        let per_mass: Vec<Option<f64>> = self
            .bodies
            .iter()
            .map(|b| (b.volume > 0.0 && b.mass > 0.0).then(|| b.volume / b.mass))
            .collect();
        crate::loads::model::LoadContext {
            radius: p.iter().map(|p| p.radius).collect(),
            volume: p
                .iter()
                .map(|p| match per_mass[p.body as usize] {
                    Some(v) => p.mass * v,
                    None => 4.0 / 3.0 * std::f64::consts::PI * p.radius.powi(3),
                })
                .collect(),
            fixed: p.iter().map(|p| p.fixed).collect(),
            body: p.iter().map(|p| p.body as usize).collect(),
            body_names: self.bodies.iter().map(|b| b.name.clone()).collect(),
            caisson_wall: self
                .bodies
                .iter()
                .any(|b| b.name == crate::scene::breakwater::WALL)
                .then(|| crate::scene::breakwater::WALL.to_string()),
            caisson_face_scale: self.caisson_face_scale,
            gravity: if self.model.effects.gravity {
                self.model.gravity
            } else {
                [0.0; 3]
            },
        }
    }
}

/// Builds the engine model of a validated scene.
pub fn build(s: &Scene, file: &str) -> Result<Built, SceneError> {
    estimate::check_memory(s, file, estimate::available_memory())?;
    // The breakwater's packed state, its own input file.
    let packed = match &s.packed_file {
        Some(path) => Some(crate::scene::read_packed(path, s.seed, file)?),
        None => None,
    };
    // Materials: index 0 is "concrete" (defaults unless redefined), then the others by name.
    let mut names = vec!["concrete".to_string()];
    let mut mats = vec![s.materials.get("concrete").cloned().unwrap_or_default()];
    for (n, m) in &s.materials {
        if n != "concrete" {
            names.push(n.clone());
            mats.push(m.clone());
        }
    }
    let mut particles = Vec::new();
    let mut bonds = Vec::new();
    let mut classes = Vec::new();
    let mut reports = Vec::new();
    let mut clumps = Vec::new();
    // Bodies of the same shape and resolution share one lattice fill (a breakwater has many
    // identical blocks).
    let mut fills: Vec<(String, BodyGeometry)> = Vec::new();
    // The first bond class (and the rebar class) of each (fill, material) built so far.
    let mut class_cache: Vec<((String, usize), (u32, u32))> = Vec::new();
    for (k, b) in s.bodies.iter().enumerate() {
        let mat_idx = names
            .iter()
            .position(|n| *n == b.material)
            .expect("validated");
        let mat: &Material = &mats[mat_idx];
        let target = b.particles.unwrap_or(s.resolution.particles_per_block);
        let d = b.diameter.or(s.resolution.diameter);
        let fill = match s.resolution.packing {
            PackingKind::Fcc => Fill::Fcc,
            PackingKind::Random => Fill::Random(RandomSpec {
                size_ratio: s.resolution.size_ratio,
                seed: s.seed,
                interaction_range: mat.bond_interaction_range.unwrap_or(1.0),
            }),
        };
        let key = format!(
            "{:?} {:?} {:?} {:?} {d:?} {target} {} {fill:?}",
            b.shape, b.block_type, b.dimensions_mm, b.size, b.lattice_angle_deg
        );
        let cached = fills
            .iter()
            .find(|(k, _)| *k == key)
            .map(|(_, g)| g.clone());
        let (geom, kind, nominal): (BodyGeometry, String, Option<f64>) = match b.shape {
            Shape::Tetrapod => {
                let t = tetrapod_dims(b);
                let kind = format!(
                    "tetrapod {}",
                    b.block_type.clone().unwrap_or_else(|| "custom".into())
                );
                (
                    cached.unwrap_or_else(|| t.geometry_with(d, target, fill)),
                    kind,
                    t.nominal_mass,
                )
            }
            Shape::Cylinder => {
                let size = b.size.expect("validated");
                let g = cached
                    .clone()
                    .unwrap_or_else(|| cylinder(size[0], size[2], d, target, fill));
                (
                    g,
                    format!("cylinder D {} m, L {} m", size[0], size[2]),
                    None,
                )
            }
            Shape::Plate => {
                let size = b.size.expect("validated");
                let g = cached
                    .clone()
                    .unwrap_or_else(|| plate_with(size, d, target, b.lattice_angle_deg, fill));
                (
                    g,
                    format!("plate {}x{}x{} m", size[0], size[1], size[2]),
                    None,
                )
            }
        };
        if !fills.iter().any(|(k, _)| *k == key) {
            fills.push((key.clone(), geom.clone()));
        }
        let n = geom.positions.len();
        if n == 0 {
            return Err(SceneError::new(
                file,
                format!("bodies[{k}].diameter"),
                format!("the particle diameter {:.4} m is too large for the body: no lattice point falls inside", geom.diameter),
            ));
        }
        let mass_total = mat.density * geom.shape_volume;
        // Each particle's share of the mass follows its volume (all equal in the lattice).
        let r3: f64 = geom.radii.iter().map(|r| r * r * r).sum();
        let masses: Vec<f64> = geom
            .radii
            .iter()
            .map(|r| mass_total * r * r * r / r3)
            .collect();
        let supported = match (&b.supports, b.size) {
            (Some(sp), Some(size)) => {
                let edges = Edges {
                    x: sp.edges != SupportedEdges::Y,
                    y: sp.edges != SupportedEdges::X,
                };
                support_mask(&geom, size, edges, sp.width)
            }
            _ => vec![false; n],
        };
        let rebar = match (&b.rebar, b.size) {
            (Some(r), Some(size)) => {
                rebar_bonds(&geom, r.spacing, &rebar_layers(&geom, size[2], r.cover))
            }
            _ => vec![false; geom.bonds.len()],
        };
        let rot = rotation_matrix(b.axis, b.angle_deg.to_radians());
        let first = particles.len();
        let mut origin = b.position;
        if let Some(z) = b.lowest_surface {
            if !z.is_finite() {
                return Err(SceneError::new(
                    file,
                    format!("bodies[{k}].lowest_surface"),
                    format!("must be a finite height in metres, got {z}"),
                ));
            }
            let low = geom
                .positions
                .iter()
                .zip(&geom.radii)
                .map(|(q, r)| mat_vec(&rot, *q)[2] - r)
                .fold(f64::INFINITY, f64::min);
            origin[2] = z - low;
        }
        // A packed state moves the placed block onto its settled pose.
        let name = b.name.clone().unwrap_or_else(|| format!("body{k}"));
        let pose = packed
            .as_ref()
            .and_then(|p| p.blocks.iter().find(|q| q.name == name));
        for (k_p, (q, &held)) in geom.positions.iter().zip(&supported).enumerate() {
            let r = mat_vec(&rot, *q);
            let mut x = [origin[0] + r[0], origin[1] + r[1], origin[2] + r[2]];
            if let Some(p) = pose {
                let y = mat_vec(&p.rotation, x);
                x = [0, 1, 2].map(|c| y[c] + p.translation[c]);
            }
            let w = b.angular_velocity;
            // Rigid-body velocity field v + w x r.
            let v = [
                b.velocity[0] + w[1] * r[2] - w[2] * r[1],
                b.velocity[1] + w[2] * r[0] - w[0] * r[2],
                b.velocity[2] + w[0] * r[1] - w[1] * r[0],
            ];
            particles.push(ParticleInit {
                x,
                v,
                w,
                radius: geom.radii[k_p],
                mass: masses[k_p],
                body: k as u32,
                material: mat_idx as u32,
                fixed: b.fixed || held,
            });
        }
        // Bond classes: one (and one for rebar) per lattice body; one per bond in a random
        // packing, shared by the identical bodies of one fill and material (unless the
        // strengths scatter per body).
        let scatter = mat.weibull_modulus.filter(|_| geom.bond_areas.is_some());
        let share_key = (key.clone(), mat_idx);
        let shared = if scatter.is_none() {
            class_cache
                .iter()
                .find(|(k, _)| *k == share_key)
                .map(|(_, c)| *c)
        } else {
            None
        };
        let (class, rebar_class) = match shared {
            Some(c) => c,
            None => {
                let class = classes.len() as u32;
                match &geom.bond_areas {
                    None => {
                        let params = mat.bond_params(geom.diameter, geom.diameter, masses[0]);
                        classes.push(params);
                        if rebar.iter().any(|r| *r) {
                            classes.push(crate::physics::bond::BondParams {
                                fracture: false,
                                ..params
                            });
                        }
                    }
                    Some(areas) => {
                        let mut rng = SplitMix64::new(s.seed ^ (0xB0D5 + k as u64));
                        for (&(i, j), &a) in geom.bonds.iter().zip(areas) {
                            let (i, j) = (i as usize, j as usize);
                            let (xi, xj) = (geom.positions[i], geom.positions[j]);
                            let l0 = (0..3).map(|c| (xi[c] - xj[c]).powi(2)).sum::<f64>().sqrt();
                            let w =
                                scatter.map_or(1.0, |m| weibull_strength_factor(rng.uniform(), m));
                            classes.push(mat.random_bond_params(
                                l0,
                                a,
                                2.0 * geom.radii[i],
                                2.0 * geom.radii[j],
                                masses[i],
                                masses[j],
                                w,
                            ));
                        }
                    }
                }
                let c = (class, class + 1);
                class_cache.push((share_key, c));
                c
            }
        };
        // The force that cracks a leg, for a block that is rigid until loaded.
        let crack_force = match (b.shape, b.deform_at) {
            (Shape::Tetrapod, Some(_)) => {
                Some(tetrapod_dims(b).leg_crack_force(mat.tensile_strength()))
            }
            _ => None,
        };
        let release_force = b.deform_at.zip(crack_force).map(|(f, p)| f * p);
        if b.rigid || release_force.is_some() {
            clumps.push(ClumpInit {
                first: first as u32,
                count: n as u32,
                release_force,
            });
        }
        if !b.rigid && s.effects.bonds != crate::engine::BondMode::None {
            for (kb, (&(i, j), &bar)) in geom.bonds.iter().zip(&rebar).enumerate() {
                let c = if geom.bond_areas.is_some() {
                    class + kb as u32
                } else if bar {
                    rebar_class
                } else {
                    class
                };
                bonds.push((first as u32 + i, first as u32 + j, c));
            }
        }
        reports.push(BodyReport {
            name: b.name.clone().unwrap_or_else(|| format!("body{k}")),
            kind,
            particles: n,
            bonds: if b.rigid { 0 } else { geom.bonds.len() },
            diameter: geom.diameter,
            volume: geom.shape_volume,
            mass: mass_total,
            nominal_mass: nominal,
            first_particle: first,
            supported_particles: supported.iter().filter(|h| **h).count(),
            rebar_bonds: rebar.iter().filter(|r| **r).count(),
            crack_force,
            release_force,
        });
    }
    let walls: Vec<Wall<f64>> = s
        .planes
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let l = p.normal.iter().map(|c| c * c).sum::<f64>().sqrt();
            Ok(Wall {
                point: p.point,
                normal: [p.normal[0] / l, p.normal[1] / l, p.normal[2] / l],
                kind: crate::scene::plane_kind(file, k, p)?,
            })
        })
        .collect::<Result<_, SceneError>>()?;
    // A breakwater's caisson body touches its wall's back surface (the wall's lattice reaches
    // up to a radius beyond the nominal thickness).
    let mut walls = walls;
    if s.breakwater.is_some() {
        let back = particles
            .iter()
            .filter(|p| reports[p.body as usize].name == crate::scene::breakwater::WALL)
            .map(|p| p.x[0] + p.radius)
            .fold(f64::NEG_INFINITY, f64::max);
        for (w, p) in walls.iter_mut().zip(&s.planes) {
            if p.name.as_deref() == Some(crate::scene::breakwater::CAISSON_BODY) && back.is_finite()
            {
                // A nanometre behind the last surface: touching, without a round-off overlap.
                w.point[0] = back + 1e-9;
            }
        }
    }
    check_overlaps(s, file, packed.is_some(), &particles, &walls, &reports)?;
    let model = Model {
        particles,
        bonds,
        bond_classes: classes,
        clumps,
        contact_laws: mats.iter().map(|m| m.contact_law()).collect(),
        walls,
        gravity: [0.0, 0.0, -s.effects.g],
        effects: Effects {
            gravity: s.effects.gravity,
            contacts: s.effects.contacts,
            bonds: s.effects.bonds,
        },
        dt: match s.time.fixed_dt {
            Some(dt) => DtControl::Fixed(dt),
            None => DtControl::Adaptive {
                elastic_safety: s.time.elastic_safety,
                tensile_fraction: s.time.tensile_fraction,
                contact_fraction: s.time.contact_fraction,
                dt_max: s.time.dt_max,
            },
        },
        skin_factor: s.resolution.skin,
        check_fixed_dt: s.time.check_fixed_dt,
    };
    // A fixed time step must be stable: the engine checks it against every law that limits
    // it (the same check on both backends: they share the prepared model).
    if s.time.fixed_dt.is_some() && s.time.check_fixed_dt {
        if let Err(EngineError::FixedDtUnstable { dt, limit, law }) = Engine::<f64>::new(&model) {
            return Err(SceneError::new(
                file,
                "time.fixed_dt",
                format!("{dt:.3e} s is above {law} = {limit:.3e} s of this scene; use a smaller step or leave it out for the adaptive step"),
            ));
        }
    }
    let caisson_face_scale = s
        .breakwater
        .as_ref()
        .map_or(1.0, |bw| bw.width / (bw.width - 2.0 * bw.gap));
    let mut built = Built {
        model,
        bodies: reports,
        loads: Vec::new(),
        caisson_face_scale,
    };
    let ctx = built.load_context();
    for t in &s.loads {
        let table = t.model.table();
        let load = t.model.build(&t.value, &ctx).map_err(|(k, m)| {
            let key = if k.is_empty() {
                table.to_string()
            } else {
                format!("{table}.{k}")
            };
            SceneError::new(file, key, m)
        })?;
        built.loads.push(load);
    }
    Ok(built)
}

fn body_name(reports: &[BodyReport], k: usize) -> String {
    format!("bodies[{k}] (\"{}\")", reports[k].name)
}

/// The overlap a packed state may start with, as a fraction of the sum of radii (a settled
/// 80t block's contacts overlap by about 0.1 %; against a plane, of twice the radius: the dry
/// packing of seed 5 of the fifteen-block default wedged a block 1.4 % of its radius into a
/// side wall; `tests/breakwater_pack.rs` holds 1.4 % accepted and 2.5 % refused).
pub const PACKED_OVERLAP: f64 = 0.01;

fn check_overlaps(
    s: &Scene,
    file: &str,
    packed: bool,
    particles: &[ParticleInit],
    walls: &[Wall<f64>],
    reports: &[BodyReport],
) -> Result<(), SceneError> {
    // Settled blocks touch: a packed state may start with the small overlaps of its contacts.
    let allowance = if packed { PACKED_OVERLAP } else { 0.0 };
    let pos: Vec<[f64; 3]> = particles.iter().map(|p| p.x).collect();
    let r_max = particles.iter().map(|p| p.radius).fold(0.0, f64::max);
    for (i, j) in pairs_within(&pos, 2.0 * r_max) {
        let (a, b) = (&particles[i as usize], &particles[j as usize]);
        if a.body == b.body {
            continue;
        }
        let d2: f64 = (0..3).map(|k| (a.x[k] - b.x[k]).powi(2)).sum();
        if d2.sqrt() < (1.0 - allowance) * (a.radius + b.radius) {
            let (ka, kb) = (a.body as usize, b.body as usize);
            return Err(SceneError::new(
                file,
                format!("bodies[{kb}].position"),
                format!(
                    "{} overlaps {} at start (particles {:.3?} and {:.3?} are closer than their radii); bodies must start apart",
                    body_name(reports, kb),
                    body_name(reports, ka),
                    b.x,
                    a.x
                ),
            ));
        }
    }
    for (wk, w) in walls.iter().enumerate() {
        for p in particles {
            let gap: f64 = (0..3).map(|k| (p.x[k] - w.point[k]) * w.normal[k]).sum();
            // Against a plane, the allowance of the particle and its mirror image (a pair of
            // equal spheres): the same overlap a settled contact may have between blocks.
            if gap < (1.0 - 2.0 * allowance) * p.radius {
                let kb = p.body as usize;
                let name = s.planes[wk]
                    .name
                    .clone()
                    .unwrap_or_else(|| format!("planes[{wk}]"));
                return Err(SceneError::new(
                    file,
                    format!("bodies[{kb}].position"),
                    format!(
                        "{} penetrates plane \"{name}\" at start (a particle centre {gap:.4} m from it, radius {:.4} m); move the body to the normal's side",
                        body_name(reports, kb),
                        p.radius
                    ),
                ));
            }
        }
    }
    Ok(())
}
