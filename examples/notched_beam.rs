//! A notched beam in three-point bending (`validation::bending`) at several particle sizes and
//! packing seeds: peak load, nominal strength and work of fracture against the concrete's G_f,
//! the convergence check of issue 12. A random packing's beam scatters by about 20 % in its peak
//! from seed to seed at h / d = 8 (the notch tip's few bonds decide it), so the sizes are
//! compared by their means over seeds, as a laboratory compares the means of its specimens.
//!
//! The test ends at the deflection V0 T_END (or when the beam has separated); with
//! BEAM_POST_SPEED the loader moves at that speed once the load has fallen below 80 % of its
//! peak, so that the softening tail to separation takes fewer steps.
//!
//! MATERIAL='key = value ...' sets keys of the concrete (TOML, as in a scene's
//! `[materials.concrete]`), e.g. `bond_cohesion_factor = 3.0`.
//!
//!     [BEAM_SEEDS=1,2,3] [BEAM_POST_SPEED=V] [BEAM_CURVE=1] cargo run --release --example notched_beam [-- H D1,D2,... [PACKING [V0 [T_END]]]]

use breakwater::validation::bending::{hinge_nominal_strength, notched_beam_with, BeamLoading};

fn list<T: std::str::FromStr>(s: &str, what: &str) -> Vec<T> {
    s.split(',')
        .map(|x| x.parse().unwrap_or_else(|_| panic!("{what}: {x}")))
        .collect()
}

/// Mean, sample standard deviation, least and largest of `v`.
fn stats(v: &[f64]) -> (f64, f64, f64, f64) {
    let (mean, sd) = breakwater::validation::regression::mean_sd(v);
    let (lo, hi) = v
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, h), &x| (l.min(x), h.max(x)));
    (mean, sd, lo, hi)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let h: f64 = args
        .first()
        .map_or(0.2, |s| s.parse().expect("a depth in m"));
    let ds: Vec<f64> = args
        .get(1)
        .map_or(vec![0.04, 0.028, 0.02], |s| list(s, "a diameter"));
    let packing = args.get(2).map_or("random".to_string(), |s| s.clone());
    let v0: f64 = args.get(3).map_or(0.002, |s| s.parse().expect("a speed"));
    let t_end: f64 = args.get(4).map_or(0.2, |s| s.parse().expect("a time"));
    let v_post: f64 = std::env::var("BEAM_POST_SPEED").map_or(v0, |s| s.parse().expect("a speed"));
    let loading = BeamLoading {
        v0,
        v_post,
        deflection_end: v0 * t_end,
    };
    let seeds: Vec<u64> = std::env::var("BEAM_SEEDS").map_or(vec![1], |s| list(&s, "a seed"));
    let m = breakwater::validation::material_from_env().unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(2)
    });
    println!(
        "beam h = {h} m, b = {} m, span {} m, notch {} m; {packing}; v0 = {v0} m/s ({v_post} m/s after the peak) to {:.2e} m; G_f given {:.1} J/m^2, f_t {:.3e} Pa",
        h / 2.0,
        3.0 * h,
        h / 3.0,
        v0 * t_end,
        m.fracture_energy(),
        m.tensile_strength()
    );
    println!(
        "the cohesive hinge model (Olesen 2001, linear softening): nominal strength {:.3} f_t",
        hinge_nominal_strength(
            m.young,
            m.tensile_strength(),
            m.fracture_energy(),
            h * 2.0 / 3.0
        )
    );
    for d in ds {
        let (mut strengths, mut works, mut tails, mut dissipated) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for &seed in &seeds {
            let t0 = std::time::Instant::now();
            let r = notched_beam_with(&m, h, d, &packing, seed, loading).expect("beam test");
            println!(
                "d = {d}, seed {seed}: {} particles ({} loading), peak {:.4e} N at {:.3e} m (nominal strength {:.3e} Pa = {:.3} f_t), work of fracture {:.1} J/m^2 ({:.3} G_f; with the tail {:.3} G_f), load at the end {:.3e} N, separated {}, failure bits {:?}, failed area after the peak (ligament, loader, supports, elsewhere) {:.4?} m^2; at the end failed {:.4?}, broken {:.4?} m^2, broken in the notch band projected on the notch plane {:.4} m^2 ({:.3} ligaments), kinetic {:.3} J and elastic {:.3} J of the work {:.3} J at the end, dissipated {:.3} G_f, {:.1} s",
                r.particles,
                r.loaders,
                r.peak.0,
                r.peak.1,
                r.nominal_strength,
                r.nominal_strength / m.tensile_strength(),
                r.work_of_fracture(),
                r.work_of_fracture() / m.fracture_energy(),
                r.work_of_fracture_with_tail() / m.fracture_energy(),
                r.end.1,
                r.separated,
                r.modes,
                r.damage_after_peak,
                r.at_end.failed,
                r.at_end.broken,
                r.at_end.broken_band_projected,
                r.at_end.broken_band_projected / r.ligament,
                r.at_end.kinetic,
                r.at_end.elastic,
                r.work,
                r.dissipated_per_ligament() / m.fracture_energy(),
                t0.elapsed().as_secs_f64()
            );
            strengths.push(r.nominal_strength / m.tensile_strength());
            works.push(r.work_of_fracture() / m.fracture_energy());
            tails.push(r.work_of_fracture_with_tail() / m.fracture_energy());
            dissipated.push(r.dissipated_per_ligament() / m.fracture_energy());
            if std::env::var("BEAM_CURVE").is_ok() {
                for (k, (dl, p)) in r.curve.iter().enumerate() {
                    if k % 10 == 0 {
                        println!("  {dl:.4e} m  {p:.4e} N");
                    }
                }
            }
        }
        let (s, w, t, q) = (
            stats(&strengths),
            stats(&works),
            stats(&tails),
            stats(&dissipated),
        );
        println!(
            "d = {d} over {} seeds: nominal strength mean {:.3} f_t (sd {:.3}, {:.3}-{:.3}), work of fracture to the end mean {:.3} G_f (sd {:.3}, {:.3}-{:.3}), with the tail {:.3} G_f (sd {:.3}), dissipated {:.3} G_f (sd {:.3}, {:.3}-{:.3})",
            seeds.len(), s.0, s.1, s.2, s.3, w.0, w.1, w.2, w.3, t.0, t.1, q.0, q.1, q.2, q.3
        );
    }
}
