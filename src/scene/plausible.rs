//! Physical plausibility bounds: values that parse and are positive but that no concrete,
//! rock, steel or rubber has (a density of 1e300 kg/m^3, a Young's modulus that makes the time
//! step vanish, a gravity of 1e30 m/s^2) are refused with the plausible range, unless the
//! scene's top-level `allow_implausible` list names the key: a user who really means such a
//! value says so once, per key.

use super::types::Scene;
use super::SceneError;
use crate::physics::concrete::Material;

/// A plausible range of one kind of quantity, with its unit and what it is typically.
pub struct Bound {
    /// The smallest plausible value.
    pub lo: f64,
    /// The largest plausible value.
    pub hi: f64,
    /// The unit, for the message.
    pub unit: &'static str,
    /// A typical value, for the message.
    pub typical: &'static str,
}

const DENSITY: Bound = Bound {
    lo: 500.0,
    hi: 25_000.0,
    unit: "kg/m^3",
    typical: "concrete about 2300, steel 7850",
};
const MODULUS: Bound = Bound {
    lo: 1e6,
    hi: 1.2e12,
    unit: "Pa",
    typical: "concrete 25e9 to 45e9, steel 2.1e11, rubber 1e6 to 1e8",
};
const STRENGTH: Bound = Bound {
    lo: 1e4,
    hi: 1e10,
    unit: "Pa",
    typical: "concrete f'c 18e6 to 200e6, f_t 1.5e6 to 10e6",
};
const STRAIN: Bound = Bound {
    lo: 1e-6,
    hi: 0.1,
    unit: "",
    typical: "concrete 1e-4 in tension, 2e-3 in compression",
};
const FRICTION: Bound = Bound {
    lo: 0.0,
    hi: 2.0,
    unit: "",
    typical: "concrete on concrete 0.5 to 0.8",
};
const DAMPING: Bound = Bound {
    lo: 0.0,
    hi: 2.0,
    unit: "",
    typical: "0 to 1 (1 is critical)",
};
const FRACTURE_ENERGY: Bound = Bound {
    lo: 1.0,
    hi: 1e5,
    unit: "J/m^2",
    typical: "concrete 50 to 200",
};
const GRAVITY: Bound = Bound {
    lo: 0.1,
    hi: 1000.0,
    unit: "m/s^2",
    typical: "9.81; a geotechnical centrifuge reaches about 1000",
};
const DT: Bound = Bound {
    lo: 1e-10,
    hi: 1.0,
    unit: "s",
    typical: "concrete DEM steps of 1e-7 to 1e-5",
};
const POSITION: Bound = Bound {
    lo: -1e6,
    hi: 1e6,
    unit: "m",
    typical: "a breakwater spans tens to hundreds of metres",
};
const SPEED: Bound = Bound {
    lo: -1e3,
    hi: 1e3,
    unit: "m/s",
    typical: "blocks under waves move below 20 m/s",
};

const ANGULAR_SPEED: Bound = Bound {
    lo: -1e3,
    hi: 1e3,
    unit: "rad/s",
    typical: "a rocking or tumbling block turns below 10 rad/s",
};

/// Collects the checks of one scene and the keys it allows outside their bounds.
struct Checker<'a> {
    file: &'a str,
    allow: &'a [String],
    /// Every key checked, so that an `allow_implausible` entry naming none is caught.
    checked: Vec<String>,
}

impl Checker<'_> {
    fn check(&mut self, key: String, v: f64, b: &Bound) -> Result<(), SceneError> {
        let ok = v >= b.lo && v <= b.hi;
        let allowed = self.allow.contains(&key);
        self.checked.push(key.clone());
        if ok || allowed {
            return Ok(());
        }
        let unit = if b.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", b.unit)
        };
        Err(SceneError::new(
            self.file,
            key.clone(),
            format!(
                "{v:e}{unit} is outside the plausible range {:e} to {:e}{unit} ({}); if you mean it, add \"{key}\" to the scene's top-level allow_implausible list",
                b.lo, b.hi, b.typical
            ),
        ))
    }

    fn check3(&mut self, key: String, v: [f64; 3], b: &Bound) -> Result<(), SceneError> {
        let big = v.iter().cloned().fold(0.0, |m: f64, c| m.max(c.abs()));
        let sign = v
            .iter()
            .find(|c| c.abs() == big)
            .map_or(1.0, |c| c.signum());
        self.check(key, sign * big, b)
    }
}

