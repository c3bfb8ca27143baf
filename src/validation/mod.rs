//! The model concrete's own stiffness and strength (the calibration tests: uniaxial, splitting,
//! bending; the spin check of objectivity) and the classifiers and fits the paper's cases use
//! (crack mode, failure mode, regression). The paper's cases themselves (Figs. 6-8) run as
//! studies (`crate::studies`).

pub mod bending;
pub mod brazilian;
pub mod crack_mode;
pub mod failure_mode;
pub mod regression;
pub mod spin;
pub mod uniaxial;

/// The default concrete with the `[materials.concrete]` keys of the environment variable
/// `MATERIAL` over it (see [`material_from_toml`]): how the calibration examples try other bond
/// factors without a rebuild.
pub fn material_from_env() -> Result<crate::physics::concrete::Material, String> {
    match std::env::var("MATERIAL") {
        Ok(text) => material_from_toml(&text, "MATERIAL"),
        Err(_) => Ok(crate::physics::concrete::Material::default()),
    }
}

/// The default concrete with the keys of a `[materials.concrete]` table in `text` (TOML, e.g.
/// `bond_cohesion_factor = 3.0`) over it, checked as a scene's; an error names `name`, the key
/// and what is allowed.
pub fn material_from_toml(
    text: &str,
    name: &str,
) -> Result<crate::physics::concrete::Material, String> {
    let m = toml::from_str(text)
        .map_err(|e| format!("{name} (the keys of a [materials.concrete] table): {e}"))?;
    crate::scene::validate_material(&m, name, "concrete").map_err(|e| e.to_string())?;
    Ok(m)
}

/// The model of a laboratory specimen: the scene `text` (named `name` in errors) with its
/// concrete replaced by `material`, after checking `material` as the scene would.
pub fn specimen_model(
    text: &str,
    material: &crate::physics::concrete::Material,
    name: &str,
) -> Result<crate::engine::Model, String> {
    let mut s = crate::scene::parse(text, name).map_err(|e| e.to_string())?;
    crate::scene::validate_material(material, name, "concrete").map_err(|e| e.to_string())?;
    s.materials.insert("concrete".into(), material.clone());
    Ok(crate::setup::build(&s, name)
        .map_err(|e| e.to_string())?
        .model)
}

#[cfg(test)]
mod tests {
    use super::material_from_toml;
    use crate::physics::concrete::Material;

    #[test]
    fn a_material_from_toml_sets_its_keys_over_the_defaults_and_checks_them() {
        let m = material_from_toml("bond_cohesion_factor = 3.0\ntan_phi = 1.2", "M").unwrap();
        assert_eq!(m.bond_cohesion_factor, Some(3.0));
        assert_eq!(m.tan_phi, Some(1.2));
        assert_eq!(m.young, Material::default().young);
        let e = material_from_toml("bond_cohesion_factor = -1.0", "M").unwrap_err();
        assert!(
            e.contains("bond_cohesion_factor") && e.contains("positive"),
            "{e}"
        );
        let e = material_from_toml("bond_cohesion = 2.0", "M").unwrap_err();
        assert!(e.contains("MATERIAL") || e.contains("M ("), "{e}");
        assert!(e.contains("bond_cohesion"), "{e}");
    }
}
