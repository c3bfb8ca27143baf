//! The calibration cases' results in every digit, on the CPU (f64): the bar in tension and
//! compression, the splitting disc, the notched beam (at one speed, and faster after the peak), and
//! the spin check's quarter revolution, for a check that a change of the code leaves them bit
//! for bit where they were (run it before and after, `diff` the two outputs).
//!
//! `cargo run --release --example calibration_digits`

use breakwater::engine::Backend;
use breakwater::physics::concrete::Material;
use breakwater::validation::bending::{notched_beam, notched_beam_with, BeamLoading};
use breakwater::validation::brazilian::{splitting_test, ASTM_STRIP};
use breakwater::validation::spin::spin_run;
use breakwater::validation::uniaxial::uniaxial_test;

fn main() {
    let m = Material::default();
    let t = uniaxial_test(&m, [0.8, 0.3, 0.3], 0.05, 0.0, 0.005, 0.012).expect("tension");
    println!("tension: {t:?}");
    let c = uniaxial_test(&m, [0.8, 0.3, 0.3], 0.05, 0.0, -0.02, 0.045).expect("compression");
    println!("compression: {c:?}");
    let s = splitting_test(&m, 0.15, 0.075, 0.015, "random", 1, 0.002, 0.03, ASTM_STRIP)
        .expect("splitting");
    println!("splitting: {s:?}");
    let b = notched_beam(&m, 0.2, 0.05, "random", 1, 0.004, 0.02).expect("beam");
    println!("beam: {b:?}");
    // The loader five times faster once the load is past its peak (the speed switch).
    let loading = BeamLoading {
        v0: 0.02,
        v_post: 0.1,
        deflection_end: 1.5e-3,
    };
    let b = notched_beam_with(&m, 0.2, 0.05, "random", 1, loading)
        .expect("beam, faster after the peak");
    println!("beam, faster after the peak: {b:?}");
    let w = [11.547, -11.547, 11.547];
    let t_end = 0.25 * 2.0 * std::f64::consts::PI / (3.0f64).sqrt() / 11.547;
    let block =
        "shape = \"tetrapod\"\ntype = \"0.5t\"\nparticles = 100\nposition = [0.0, 0.0, 0.0]";
    let r = spin_run::<f64>("", block, w, t_end, 4, Backend::Cpu).expect("spin");
    println!("spin: {:?}", r.records);
}
