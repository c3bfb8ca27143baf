//! The model concrete's own stiffness and strength: uniaxial tension and compression tests of a
//! bar of the default concrete (`validation::uniaxial`), beside the affine elasticity of the
//! bonded lattice (`physics::lattice`) and the E, f_t and f'c the concrete was given. Along a
//! cube axis it checks the bond tensile and compressive factors (`Material::bond_tensile_factor`)
//! and, where a peak is more than 0.5 % off, iterates them until the peaks are f_t and f'c: the
//! way the defaults were found (from factors of 1: peaks of 1.466 f_t and 2.943 f'c).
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
        "  {label} ({} particles): modulus {:.3e} Pa ({:.3} E); first failed bond at {:.3e} Pa ({:.2} of the strength), strain {:.2e}; peak {:.3e} Pa ({:.3} of the strength) at strain {:.2e}; bonds at the peak (tension, compression, shear, broken) {:?}; work of the grips {:.3e} J/m^2 (elastic at the peak {:.3e}), final stress {:.3e} Pa",
        r.particles,
        r.modulus,
        r.modulus / m.young,
        fs,
        fs / strength,
        fe,
        r.peak.0,
        r.peak.0 / strength,
        r.peak.1,
        r.modes_at_peak,
        r.work_per_area,
        r.elastic_at_peak_per_area,
        r.final_stress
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
    let m = breakwater::validation::material_from_env().unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(2)
    });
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
        let t = uniaxial_test(&m, [0.8, 0.3, 0.3], d, angle, 0.005, 0.06).expect("tension test");
        print("tension", &t, &m, f_t);
        let c = uniaxial_test(&m, [0.8, 0.3, 0.3], d, angle, -0.02, 0.1).expect("compression test");
        print("compression", &c, &m, -f_c);
        if angle == 0.0 {
            calibrate(&m, d, (t.peak.0, t.fracture_energy()), c.peak.0);
        }
    }
}

/// The bond factors that make the lattice's peaks along a cube axis f_t and f'c and the work
/// of separating a tension bar per section area, less the elastic energy held at the peak, G_f: a fixed-point iteration
/// s <- s (target / measured) from the material's factors (the measures are close to, but not
/// exactly, proportional to their factors: the shear softening distance and the other law's
/// failures do not scale), until all three are within 0.5 % (G_f: 2 %).
fn calibrate(m: &Material, d: f64, tension: (f64, f64), mut compression: f64) {
    let (f_t, f_c, g_f) = (
        m.tensile_strength(),
        m.compressive_strength,
        m.fracture_energy(),
    );
    let (mut tension, mut work) = tension;
    let mut cal = m.clone();
    for round in 0..6 {
        let (et, ec, eg) = (
            tension / f_t - 1.0,
            -compression / f_c - 1.0,
            work / g_f - 1.0,
        );
        println!(
            "  calibration round {round}: tensile factor {:.4} (peak {:+.2} % from f_t), compressive factor {:.4} (peak {:+.2} % from f'c), fracture factor {:.4} (work {:+.2} % from G_f)",
            cal.bond_tensile_factor(),
            100.0 * et,
            cal.bond_compressive_factor(),
            100.0 * ec,
            cal.bond_fracture_factor(),
            100.0 * eg
        );
        if et.abs() < 0.005 && ec.abs() < 0.005 && eg.abs() < 0.02 {
            return;
        }
        cal.bond_tensile_factor = Some(cal.bond_tensile_factor() * f_t / tension);
        cal.bond_compressive_factor = Some(cal.bond_compressive_factor() * -f_c / compression);
        cal.bond_fracture_factor = Some(cal.bond_fracture_factor() * g_f / work);
        let t = uniaxial_test(&cal, [0.8, 0.3, 0.3], d, 0.0, 0.005, 0.06).expect("tension test");
        (tension, work) = (t.peak.0, t.fracture_energy());
        compression = uniaxial_test(&cal, [0.8, 0.3, 0.3], d, 0.0, -0.02, 0.1)
            .expect("compression test")
            .peak
            .0;
    }
    println!("  not converged in 5 rounds");
}
