//! The laboratory tests of concrete on the model (issue 12, point 1), coarse enough for CI: a
//! Brazilian splitting test and a notched beam in three-point bending of the random packing.
//! The full-size and convergence runs are examples (`splitting_test`, `notched_beam`) and their
//! numbers are in VALIDATION.md; these tests hold the coarse runs to what was measured there,
//! so a change of the bond law that moves them shows.

use breakwater::physics::concrete::Material;
use breakwater::validation::bending::notched_beam;
use breakwater::validation::brazilian::{splitting_test, ASTM_STRIP};

#[test]
fn the_splitting_strength_of_a_disc() {
    // D 0.15 m, L 0.075 m, mean d 0.015 m (433 particles). Measured 1.366 f_t (1.360 at
    // d = 0.01 m), the peak at 0.022 s: the model splits at about 1.36 f_t where fib MC2010 puts f_ct,sp between f_t
    // and f_t / 0.9 (VALIDATION.md), a disagreement recorded, not tuned away.
    let m = Material::default();
    let r = splitting_test(
        &m, 0.15, 0.075, 0.015, "random", 1, 0.002, PEAK_BY, ASTM_STRIP,
    )
    .unwrap();
    let ratio = r.splitting_strength / m.tensile_strength();
    eprintln!("f_ct,sp = {ratio:.4} f_t at {:.4e} s", r.peak_time);
    assert!(
        r.peak_time < 0.8 * PEAK_BY,
        "the peak was not reached: {}",
        r.peak_time
    );
    assert!((ratio / 1.366 - 1.0).abs() < 0.05, "{ratio}");
    // Where it fails first (measured: near a strip at 0.404 f_t, the centre's first tensile
    // failure at 0.730 f_t): both well before the peak, the strips first.
    let as_f_t = |p: f64| 2.0 * p / (std::f64::consts::PI * 0.15 * 0.075) / m.tensile_strength();
    let centre = as_f_t(r.centre_crack_load.expect("the centre cracks"));
    let strip = as_f_t(r.strip_failure_load.expect("bonds fail near the strips"));
    eprintln!("first failures: centre {centre:.3} f_t, strips {strip:.3} f_t");
    assert!(
        strip < centre && centre < 0.8 * ratio,
        "{strip} {centre} {ratio}"
    );
    assert!((centre / 0.730 - 1.0).abs() < 0.1, "{centre}");
}

const PEAK_BY: f64 = 0.035;

#[test]
fn a_narrow_strip_splits_the_disc_near_the_tensile_strength() {
    // The same disc between strips one particle wide (b about d = 0.1 D, near EN 12390-6's
    // 10 mm for D = 150 mm): measured 1.097 f_t for seed 1 (seeds 1-10: 0.840-1.396, mean 1.132,
    // VALIDATION.md), 20 % below the ASTM-wide strip's 1.366. The splitting strength of concrete
    // falls with the strip's width (Rocco et al. 1999); so does the model's.
    let m = Material::default();
    let r = splitting_test(&m, 0.15, 0.075, 0.015, "random", 1, 0.002, 0.05, 0.0).unwrap();
    let ratio = r.splitting_strength / m.tensile_strength();
    eprintln!(
        "narrow strip: f_ct,sp = {ratio:.4} f_t at {:.4e} s",
        r.peak_time
    );
    assert!(
        r.peak_time < 0.04,
        "the peak was not reached: {}",
        r.peak_time
    );
    assert!((ratio / 1.097 - 1.0).abs() < 0.05, "{ratio}");
    let e = splitting_test(&m, 0.15, 0.075, 0.015, "random", 1, 0.002, 0.05, 1.0).unwrap_err();
    assert!(e.contains("b / D") && e.contains("[0, 1)"), "{e}");
}

#[test]
fn a_notched_beam_has_a_bending_peak() {
    // h 0.4 m, b 0.2 m, span 1.2 m, notch 0.133 m, mean d 0.05 m (about 1100 particles), to
    // past its peak. Measured (VALIDATION.md, to 1 mm) nominal strength 1.453 f_t for this seed;
    // seeds 1-5 give 1.45-2.54 (mean 1.99), the realisation's scatter at h / d = 8.
    let m = Material::default();
    let r = notched_beam(&m, 0.4, 0.05, "random", 1, 0.004, 0.1).unwrap();
    let ratio = r.nominal_strength / m.tensile_strength();
    eprintln!(
        "nominal strength {ratio:.4} f_t at {:.4e} m; modes {:?}",
        r.peak.1, r.modes
    );
    assert!(
        r.peak.1 < 0.8 * 0.004 * 0.1,
        "the peak was not reached: {}",
        r.peak.1
    );
    assert!(
        r.modes[0] > 0 && r.modes[3] > 0,
        "the ligament cracks: {:?}",
        r.modes
    );
    assert!((ratio / NOMINAL - 1.0).abs() < 0.05, "{ratio}");
    // The beam breaks at its notch: once the load has fallen to 95 % of its peak, all the failed
    // bonds lie in the ligament (measured: 0.0424 m^2, none under the loader or the supports).
    let [ligament, loader, supports, elsewhere] = r.damage_after_peak;
    assert!(ligament > 0.0, "{:?}", r.damage_after_peak);
    assert!(
        loader + supports + elsewhere <= 0.05 * ligament,
        "{:?}",
        r.damage_after_peak
    );
}

const NOMINAL: f64 = 1.453;
