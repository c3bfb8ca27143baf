//! Value checks with errors that name the file, the key and what is allowed.

use super::bodies::*;
use super::types::*;
use super::SceneError;
use crate::geometry::tetrapod::{TetrapodDims, TYPES};
use crate::physics::concrete::Material;

fn positive(file: &str, key: &str, v: f64) -> Result<(), SceneError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(SceneError::new(
            file,
            key,
            format!("must be a positive finite number, got {v}"),
        ))
    }
}

fn non_negative(file: &str, key: &str, v: f64) -> Result<(), SceneError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(SceneError::new(
            file,
            key,
            format!("must be zero or positive, got {v}"),
        ))
    }
}

fn finite3(file: &str, key: &str, v: [f64; 3]) -> Result<(), SceneError> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(SceneError::new(
            file,
            key,
            format!("must be three finite numbers, got {v:?}"),
        ))
    }
}

fn poisson(file: &str, key: &str, v: f64) -> Result<(), SceneError> {
    if v.is_finite() && v > -1.0 && v < 0.5 {
        Ok(())
    } else {
        Err(SceneError::new(
            file,
            key,
            format!("Poisson's ratio must lie in (-1, 0.5), got {v}"),
        ))
    }
}

/// Checks a material's values.
pub fn validate_material(m: &Material, file: &str, name: &str) -> Result<(), SceneError> {
    let k = |f: &str| format!("materials.{name}.{f}");
    positive(file, &k("density"), m.density)?;
    positive(file, &k("contact_e"), m.contact_e)?;
    poisson(file, &k("contact_nu"), m.contact_nu)?;
    if let Some(d) = m.contact_reference_diameter {
        positive(file, &k("contact_reference_diameter"), d)?;
    }
    non_negative(file, &k("friction"), m.friction)?;
    non_negative(file, &k("damping_ratio"), m.damping_ratio)?;
    positive(file, &k("young"), m.young)?;
    poisson(file, &k("bond_nu"), m.bond_nu)?;
    positive(file, &k("compressive_strength"), m.compressive_strength)?;
    if let Some(ft) = m.tensile_strength {
        positive(file, &k("tensile_strength"), ft)?;
    }
    positive(
        file,
        &k("compressive_peak_strain"),
        m.compressive_peak_strain,
    )?;
    positive(file, &k("tensile_peak_strain"), m.tensile_peak_strain)?;
    if let Some(c) = m.cohesion {
        non_negative(file, &k("cohesion"), c)?;
    }
    if let Some(t) = m.tan_phi {
        non_negative(file, &k("tan_phi"), t)?;
    }
    if m.tensile_strength.is_none() && m.compressive_strength <= 8e6 {
        return Err(SceneError::new(
            file,
            k("tensile_strength"),
            format!(
                "is needed below a compressive_strength of 8 MPa (the default, fib MC2010's 0.30 (f_cm - 8)^(2/3), holds above), got compressive_strength {}",
                m.compressive_strength
            ),
        ));
    }
    if let Some(g) = m.fracture_energy {
        positive(file, &k("fracture_energy"), g)?;
    }
    if let Some(g) = m.bond_fracture_factor {
        positive(file, &k("bond_fracture_factor"), g)?;
    }
    if let Some(w) = m.weibull_modulus {
        if !(w.is_finite() && w >= 1.0) {
            return Err(SceneError::new(
                file,
                k("weibull_modulus"),
                format!("must be a finite number of at least 1 (concrete: about 5 to 20), got {w}"),
            ));
        }
    }
    if !(0.0..=1.0).contains(&m.alpha_y) {
        return Err(SceneError::new(
            file,
            k("alpha_y"),
            format!("must lie in [0, 1], got {}", m.alpha_y),
        ));
    }
    positive(file, &k("gamma_sf"), m.gamma_sf)?;
    if let Some(a) = m.bond_area_factor {
        positive(file, &k("bond_area_factor"), a)?;
    }
    if let Some(s) = m.bond_tensile_factor {
        positive(file, &k("bond_tensile_factor"), s)?;
    }
    if let Some(s) = m.bond_compressive_factor {
        positive(file, &k("bond_compressive_factor"), s)?;
    }
    if let Some(s) = m.bond_cohesion_factor {
        positive(file, &k("bond_cohesion_factor"), s)?;
    }
    if let Some(g) = m.bond_interaction_range {
        if !(g.is_finite() && (1.0..=2.5).contains(&g)) {
            return Err(SceneError::new(
                file,
                k("bond_interaction_range"),
                format!("must lie in [1, 2.5] (sums of the two radii), got {g}"),
            ));
        }
    }
    non_negative(file, &k("bond_damping_ratio"), m.bond_damping_ratio)?;
    if !(m.break_ratio > 0.0 && m.break_ratio < 1.0) {
        return Err(SceneError::new(
            file,
            k("break_ratio"),
            format!("must lie in (0, 1), got {}", m.break_ratio),
        ));
    }
    let (n_c, n_t) = m.popovics_n();
    if n_c.is_none() {
        return Err(SceneError::new(
            file,
            k("compressive_peak_strain"),
            format!(
                "the secant modulus at the compressive peak, compressive_strength / compressive_peak_strain = {:.3e} Pa, must be below young = {:.3e} Pa (Popovics N = E / (E - E_sec) > 1)",
                m.compressive_strength / m.compressive_peak_strain,
                m.young
            ),
        ));
    }
    if n_t.is_none() {
        return Err(SceneError::new(
            file,
            k("tensile_peak_strain"),
            format!(
                "the secant modulus at the tensile peak, tensile_strength / tensile_peak_strain = {:.3e} Pa, must be below young = {:.3e} Pa (Popovics N = E / (E - E_sec) > 1)",
                m.tensile_strength() / m.tensile_peak_strain,
                m.young
            ),
        ));
    }
    Ok(())
}

