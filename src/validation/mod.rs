//! The paper's validation cases (section 4): block against a rigid wall (Fig. 6), block against
//! a concrete plate (Figs. 7-8); and the model concrete's own stiffness and strength (uniaxial tests
//! of the lattice).

pub mod bending;
pub mod brazilian;
pub mod crack_mode;
pub mod failure_mode;
pub mod plate;
pub mod regression;
pub mod spin;
pub mod uniaxial;
pub mod wall;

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
