//! Development aid: particles per nominal volume of uniaxial bars (the lattice fill), to compare
//! bars of other sections with the calibration bar.
//!
//!     cargo run --release --example bar_fill
use breakwater::physics::concrete::Material;
use breakwater::validation::uniaxial::uniaxial_test;
fn main() {
    let m = Material::default();
    let d = 0.05f64;
    // One FCC particle per a^3 / 4, a = sqrt(2) d.
    let per_particle = (2f64.sqrt() * d).powi(3) / 4.0;
    for size in [
        [0.8, 0.3, 0.3],
        [1.0, 0.4, 0.2],
        [0.6, 0.35, 0.35],
        [0.8, 0.4, 0.4],
    ] {
        let r = uniaxial_test(&m, size, d, 0.0, 0.005, 0.012 * size[0] / 0.8).unwrap();
        let v = size[0] * size[1] * size[2];
        println!(
            "bar {size:?}: {} particles, fill {:.3} of the nominal volume, modulus {:.4} E, peak {:.4} f_t",
            r.particles,
            r.particles as f64 * per_particle / v,
            r.modulus / m.young,
            r.peak.0 / m.tensile_strength()
        );
    }
}