/// Checks a scene's values (geometry-level checks such as overlaps happen in `build`).
pub fn validate(s: &Scene, file: &str) -> Result<(), SceneError> {
    let t = &s.time;
    positive(file, "time.end", t.end)?;
    if let Some(dt) = t.fixed_dt {
        positive(file, "time.fixed_dt", dt)?;
    } else if !t.check_fixed_dt {
        return Err(SceneError::new(
            file,
            "time.check_fixed_dt",
            "false applies to a fixed step only: give time.fixed_dt too, or leave check_fixed_dt out".to_string(),
        ));
    }
    positive(file, "time.elastic_safety", t.elastic_safety)?;
    if t.elastic_safety > 1.4 {
        return Err(SceneError::new(
            file,
            "time.elastic_safety",
            format!(
                "must be at most 1.4 (leapfrog stability with the Gershgorin bound), got {}",
                t.elastic_safety
            ),
        ));
    }
    positive(file, "time.tensile_fraction", t.tensile_fraction)?;
    positive(file, "time.contact_fraction", t.contact_fraction)?;
    positive(file, "time.dt_max", t.dt_max)?;
    positive(file, "time.output_interval", t.output_interval)?;
    if let Some(f) = t.frame_interval {
        positive(file, "time.frame_interval", f)?;
    }
    positive(file, "effects.g", s.effects.g)?;
    if s.resolution.particles_per_block == 0 {
        return Err(SceneError::new(
            file,
            "resolution.particles_per_block",
            "must be at least 1",
        ));
    }
    if let Some(d) = s.resolution.diameter {
        positive(file, "resolution.diameter", d)?;
    }
    if !(s.resolution.skin > 0.0 && s.resolution.skin < 1.0) {
        return Err(SceneError::new(
            file,
            "resolution.skin",
            format!("must lie in (0, 1), got {}", s.resolution.skin),
        ));
    }
    if !(s.resolution.size_ratio.is_finite() && (1.0..=4.0).contains(&s.resolution.size_ratio)) {
        return Err(SceneError::new(
            file,
            "resolution.size_ratio",
            format!(
                "the largest over the smallest radius of a random packing must lie in [1, 4], got {}",
                s.resolution.size_ratio
            ),
        ));
    }
    for (name, m) in &s.materials {
        validate_material(m, file, name)?;
    }
    // The table's own checks and its partners' are `scene::check_cosim`'s (from the text).
    if let Some(c) = &s.cosim {
        if let Some(w) = &c.dem.wall {
            if !s
                .planes
                .iter()
                .any(|p| p.name.as_deref() == Some(w.as_str()))
            {
                let names: Vec<String> = s
                    .planes
                    .iter()
                    .enumerate()
                    .map(|(k, p)| p.name.clone().unwrap_or_else(|| format!("plane{k}")))
                    .collect();
                return Err(SceneError::new(
                    file,
                    "cosim.dem.wall",
                    format!(
                        "no plane is named \"{w}\"; the planes are {}",
                        if names.is_empty() {
                            "none".to_string()
                        } else {
                            names.join(", ")
                        }
                    ),
                ));
            }
        }
    }
    if s.bodies.is_empty() {
        return Err(SceneError::new(
            file,
            "bodies",
            "the scene has no bodies; add at least one [[bodies]] table",
        ));
    }
    for (k, b) in s.bodies.iter().enumerate() {
        let key = |f: &str| format!("bodies[{k}].{f}");
        match b.shape {
            Shape::Tetrapod => {
                match (&b.block_type, &b.dimensions_mm) {
                    (Some(ty), None) => {
                        if TetrapodDims::of_type(ty).is_none() {
                            return Err(SceneError::new(
                                file,
                                key("type"),
                                format!("unknown block type \"{ty}\"; allowed: {}", TYPES.map(|t| format!("\"{t}\"")).join(", ")),
                            ));
                        }
                    }
                    (None, Some(dims)) => {
                        for (c, v) in ["d", "S", "h", "2r1", "2r2"].iter().zip(dims) {
                            positive(file, &format!("{} ({c})", key("dimensions_mm")), *v)?;
                        }
                        let t = TetrapodDims::from_mm(*dims);
                        if t.leg_length() <= 0.0 || t.r1 > t.r2 {
                            return Err(SceneError::new(
                                file,
                                key("dimensions_mm"),
                                "need h > 0.943 r1 (a positive leg length) and a tip no wider than the leg centre (2r1 <= 2r2)",
                            ));
                        }
                    }
                    _ => {
                        return Err(SceneError::new(
                            file,
                            key("type"),
                            "a tetrapod needs exactly one of `type` (\"0.5t\", \"5t\", \"80t\") or `dimensions_mm`",
                        ))
                    }
                }
                if b.size.is_some() {
                    return Err(SceneError::new(
                        file,
                        key("size"),
                        "only a plate or a cylinder has a size",
                    ));
                }
                if b.rebar.is_some() || b.supports.is_some() {
                    return Err(SceneError::new(
                        file,
                        key(if b.rebar.is_some() {
                            "rebar"
                        } else {
                            "supports"
                        }),
                        "only a plate has rebar or supports",
                    ));
                }
                if b.lattice_angle_deg != 0.0 {
                    return Err(SceneError::new(
                        file,
                        key("lattice_angle_deg"),
                        "only a plate's lattice can be turned",
                    ));
                }
            }
            Shape::Cylinder => {
                let Some(size) = b.size else {
                    return Err(SceneError::new(
                        file,
                        key("size"),
                        "a cylinder needs size = [D, D, L] in m (diameter across x and y, length along z)",
                    ));
                };
                for (c, v) in ["D", "D", "L"].iter().zip(size) {
                    positive(file, &format!("{} ({c})", key("size")), v)?;
                }
                if size[0] != size[1] {
                    return Err(SceneError::new(
                        file,
                        key("size"),
                        format!("a cylinder is circular: size[0] and size[1] are both its diameter, got {} and {}", size[0], size[1]),
                    ));
                }
                if b.block_type.is_some()
                    || b.dimensions_mm.is_some()
                    || b.rebar.is_some()
                    || b.supports.is_some()
                    || b.lattice_angle_deg != 0.0
                {
                    return Err(SceneError::new(
                        file,
                        key("shape"),
                        "a cylinder has only a size: no type, dimensions_mm, rebar, supports or lattice_angle_deg",
                    ));
                }
            }
            Shape::Plate => {
                let Some(size) = b.size else {
                    return Err(SceneError::new(
                        file,
                        key("size"),
                        "a plate needs size = [x, y, z] in m",
                    ));
                };
                for (c, v) in ["x", "y", "z"].iter().zip(size) {
                    positive(file, &format!("{} ({c})", key("size")), v)?;
                }
                if b.block_type.is_some() || b.dimensions_mm.is_some() {
                    return Err(SceneError::new(
                        file,
                        key("type"),
                        "a plate has no block type or dimensions_mm",
                    ));
                }
                let angle = b.lattice_angle_deg;
                if !angle.is_finite() {
                    return Err(SceneError::new(
                        file,
                        key("lattice_angle_deg"),
                        format!("must be a finite angle in degrees, got {angle}"),
                    ));
                }
                if b.rebar.is_some() && s.resolution.packing != PackingKind::Fcc {
                    return Err(SceneError::new(
                        file,
                        "resolution.packing",
                        format!("{} has rebar, which follows the FCC lattice's bond chains: use packing = \"fcc\"", key("rebar")),
                    ));
                }
                if b.rebar.is_some() && angle.rem_euclid(45.0) != 0.0 {
                    return Err(SceneError::new(
                        file,
                        key("lattice_angle_deg"),
                        format!("a plate with rebar needs a lattice angle of 0 or 45 degrees (the bars follow the lattice's bond chains), got {angle}"),
                    ));
                }
                if let Some(r) = &b.rebar {
                    positive(file, &format!("{}.spacing", key("rebar")), r.spacing)?;
                    if let Some(c) = r.cover {
                        let field = format!("{}.cover", key("rebar"));
                        positive(file, &field, c)?;
                        if c >= 0.5 * size[2] {
                            return Err(SceneError::new(
                                file,
                                field,
                                format!(
                                    "the cover {c} m must be less than half the plate's thickness ({} m)",
                                    0.5 * size[2]
                                ),
                            ));
                        }
                    }
                    if b.rigid {
                        return Err(SceneError::new(
                            file,
                            key("rebar"),
                            "a rigid (clump) plate has no bonds to reinforce",
                        ));
                    }
                }
                if let Some(sp) = &b.supports {
                    let w = format!("{}.width", key("supports"));
                    positive(file, &w, sp.width)?;
                    let half = match sp.edges {
                        SupportedEdges::X => size[0],
                        SupportedEdges::Y => size[1],
                        SupportedEdges::Xy => size[0].min(size[1]),
                    } / 2.0;
                    if sp.width >= half {
                        return Err(SceneError::new(
                            file,
                            w,
                            format!("{} m would support the whole plate; allowed: below half the span, {half} m", sp.width),
                        ));
                    }
                    if b.fixed || b.rigid {
                        return Err(SceneError::new(
                            file,
                            key("supports"),
                            "a fixed or rigid plate cannot have supports",
                        ));
                    }
                }
            }
        }
        finite3(file, &key("position"), b.position)?;
        finite3(file, &key("velocity"), b.velocity)?;
        finite3(file, &key("angular_velocity"), b.angular_velocity)?;
        if let Some(z) = b.lowest_surface {
            if !z.is_finite() {
                return Err(SceneError::new(
                    file,
                    key("lowest_surface"),
                    format!("must be a finite height in metres, got {z}"),
                ));
            }
        }
        finite3(file, &key("axis"), b.axis)?;
        if !b.angle_deg.is_finite() {
            return Err(SceneError::new(file, key("angle_deg"), "must be finite"));
        }
        if b.angle_deg != 0.0 {
            direction(
                file,
                &key("axis"),
                b.axis,
                "a rotation needs a non-zero axis",
            )?;
        }
        if b.material != "concrete" && !s.materials.contains_key(&b.material) {
            let known: Vec<String> = std::iter::once("concrete".to_string())
                .chain(s.materials.keys().cloned())
                .collect();
            return Err(SceneError::new(
                file,
                key("material"),
                format!(
                    "unknown material \"{}\"; defined: {}",
                    b.material,
                    known.join(", ")
                ),
            ));
        }
        if let Some(d) = b.diameter {
            positive(file, &key("diameter"), d)?;
        }
        if let Some(f) = b.deform_at {
            if !(f.is_finite() && f > 0.0 && f <= 10.0) {
                return Err(SceneError::new(
                    file,
                    key("deform_at"),
                    format!("must be a fraction of the leg's cracking force in (0, 10], got {f}"),
                ));
            }
            let why = if b.shape != Shape::Tetrapod {
                Some("only a tetrapod can be rigid until loaded (its legs give the cracking force)")
            } else if b.rigid || b.fixed {
                Some("a rigid-until-loaded block is neither rigid throughout nor fixed")
            } else if s.effects.bonds == crate::engine::BondMode::None {
                Some("a block turns into bonded concrete when loaded: effects.bonds is \"none\"")
            } else {
                None
            };
            if let Some(why) = why {
                return Err(SceneError::new(file, key("deform_at"), why));
            }
        }
        if b.rigid && b.fixed {
            return Err(SceneError::new(
                file,
                key("rigid"),
                "a body is either fixed (kinematic) or rigid (a free clump), not both",
            ));
        }
        if b.particles == Some(0) {
            return Err(SceneError::new(
                file,
                key("particles"),
                "must be at least 1",
            ));
        }
    }
    for (k, p) in s.planes.iter().enumerate() {
        finite3(file, &format!("planes[{k}].point"), p.point)?;
        finite3(file, &format!("planes[{k}].normal"), p.normal)?;
        direction(
            file,
            &format!("planes[{k}].normal"),
            p.normal,
            "must be a non-zero vector",
        )?;
        plane_kind(file, k, p)?;
    }
    Ok(())
}

