//! The model concrete's own stiffness and strength: a uniaxial tension test of a bar of the
//! default concrete (`validation::tension`), beside the affine elasticity of the bonded lattice,
//! so that the plate cases' overload can be stated against what the model's concrete carries
//! rather than against the bond-level E and f_t it was given.
//!
//! A bar 0.8 x 0.3 x 0.3 m (FCC, d = 0.05 m) is pulled along x by its end layers (kinematic,
//! 0.005 m/s each way: a strain rate of 0.0125 /s, so the bar's axial period, 0.5 ms, is short
//! against the 30 ms of the test). The lattice turned by 0 (the bar along a cube axis [100]: no
//! bond along it) and by 45 degrees (the bar along [110]: bonds along it).
//!
//!     cargo run --release --example lattice_tension [-- ANGLE_DEG ...]

use breakwater::physics::concrete::Material;
use breakwater::validation::tension::{fcc_affine_constants, tension_test, young_100};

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
    let e_100 = young_100(c11, c12);
    // Along [110]: 1/E = S11 - 2 (S11 - S12 - S44/2) / 4 for a cubic crystal.
    let (s11, s12, s44) = {
        let det = (c11 - c12) * (c11 + 2.0 * c12);
        ((c11 + c12) / det, -c12 / det, 1.0 / c44)
    };
    let e_110 = 1.0 / (s11 - 0.5 * (s11 - s12 - 0.5 * s44));
    let f_t = m.tensile_strength();
    println!(
        "concrete given: E = {:.3e} Pa, f_t = {:.3e} Pa; lattice (affine): E_100 = {:.3e} Pa ({:.3} E), E_110 = {:.3e} Pa ({:.3} E), nu_100 = {:.3}",
        m.young,
        f_t,
        e_100,
        e_100 / m.young,
        e_110,
        e_110 / m.young,
        c12 / (c11 + c12)
    );
    for angle in angles {
        let r = tension_test([0.8, 0.3, 0.3], d, angle, 0.005, 0.03).expect("tension test");
        let (fs, fe) = r.first_failure.unwrap_or((f64::NAN, f64::NAN));
        println!(
            "lattice turned {angle} deg ({} particles): modulus {:.3e} Pa ({:.3} E); first failed bond at {:.3e} Pa ({:.2} f_t), strain {:.2e}; peak {:.3e} Pa ({:.2} f_t) at strain {:.2e}; bonds at the peak (tension, compression, shear, broken) {:?}",
            r.particles,
            r.modulus,
            r.modulus / m.young,
            fs,
            fs / f_t,
            fe,
            r.peak.0,
            r.peak.0 / f_t,
            r.peak.1,
            r.modes_at_peak
        );
    }
}
