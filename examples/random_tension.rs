//! The random packing's stiffness and strength (`resolution.packing = "random"`): uniaxial
//! tension and compression of a bar 0.8 x 0.3 x 0.3 m of mean particle diameter 0.05 m along
//! each of the packing's three axes (`validation::uniaxial::Bar::Random`), against the E, f_t
//! and f'c the default concrete was given. The way `RANDOM_*` factors in `physics::concrete`
//! were found.
//!
//! MATERIAL='key = value ...' sets keys of the concrete (TOML, as in a scene's
//! `[materials.concrete]`, e.g. `bond_cohesion_factor = 3.0`); RANDOM_COMPRESSION=only skips the
//! tension test.
//!
//!     [RANDOM_COMPRESSION=1] [RANDOM_BAR_SCALE=K] [MATERIAL=TOML] cargo run --release --example random_tension [-- SEED [AXES]]   (AXES e.g. 012)

use breakwater::validation::uniaxial::{uniaxial_test_with, Bar};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let seed: u64 = args.first().map_or(1, |s| s.parse().expect("a seed"));
    let axes: Vec<usize> = args.get(1).map_or(vec![0, 1, 2], |s| {
        s.chars().map(|c| c as usize - '0' as usize).collect()
    });
    let m = breakwater::validation::material_from_env().unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(2)
    });
    let (f_t, f_c) = (m.tensile_strength(), m.compressive_strength);
    let compress = std::env::var("RANDOM_COMPRESSION").is_ok();
    let tension = std::env::var("RANDOM_COMPRESSION").as_deref() != Ok("only");
    // RANDOM_BAR_SCALE=k: a bar k times larger in each direction (k^3 times the particles).
    let k: f64 = std::env::var("RANDOM_BAR_SCALE").map_or(1.0, |s| s.parse().expect("a scale"));
    let size = [0.8 * k, 0.3 * k, 0.3 * k];
    for axis in axes {
        let bar = Bar::Random { axis, seed };
        if tension {
            let t = uniaxial_test_with(&m, size, 0.05, bar, 0.005, 0.06 * k).expect("tension");
            println!(
                "axis {axis} tension ({} particles): modulus {:.4e} Pa ({:.4} E), peak {:.4e} Pa ({:.4} f_t), G_f {:.1} J/m^2 (work {:.1}), modes at peak {:?}",
                t.particles,
                t.modulus,
                t.modulus / m.young,
                t.peak.0,
                t.peak.0 / f_t,
                t.fracture_energy(),
                t.work_per_area,
                t.modes_at_peak
            );
        }
        if compress {
            let c = uniaxial_test_with(&m, size, 0.05, bar, -0.02, 0.1 * k).expect("compression");
            println!(
                "axis {axis} compression: modulus {:.4e} Pa ({:.4} E), peak {:.4e} Pa ({:.4} f'c), modes at peak {:?}",
                c.modulus,
                c.modulus / m.young,
                c.peak.0,
                -c.peak.0 / f_c,
                c.modes_at_peak
            );
        }
    }
}
