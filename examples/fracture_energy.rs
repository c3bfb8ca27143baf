//! The energy a tension crack dissipates per area, at two particle sizes, with the bonds'
//! fracture-energy softening (the default) and with eq 5 as printed (the paper's law): the fitted
//! bar (0.8 x 0.3 x 0.3 m, d = 0.05 m) and the same bar at twice the size (d = 0.1 m), pulled
//! apart at the same strain rate (`validation::uniaxial`).
//!
//!     cargo run --release --example fracture_energy
use breakwater::physics::concrete::{Material, TensionSoftening};
use breakwater::validation::uniaxial::uniaxial_test;

fn main() {
    for softening in [TensionSoftening::FractureEnergy, TensionSoftening::Popovics] {
        let m = Material {
            tension_softening: softening,
            ..Material::default()
        };
        for (size, d, v) in [([0.8, 0.3, 0.3], 0.05, 0.005), ([1.6, 0.6, 0.6], 0.1, 0.01)] {
            let r = uniaxial_test(&m, size, d, 0.0, v, 0.06).unwrap();
            println!(
                "{softening:?}, d = {d} m: peak {:.3e} Pa, fracture energy {:.1} J/m^2 (G_f {:.1}), grips' work {:.1}, elastic at the peak {:.1}, final stress {:.2e} Pa",
                r.peak.0,
                r.fracture_energy(),
                m.fracture_energy(),
                r.work_per_area,
                r.elastic_at_peak_per_area,
                r.final_stress
            );
        }
    }
}
