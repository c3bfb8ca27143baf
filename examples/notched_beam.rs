//! A notched beam in three-point bending (`validation::bending`) at several particle sizes:
//! peak load, nominal strength and work of fracture against the concrete's G_f, the
//! convergence check of issue 12.
//!
//!     cargo run --release --example notched_beam [-- H D1,D2,... [PACKING [V0 [T_END]]]]

use breakwater::physics::concrete::Material;
use breakwater::validation::bending::notched_beam;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let h: f64 = args
        .first()
        .map_or(0.2, |s| s.parse().expect("a depth in m"));
    let ds: Vec<f64> = args.get(1).map_or(vec![0.04, 0.028, 0.02], |s| {
        s.split(',')
            .map(|x| x.parse().expect("a diameter"))
            .collect()
    });
    let packing = args.get(2).map_or("random".to_string(), |s| s.clone());
    let v0: f64 = args.get(3).map_or(0.002, |s| s.parse().expect("a speed"));
    let t_end: f64 = args.get(4).map_or(0.2, |s| s.parse().expect("a time"));
    let m = Material::default();
    println!(
        "beam h = {h} m, b = {} m, span {} m, notch {} m; {packing}; v0 = {v0} m/s; G_f given {:.1} J/m^2, f_t {:.3e} Pa",
        h / 2.0,
        3.0 * h,
        h / 3.0,
        m.fracture_energy(),
        m.tensile_strength()
    );
    for d in ds {
        let t0 = std::time::Instant::now();
        let r = notched_beam(&m, h, d, &packing, 1, v0, t_end).expect("beam test");
        println!(
            "d = {d}: {} particles, peak {:.4e} N at {:.3e} m (nominal strength {:.3e} Pa = {:.3} f_t), work of fracture {:.1} J/m^2 ({:.3} G_f), separated {}, failure bits {:?}, {:.1} s",
            r.particles,
            r.peak.0,
            r.peak.1,
            r.nominal_strength,
            r.nominal_strength / m.tensile_strength(),
            r.work_of_fracture(),
            r.work_of_fracture() / m.fracture_energy(),
            r.separated,
            r.modes,
            t0.elapsed().as_secs_f64()
        );
        if std::env::var("BEAM_CURVE").is_ok() {
            for (k, (dl, p)) in r.curve.iter().enumerate() {
                if k % 10 == 0 {
                    println!("  {dl:.4e} m  {p:.4e} N");
                }
            }
        }
    }
}
