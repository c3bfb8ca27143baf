//! The model concrete's own stiffness and strength: uniaxial tension and compression tests of a
//! bar of the default concrete (`validation::uniaxial`), beside the affine elasticity of the
//! bonded lattice (`physics::lattice`) and the E, f_t and f'c the concrete was given. It also
//! prints the bond tensile and compressive factors that would make the peaks exactly f_t and
//! f'c (`Material::bond_tensile_factor`), from runs with the factors set to 1.
//!
//! A bar 0.8 x 0.3 x 0.3 m (FCC, d = 0.05 m) is pulled along x by its end layers (kinematic,
//! 0.005 m/s each way: a strain rate of 0.0125 /s, so the bar's axial period, under 1 ms, is
//! short against the test) and pushed at 0.02 m/s each way (the modulus it reads, over strains that the push reaches within a few axial periods, is not a static one). The lattice turned by 0 (the bar
//! along a cube axis [100]: no bond along it) and by 45 degrees (the bar along [110]: bonds
//! along it).
//!
//!     cargo run --release --example lattice_tension [-- ANGLE_DEG ...]

use breakwater::physics::concrete::Material;
use breakwater::physics::lattice::{fcc_affine_constants, poisson_100, young_100, young_110};
use breakwater::validation::uniaxial::{uniaxial_test, UniaxialResult};

fn print(label: &str, r: &UniaxialResult, m: &Material, strength: f64) {
    let (fs, fe) = r.first_failure.unwrap_or((f64::NAN, f64::NAN));
    println!(
        "  {label} ({} particles): modulus {:.3e} Pa ({:.3} E); first failed bond at {:.3e} Pa ({:.2} of the strength), strain {:.2e}; peak {:.3e} Pa ({:.3} of the strength) at strain {:.2e}; bonds at the peak (tension, compression, shear, broken) {:?}",
        r.particles,
        r.modulus,
        r.modulus / m.young,
        fs,
        fs / strength,
        fe,
        r.peak.0,
        r.peak.0 / strength,
        r.peak.1,
        r.modes_at_peak
    );
}

fn main() {
    let angles: Vec<f64> = {
        let a: Vec<f64> = std::env::args()
            .skip(1)
            .map(|s| s.parse().expect("an angle in degrees"))
            .collect();
        if a.is_empty() {
            vec![0.0, 45.0]
        } else {
            a
        }
    };
    let m = Material::default();
    let d = 0.05;
    let p = m.bond_params(d, d, 1.0);
    let (c11, c12, c44) = fcc_affine_constants(d, p.k_n0(), p.k_s);
    let (f_t, f_c) = (m.tensile_strength(), m.compressive_strength);
    println!(
        "concrete given: E = {:.3e} Pa, f_t = {:.3e} Pa, f'c = {:.3e} Pa; bond area factor {:.4}, bond tensile factor {:.4}, bond compressive factor {:.4}; lattice (affine): E_100 = {:.3e} Pa ({:.4} E), E_110 = {:.3e} Pa ({:.4} E), nu_100 = {:.3}",
        m.young,
        f_t,
        f_c,
        m.bond_area_factor(),
        m.bond_tensile_factor(),
        m.bond_compressive_factor(),
        young_100(c11, c12),
        young_100(c11, c12) / m.young,
        young_110(c11, c12, c44),
        young_110(c11, c12, c44) / m.young,
        poisson_100(c11, c12)
    );
    for angle in angles {
        println!("lattice turned {angle} deg:");
        let r = uniaxial_test(&m, [0.8, 0.3, 0.3], d, angle, 0.005, 0.03).expect("tension test");
        print("tension", &r, &m, f_t);
        let r = uniaxial_test(&m, [0.8, 0.3, 0.3], d, angle, -0.02, 0.1).expect("compression test");
        print("compression", &r, &m, -f_c);
        if angle == 0.0 {
            // With a factor of 1 the lattice's strengths are the bonds' ones: the factors that
            // make them f_t and f'c are the ratios.
            let unit = Material {
                bond_tensile_factor: Some(1.0),
                bond_compressive_factor: Some(1.0),
                ..m.clone()
            };
            let t =
                uniaxial_test(&unit, [0.8, 0.3, 0.3], d, angle, 0.005, 0.03).expect("tension test");
            print("tension, bond factors 1", &t, &unit, f_t);
            let c = uniaxial_test(&unit, [0.8, 0.3, 0.3], d, angle, -0.02, 0.1)
                .expect("compression test");
            print("compression, bond factors 1", &c, &unit, -f_c);
            println!(
                "  the bond factors for peaks of f_t and f'c: tensile {:.4}, compressive {:.4}",
                f_t / t.peak.0,
                -f_c / c.peak.0
            );
        }
    }
}
