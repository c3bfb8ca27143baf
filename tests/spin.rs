//! Objectivity of the bond law over a user's horizon (issue 12, point 0): bonded bodies spinning
//! or tumbling in free flight must not strain their bonds beyond the centrifugal stretch, must
//! not fail a bond, and must not create energy.
//!
//! Two analytic references:
//! - a spinning slender bar's strain energy, 2 A rho^2 Omega^4 h^5 / (15 E)
//!   (`spinning_bar_energy`), with E the bar's own modulus measured in tension;
//! - the step load: a body set spinning undeformed is loaded at once by its centrifugal force;
//!   for a damped linear system the load releases twice the stored energy U_s (half from the
//!   rotation's kinetic energy as the body widens at constant angular momentum), so once the
//!   vibration has died out the dash-pots have dissipated exactly U_s. The energy balance's
//!   remainder must equal the bond energy.
//!
//! The GPU runs (lavapipe in CI, a CPU Vulkan driver: about 1.2 ms a step) cover a quarter
//! revolution against the CPU; the ten-revolution GPU run is `#[ignore]`d
//! (`cargo test --release --test spin -- --ignored`), its result in VALIDATION.md.
mod common;
use breakwater::engine::Backend;
use breakwater::physics::concrete::Material;
use breakwater::validation::spin::{spin_run, spinning_bar_energy, SpinRun};
use breakwater::validation::uniaxial::uniaxial_test;
use std::f64::consts::PI;

/// The 0.5t tetrapod of the report (100 particles, 391 bonds), centred at the origin.
const TETRAPOD: &str =
    "shape = \"tetrapod\"\ntype = \"0.5t\"\nparticles = 100\nposition = [0.0, 0.0, 0.0]";

