//! Development aid (the horizon check): a bonded 5t block spinning in free flight with the
//! concrete law, for REVOLUTIONS turns; prints the energy drift and the failed bonds.
//!
//!     cargo run --release --example spin_check -- [OMEGA_RAD_S] [REVOLUTIONS]
use breakwater::engine::{Engine, Simulator};
fn main() {
    let arg = |k: usize, d: f64| {
        std::env::args()
            .nth(k)
            .map(|s| s.parse().unwrap())
            .unwrap_or(d)
    };
    let (omega, revs) = (arg(1, 20.0), arg(2, 10.0));
    let text = format!(
        "[effects]\ngravity = false\n[[bodies]]\nshape = \"tetrapod\"\ntype = \"5t\"\nparticles = 150\nposition = [0.0, 0.0, 0.0]\nangular_velocity = [0.3, 0.0, {omega}]\n"
    );
    let s = breakwater::scene::parse(&text, "spin").unwrap();
    let b = breakwater::setup::build(&s, "spin").unwrap();
    let mut e = Engine::<f64>::new(&b.model).unwrap();
    let e0 = e.energy().unwrap();
    let t_end = revs * 2.0 * std::f64::consts::PI / omega;
    for k in 1..=10 {
        e.advance_to(t_end * k as f64 / 10.0).unwrap();
        let en = e.energy().unwrap();
        println!(
            "{:>5.1} turns, {} steps: total energy {:+.3e} of the start, kinetic {:.6e} J, failed {:?}",
            revs * k as f64 / 10.0,
            e.stats().steps,
            en.total() / e0.total() - 1.0,
            en.kinetic,
            e.bond_counts()
        );
    }
}