fn material(c: &mut Checker, name: &str, m: &Material) -> Result<(), SceneError> {
    let k = |f: &str| format!("materials.{name}.{f}");
    c.check(k("density"), m.density, &DENSITY)?;
    c.check(k("contact_e"), m.contact_e, &MODULUS)?;
    c.check(k("young"), m.young, &MODULUS)?;
    c.check(k("compressive_strength"), m.compressive_strength, &STRENGTH)?;
    if let Some(ft) = m.tensile_strength {
        c.check(k("tensile_strength"), ft, &STRENGTH)?;
    }
    c.check(
        k("compressive_peak_strain"),
        m.compressive_peak_strain,
        &STRAIN,
    )?;
    c.check(k("tensile_peak_strain"), m.tensile_peak_strain, &STRAIN)?;
    c.check(k("friction"), m.friction, &FRICTION)?;
    c.check(k("damping_ratio"), m.damping_ratio, &DAMPING)?;
    c.check(k("bond_damping_ratio"), m.bond_damping_ratio, &DAMPING)?;
    if let Some(g) = m.fracture_energy {
        c.check(k("fracture_energy"), g, &FRACTURE_ENERGY)?;
    }
    Ok(())
}

/// Checks the scene's values against their plausible ranges (after `scene::validate` has
/// checked that they are finite and of the right sign).
pub fn check(s: &Scene, file: &str) -> Result<(), SceneError> {
    let mut c = Checker {
        file,
        allow: &s.allow_implausible,
        checked: Vec::new(),
    };
    for (name, m) in &s.materials {
        material(&mut c, name, m)?;
    }
    if !s.materials.contains_key("concrete") {
        // The default concrete is plausible; its keys may still be named.
        material(&mut c, "concrete", &Material::default())?;
    }
    if s.effects.gravity {
        c.check("effects.g".into(), s.effects.g, &GRAVITY)?;
    }
    c.check("time.dt_max".into(), s.time.dt_max, &DT)?;
    if let Some(dt) = s.time.fixed_dt {
        c.check("time.fixed_dt".into(), dt, &DT)?;
    }
    for (k, b) in s.bodies.iter().enumerate() {
        c.check3(format!("bodies[{k}].position"), b.position, &POSITION)?;
        c.check3(format!("bodies[{k}].velocity"), b.velocity, &SPEED)?;
        c.check3(
            format!("bodies[{k}].angular_velocity"),
            b.angular_velocity,
            &ANGULAR_SPEED,
        )?;
        if let Some(z) = b.lowest_surface {
            c.check(format!("bodies[{k}].lowest_surface"), z, &POSITION)?;
        }
    }
    for (k, p) in s.planes.iter().enumerate() {
        c.check3(format!("planes[{k}].point"), p.point, &POSITION)?;
    }
    for key in &s.allow_implausible {
        if !c.checked.contains(key) {
            return Err(SceneError::new(
                file,
                "allow_implausible",
                format!(
                    "\"{key}\" is not a key with plausibility bounds in this scene; such keys are the materials' density, contact_e, young, compressive_strength, tensile_strength, the peak strains, friction, the damping ratios and fracture_energy, effects.g, time.dt_max, time.fixed_dt, and the bodies' position, velocity, angular_velocity and lowest_surface, the planes' point (e.g. \"materials.concrete.density\", \"bodies[0].velocity\")"
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(extra: &str) -> Result<Scene, SceneError> {
        crate::scene::parse(
            &format!("{extra}\n[[bodies]]\nshape = \"tetrapod\"\ntype = \"0.5t\"\nposition = [0.0, 0.0, 1.0]\n"),
            "t.toml",
        )
    }

    #[test]
    fn an_implausible_density_is_refused_with_its_range_and_allowed_when_named() {
        let e = scene("[materials.concrete]\ndensity = 1e300").unwrap_err();
        assert_eq!(e.key, "materials.concrete.density");
        assert!(
            e.message.contains("plausible range 5e2 to 2.5e4 kg/m^3"),
            "{e}"
        );
        assert!(e.message.contains("allow_implausible"), "{e}");
        scene("allow_implausible = [\"materials.concrete.density\"]\n[materials.concrete]\ndensity = 1e300").unwrap();
    }

    #[test]
    fn gravity_position_speed_and_steps_are_bounded() {
        for (text, key) in [
            ("[effects]\ng = 1e30", "effects.g"),
            ("[time]\ndt_max = 1e-300", "time.dt_max"),
            (
                "[materials.concrete]\nyoung = 1e300",
                "materials.concrete.young",
            ),
        ] {
            assert_eq!(scene(text).unwrap_err().key, key, "{text}");
        }
        let far = crate::scene::parse(
            "[[bodies]]\nshape = \"tetrapod\"\ntype = \"0.5t\"\nposition = [0.0, 1e300, 1.0]\n",
            "t.toml",
        )
        .unwrap_err();
        assert_eq!(far.key, "bodies[0].position");
        assert!(far.message.contains("1e300 m"), "{far}");
    }

    #[test]
    fn an_allow_entry_that_names_no_bounded_key_is_an_error() {
        let e = scene("allow_implausible = [\"materials.concrete.densty\"]").unwrap_err();
        assert_eq!(e.key, "allow_implausible");
        assert!(e.message.contains("densty"), "{e}");
    }
}