/// The wall kind a plane's `contact`, `young` and `poisson` keys give, or the error naming the
/// key.
pub fn plane_kind(
    file: &str,
    k: usize,
    p: &super::PlaneSpec,
) -> Result<crate::engine::model::WallKind, SceneError> {
    use crate::engine::model::WallKind;
    let only_elastic = |key: &str| {
        SceneError::new(
            file,
            format!("planes[{k}].{key}"),
            "is only used with contact = \"elastic\"",
        )
    };
    match p.contact.as_str() {
        "rigid" | "same_material" => {
            if p.young.is_some() {
                return Err(only_elastic("young"));
            }
            if p.poisson.is_some() {
                return Err(only_elastic("poisson"));
            }
            Ok(if p.contact == "rigid" {
                WallKind::Rigid
            } else {
                WallKind::SameMaterial
            })
        }
        "elastic" => {
            let young = p.young.ok_or_else(|| {
                SceneError::new(
                    file,
                    format!("planes[{k}].young"),
                    "an elastic plane needs its Young's modulus in Pa",
                )
            })?;
            let poisson = p.poisson.ok_or_else(|| {
                SceneError::new(
                    file,
                    format!("planes[{k}].poisson"),
                    "an elastic plane needs its Poisson ratio",
                )
            })?;
            if !(young.is_finite() && young > 0.0) {
                return Err(SceneError::new(
                    file,
                    format!("planes[{k}].young"),
                    format!("must be a positive modulus in Pa, got {young}"),
                ));
            }
            if !(-1.0 < poisson && poisson < 0.5) {
                return Err(SceneError::new(
                    file,
                    format!("planes[{k}].poisson"),
                    format!("must lie between -1 and 0.5, got {poisson}"),
                ));
            }
            Ok(WallKind::Elastic { young, poisson })
        }
        other => Err(SceneError::new(
            file,
            format!("planes[{k}].contact"),
            format!("\"{other}\" is not one of \"same_material\", \"rigid\", \"elastic\""),
        )),
    }
}

/// A vector the engine normalises: its squared length must be a normal float, so that the
/// unit vector is finite (a normal of [0, 0, 1e-300] squares to 0 and gives NaN).
fn direction(file: &str, key: &str, v: [f64; 3], what: &str) -> Result<(), SceneError> {
    let n2 = v.iter().map(|c| c * c).sum::<f64>();
    if n2.is_normal() && (1e-100..=1e100).contains(&n2.sqrt()) {
        return Ok(());
    }
    Err(SceneError::new(
        file,
        key,
        format!(
            "{what}: a direction of length 1e-100 to 1e100 (its largest component is {:e})",
            v.iter().map(|c| c.abs()).fold(0.0, f64::max)
        ),
    ))
}
