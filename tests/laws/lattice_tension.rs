//! The model concrete is the concrete it was given: a bar of the bonded FCC lattice pulled along a
//! cube axis has the Young's modulus E of the material, which the default bond area gives through
//! the lattice's affine elasticity (exact for a Bravais lattice with pair forces), and its
//! tensile and compressive peaks are the material's f_t and f'c, which the default bond factors
//! give. `cargo run
//! --release --example lattice_tension` gives compression and the turned lattice (VALIDATION.md).

use breakwater::physics::concrete::Material;
use breakwater::physics::lattice::{fcc_affine_constants, young_100};
use breakwater::validation::uniaxial::uniaxial_test;

/// A calibration regression: the default bond factors were iterated on this very bar until its
/// peaks were f_t and f'c, so this test only guards the calibration against changes of the bond
/// law; the next test checks the factors on bars they were not fitted on.
#[test]
fn calibration_regression_the_fitted_bar_keeps_its_modulus_and_strengths() {
    let (d, m) = (0.05, Material::default());
    let p = m.bond_params(d, d, 1.0);
    let (c11, c12, _) = fcc_affine_constants(d, p.k_n0(), p.k_s);
    // The default bond area makes the affine modulus E (to round-off).
    assert!((young_100(c11, c12) / m.young - 1.0).abs() < 1e-9);
    let r = uniaxial_test(&m, [0.8, 0.3, 0.3], d, 0.0, 0.005, 0.012).unwrap();
    // Within 1 %: the bar's surface layers and the grips' end effects are outside the gauge.
    assert!(
        (r.modulus / m.young - 1.0).abs() < 0.01,
        "measured {:.4e} Pa, E {:.4e} Pa",
        r.modulus,
        m.young
    );
    // The peak within 3 % of f_t, and past it the bar unloads (the peak is not the run's end).
    let f_t = m.tensile_strength();
    assert!(
        (r.peak.0 / f_t - 1.0).abs() < 0.03,
        "peak {:.4e} Pa, f_t {f_t:.4e} Pa",
        r.peak.0
    );
    assert!(r.peak.1 < 0.9 * 0.012 * 2.0 * 0.005 / 0.8, "{r:?}");
    // Pushed: the peak within 3 % of f'c (the default bond compressive factor), reached near a
    // strain of 1.7e-3, before the run's end at 2.25e-3.
    let c = uniaxial_test(&m, [0.8, 0.3, 0.3], d, 0.0, -0.02, 0.045).unwrap();
    let f_c = m.compressive_strength;
    assert!(
        (-c.peak.0 / f_c - 1.0).abs() < 0.03,
        "peak {:.4e} Pa, f'c {f_c:.4e} Pa",
        c.peak.0
    );
    assert!(c.peak.1 > -0.9 * 0.045 * 2.0 * 0.02 / 0.8, "{c:?}");
}

/// Every length of the bond law scales with the particle size and every force with its square,
/// so the calibration holds at any size: the same bar at twice the size, of 0.1 m particles,
/// pulled at twice the speed (the same strain rate), has the same modulus and tensile peak.
#[test]
fn the_calibration_holds_at_another_particle_size() {
    let m = Material::default();
    let r = uniaxial_test(&m, [1.6, 0.6, 0.6], 0.1, 0.0, 0.01, 0.015).unwrap();
    assert!((r.modulus / m.young - 1.0).abs() < 0.01, "{r:?}");
    assert!(
        (r.peak.0 / m.tensile_strength() - 1.0).abs() < 0.03,
        "{r:?}"
    );
}

/// The calibration on bars it was not fitted on: a longer, flatter bar (1.0 x 0.4 x 0.2 m) and a
/// short square one (0.6 x 0.35 x 0.35 m), pulled at the same strain rate. Measured
/// (2026-12-15): both read 0.728-0.732 E and 0.734-0.737 f_t on their nominal section, where the
/// fitted bar reads 0.995 E and 1.000 f_t. `examples/bar_fill.rs` shows why: the lattice fills
/// the fitted bar's nominal volume 1.143 times over (931 particles where a^3/4 each would give
/// 815), the others 0.829-0.961 times, and the modulus follows the fill (0.83-0.89 E per unit
/// fill). So the bond factors absorbed the fitted bar's excess fill: on a bar the lattice fills
/// exactly, the model concrete is about 13 % softer and weaker than given. A finding for issue
/// 12 (geometry and resolution independence). What does hold: stiffness and strength fall
/// together (the bond law keeps its strength-to-stiffness ratio), which this test asserts, with
/// the measured deficit pinned so that a recalibration shows here.
#[test]
fn the_calibration_on_bars_it_was_not_fitted_on_is_27_percent_low() {
    let m = Material::default();
    let f_t = m.tensile_strength();
    for size in [[1.0, 0.4, 0.2], [0.6, 0.35, 0.35]] {
        let r = uniaxial_test(&m, size, 0.05, 0.0, 0.005, 0.012 * size[0] / 0.8).unwrap();
        let (e_ratio, f_ratio) = (r.modulus / m.young, r.peak.0 / f_t);
        eprintln!("bar {size:?}: modulus {e_ratio:.4} E, tensile peak {f_ratio:.4} f_t");
        assert!((f_ratio / e_ratio - 1.0).abs() < 0.02, "{size:?}: {r:?}");
        assert!((0.70..0.76).contains(&e_ratio), "{size:?}: {r:?}");
    }
}

/// Fracture energy (issue 12, point 3): the fitted bar pulled apart dissipates G_f per section
/// area in its crack (the work of the grips less the elastic energy held at the peak), at the
/// fitted size and at twice the particle size, within 25 % (the measure scatters by up to 20 %
/// between neighbouring bond factors as the bar's crack pattern changes; see
/// `physics::concrete::LATTICE_FRACTURE_FACTOR`). With eq 5 as printed the same two bars
/// dissipate amounts that grow with the particle size.
#[test]
fn a_tension_bar_dissipates_g_f_at_two_particle_sizes() {
    let m = Material::default();
    let g_f = m.fracture_energy();
    let mut got = vec![];
    for (size, d, v) in [([0.8, 0.3, 0.3], 0.05, 0.005), ([1.6, 0.6, 0.6], 0.1, 0.01)] {
        let r = uniaxial_test(&m, size, d, 0.0, v, 0.06).unwrap();
        eprintln!(
            "d = {d} m: fracture energy {:.1} J/m^2 (G_f {g_f:.1}), grips' work {:.1}, elastic at the peak {:.1}, final stress {:.3e} Pa",
            r.fracture_energy(),
            r.work_per_area,
            r.elastic_at_peak_per_area,
            r.final_stress
        );
        assert!(
            r.final_stress.abs() < 0.05 * m.tensile_strength(),
            "not separated: {r:?}"
        );
        assert!((r.fracture_energy() / g_f - 1.0).abs() < 0.25, "{r:?}");
        got.push(r.fracture_energy());
    }
    assert!((got[1] / got[0] - 1.0).abs() < 0.25, "{got:?}");
}