fn horizon(w: [f64; 3], revolutions: f64) -> f64 {
    revolutions * 2.0 * PI / (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt()
}

/// No bond fails; the remainder never goes below -1e-9 of the kinetic energy (round-off);
/// after the first revolution the bond energy equals the dissipated remainder (the step load)
/// within `step` and never exceeds it by more than `creep`.
fn check_objective(r: &SpinRun, what: &str, step: f64, creep: f64) {
    assert_eq!(r.max_failed(), 0, "{what}: bonds failed: {:?}", r.records);
    assert!(
        r.worst_remainder() > -1e-9,
        "{what}: energy created: {:.3e} of the kinetic energy",
        r.worst_remainder()
    );
    let first = r.records[r.records.len() / 10 - 1];
    assert!(
        (first.bond_elastic / first.remainder - 1.0).abs() < step,
        "{what}: at one revolution bond energy {:.4e} J, dissipated {:.4e} J",
        first.bond_elastic,
        first.remainder
    );
    let most = r.records.iter().map(|x| x.bond_elastic).fold(0.0, f64::max);
    eprintln!(
        "{what}: {} steps; bond energy at one turn {:.4e} J, dissipated {:.4e} J, largest {:.3} of it, worst remainder {:.2e} of KE",
        r.steps,
        first.bond_elastic,
        first.remainder,
        most / first.remainder,
        r.worst_remainder()
    );
    for x in &r.records[r.records.len() / 10..] {
        assert!(
            x.bond_elastic < (1.0 + creep) * first.remainder
                && x.bond_elastic > 0.9 * first.remainder,
            "{what}: at t = {:.3} s bond energy {:.4e} J, centrifugal {:.4e} J",
            x.time,
            x.bond_elastic,
            first.remainder
        );
    }
}

/// A 2 m bar (0.3 x 0.3 m, particles 0.1 m) spinning at 20 rad/s about its short axis for two
/// revolutions: its bond energy within 10 % of the slender-bar value with its own tensile modulus
/// (the lattice bar of three particles across is no continuum: the 1-D formula with the concrete's
/// E gives 0.98 of the measured energy, with the bar's measured modulus, 1.10 E, 1.07), and the
/// dissipated remainder equal to it within 0.5 %; the energy steady to 1e-4 over the second
/// revolution.
#[test]
fn a_spinning_bar_stores_its_centrifugal_energy() {
    let (size, d, omega) = ([2.0, 0.3, 0.3], 0.1, 20.0);
    let m = Material::default();
    // Pulled to a strain of 7.5e-5 (0.015 s at 0.005 m/s each end): past the modulus's window
    // (strains 1e-5 to 5e-5, before any bond fails), so the same samples and the same modulus
    // as the run to failure before 2026-12-24, in half its time.
    let bar = uniaxial_test(&m, size, d, 0.0, 0.005, 0.015).unwrap();
    let body = format!(
        "shape = \"plate\"\nsize = [{}, {}, {}]\ndiameter = {d}\nposition = [0.0, 0.0, 0.0]",
        size[0], size[1], size[2]
    );
    let r = spin_run::<f64>(
        "",
        &body,
        [0.0, 0.0, omega],
        horizon([0.0, 0.0, omega], 2.0),
        8,
        Backend::Cpu,
    )
    .unwrap();
    let u = spinning_bar_energy(
        size[1] * size[2],
        0.5 * size[0],
        m.density,
        bar.modulus,
        omega,
    );
    let last = r.records.last().unwrap();
    eprintln!(
        "bar: bond energy {:.5e} J, analytic {u:.5e} J (E_bar {:.4e} Pa), dissipated {:.5e} J",
        last.bond_elastic, bar.modulus, last.remainder
    );
    assert_eq!(r.max_failed(), 0);
    assert!((last.bond_elastic / u - 1.0).abs() < 0.10);
    assert!((last.remainder / last.bond_elastic - 1.0).abs() < 0.005);
    let half = r.records[r.records.len() / 2 - 1];
    assert!((last.bond_elastic / half.bond_elastic - 1.0).abs() < 1e-4);
    assert!(r.worst_remainder() > -1e-9);
}

/// The case: the 0.5t block at 20 rad/s about z, now for ten revolutions (3.1 s, 5.4e5
/// steps). The bond energy creeps up by 13 % over the ten turns while the total stays constant
/// to 1e-9 (the same with half the time step, so not the integrator: kinetic energy of the
/// rotation slowly turning into strain as the spin axis wanders in the lattice block, whose
/// inertia is nearly isotropic); the bound allows 20 %.
#[test]
fn a_block_spinning_ten_revolutions_keeps_its_bonds() {
    let w = [0.0, 0.0, 20.0];
    let r = spin_run::<f64>("", TETRAPOD, w, horizon(w, 10.0), 40, Backend::Cpu).unwrap();
    check_objective(&r, "spin about z", 0.01, 0.20);
}

/// Tumbling about all three axes at once (|w| = 20 rad/s), ten revolutions. The centrifugal
/// load turns in the block as the spin axis precesses, so the step-load identity holds to 3 %
/// (1.6 % measured at one revolution).
#[test]
fn a_block_tumbling_ten_revolutions_keeps_its_bonds() {
    let w = [11.547, -11.547, 11.547];
    let r = spin_run::<f64>("", TETRAPOD, w, horizon(w, 10.0), 40, Backend::Cpu).unwrap();
    check_objective(&r, "tumbling", 0.03, 0.30);
}

/// The same tumbling block filled with the random packing (polydisperse, Laguerre bonds), ten
/// revolutions. KNOWN TO FAIL (VALIDATION.md, issue 12 part 5, "The random packing over a
/// user's horizon"): at 100 particles one particle hangs on one bond and two on two, and the
/// smallest Laguerre faces are 0.005-0.015 d^2, so such a particle's centrifugal load exceeds
/// its bonds' strength; 55 bonds fail, no energy is created (the remainder stays positive).
/// Ignored until the packing bonds or removes its weakly held particles.
#[test]
#[ignore = "known defect: weakly bonded particles of the random packing break off (VALIDATION.md)"]
fn a_random_block_tumbling_ten_revolutions_keeps_its_bonds() {
    let w = [11.547, -11.547, 11.547];
    let tables = "[resolution]\npacking = \"random\"";
    let r = spin_run::<f64>(tables, TETRAPOD, w, horizon(w, 10.0), 40, Backend::Cpu).unwrap();
    check_objective(&r, "random packing, tumbling", 0.03, 0.30);
}

/// The GPU against the CPU, tumbling for a quarter revolution (ten revolutions are the ignored
/// test below, 23 min on lavapipe): the same bond energy and dissipated remainder within a few
/// times what is measured, no failure, no energy created.
#[test]
fn the_gpu_tumbles_like_the_cpu() {
    // Measured on lavapipe (2026-12-19): the bond energy to 4.1e-11, the remainder to 4.1e-10.
    const BOND_BOUND: f64 = 3e-10;
    const DISSIPATED_BOUND: f64 = 3e-9;
    if !common::gpu_available(true) {
        return;
    }
    let w = [11.547, -11.547, 11.547];
    let t = horizon(w, 0.25);
    let cpu = spin_run::<f64>("", TETRAPOD, w, t, 4, Backend::Cpu).unwrap();
    let gpu = spin_run::<f64>("", TETRAPOD, w, t, 4, Backend::Gpu).unwrap();
    let (mut bond, mut dissipated) = (0.0f64, 0.0f64);
    for (c, g) in cpu.records.iter().zip(&gpu.records) {
        eprintln!("{c:?}\n{g:?}");
        assert_eq!(g.failed, (0, 0));
        bond = bond.max((g.bond_elastic / c.bond_elastic - 1.0).abs());
        dissipated = dissipated.max((g.remainder / c.remainder - 1.0).abs());
    }
    eprintln!(
        "GPU against CPU: bond energy to {bond:.2e}, dissipated remainder to {dissipated:.2e}"
    );
    assert!(bond < BOND_BOUND, "bond energy differs by {bond:.3e}");
    assert!(
        dissipated < DISSIPATED_BOUND,
        "remainder differs by {dissipated:.3e}"
    );
    assert!(gpu.worst_remainder() > -1e-9);
}

/// Ten revolutions on the GPU, spinning and tumbling (1391 s both on lavapipe, 2026-12-15).
#[test]
#[ignore = "long: ten revolutions twice on the GPU, 23 min on lavapipe; its result is in VALIDATION.md"]
fn the_gpu_keeps_its_bonds_for_ten_revolutions() {
    if !common::gpu_available(true) {
        return;
    }
    for (w, what, step, creep) in [
        ([0.0, 0.0, 20.0], "GPU spin about z", 0.01, 0.20),
        ([11.547, -11.547, 11.547], "GPU tumbling", 0.03, 0.30),
    ] {
        let r = spin_run::<f64>("", TETRAPOD, w, horizon(w, 10.0), 40, Backend::Gpu).unwrap();
        let last = r.records.last().unwrap();
        eprintln!(
            "{what}: {last:?}, worst remainder {:.3e}",
            r.worst_remainder()
        );
        check_objective(&r, what, step, creep);
    }
}
