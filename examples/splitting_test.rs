//! The Brazilian splitting test (`validation::brazilian`) at several particle sizes: the
//! splitting strength against the uniaxial tensile strength (fib MC2010: f_ct,sp between f_t and
//! f_t / 0.9).
//!
//! MATERIAL='key = value ...' sets keys of the concrete (TOML, as in a scene's
//! `[materials.concrete]`), e.g. `bond_cohesion_factor = 3.0`.
//!
//!     [SPLIT_SEED=S] [SPLIT_DIAMETER=D] [SPLIT_STRIP=b/D] cargo run --release --example splitting_test [-- D1,D2,... [PACKING [V0 [T_END]]]]

use breakwater::validation::brazilian::{splitting_test, ASTM_STRIP};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let ds: Vec<f64> = args.first().map_or(vec![0.015, 0.01], |s| {
        s.split(',')
            .map(|x| x.parse().expect("a diameter"))
            .collect()
    });
    let packing = args.get(1).map_or("random".to_string(), |s| s.clone());
    let v0: f64 = args.get(2).map_or(0.002, |s| s.parse().expect("a speed"));
    let t_end: f64 = args.get(3).map_or(0.05, |s| s.parse().expect("a time"));
    let m = breakwater::validation::material_from_env().unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(2)
    });
    // SPLIT_DIAMETER=D (default 0.15 m; the length stays 0.075 m), SPLIT_STRIP=b/D (default
    // 1/12).
    let dia: f64 = std::env::var("SPLIT_DIAMETER").map_or(0.15, |s| s.parse().expect("a diameter"));
    let strip: f64 = std::env::var("SPLIT_STRIP").map_or(ASTM_STRIP, |s| s.parse().expect("b / D"));
    let len = 0.075;
    println!(
        "disc D = {dia} m, L = {len} m, strips b / D = {strip:.3} (+ d); {packing}; v0 = {v0} m/s each; f_t given {:.4e} Pa",
        m.tensile_strength()
    );
    let seed: u64 = std::env::var("SPLIT_SEED").map_or(1, |s| s.parse().expect("a seed"));
    for d in ds {
        let t0 = std::time::Instant::now();
        let r = splitting_test(&m, dia, len, d, &packing, seed, v0, t_end, strip)
            .expect("splitting test");
        println!(
            "d = {d}, seed {seed}: {} particles, peak {:.4e} N at {:.4e} s, f_ct,sp {:.4e} Pa = {:.3} f_t (f_t / f_ct,sp = {:.3}), split {}, failed bonds {:.1} %, {:.1} s",
            r.particles,
            r.peak_load,
            r.peak_time,
            r.splitting_strength,
            r.splitting_strength / m.tensile_strength(),
            m.tensile_strength() / r.splitting_strength,
            r.split,
            100.0 * r.failed_fraction,
            t0.elapsed().as_secs_f64()
        );
        // The loads at the first failures as 2 P / (pi D L f_t): the centre's crack starts at 1.
        let as_f_t = |p: Option<f64>| {
            p.map_or("none".to_string(), |p| {
                format!(
                    "{:.3} f_t",
                    2.0 * p / (std::f64::consts::PI * dia * len) / m.tensile_strength()
                )
            })
        };
        println!(
            "  first tensile failure in the centre at {}, first failure near a strip at {}",
            as_f_t(r.centre_crack_load),
            as_f_t(r.strip_failure_load)
        );
    }
}
