//! The model concrete's stiffness: a bar of the bonded FCC lattice pulled along a cube axis has
//! the Young's modulus of the lattice's affine elasticity (exact for a Bravais lattice with pair
//! forces), computed independently from the bond stiffnesses. `cargo run --release --example
//! lattice_tension` gives the strength too, and the turned lattice (VALIDATION.md).

use breakwater::physics::concrete::Material;
use breakwater::validation::tension::{fcc_affine_constants, tension_test, young_100};

#[test]
fn a_pulled_bar_has_the_lattice_affine_modulus() {
    let d = 0.05;
    let p = Material::default().bond_params(d, d, 1.0);
    let (c11, c12, _) = fcc_affine_constants(d, p.k_n0(), p.k_s);
    let affine = young_100(c11, c12);
    // To a strain of about 5.5e-5: elastic (the first bond fails near 9.7e-5).
    let r = tension_test([0.8, 0.3, 0.3], d, 0.0, 0.005, 0.0045).unwrap();
    assert!(r.first_failure.is_none(), "{r:?}");
    // Within 1 %: the bar's surface layers and the grips' end effects are outside the gauge.
    assert!(
        (r.modulus / affine - 1.0).abs() < 0.01,
        "measured {:.4e} Pa, affine {affine:.4e} Pa",
        r.modulus
    );
    // The bond law's E is not the lattice's: with the shear springs the lattice is 1.86 times
    // stiffer (a calibration still to make, see physics::concrete::Material::bond_area_factor).
    let e = Material::default().young;
    assert!((affine / e - 1.863).abs() < 0.001, "{}", affine / e);
}
