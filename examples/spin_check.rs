//! Development aid (the horizon check): a bonded block spinning in free flight with the
//! concrete law; prints bond energy, the energy balance's remainder and the failed bonds.
//!
//!     [SPIN_GPU=1] [SPIN_TIME='elastic_safety = 0.25'] [SPIN_TABLES='[resolution] ...'] \
//!     cargo run --release --example spin_check -- [TYPE] [PARTICLES] [WX] [WY] [WZ] [REVOLUTIONS]
//!
//! TYPE is a tetrapod type (0.5t, 5t, 80t) or `bar:L,B,D`, a box L x B x B of particles D across.
use breakwater::engine::Backend;
use breakwater::validation::spin::spin_run;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let s = |k: usize, d: &str| a.get(k).cloned().unwrap_or(d.to_string());
    let f = |k: usize, d: f64| a.get(k).map(|s| s.parse().unwrap()).unwrap_or(d);
    let (ty, n) = (s(1, "0.5t"), s(2, "100"));
    let w = [f(3, 0.0), f(4, 0.0), f(5, 20.0)];
    let revs = f(6, 10.0);
    let om = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    let t_end = revs * 2.0 * std::f64::consts::PI / om;
    // TYPE "bar:L,B,D" is a box of L x B x B of particles D across (N ignored).
    let body = if let Some(b) = ty.strip_prefix("bar:") {
        let v: Vec<f64> = b.split(',').map(|x| x.parse().unwrap()).collect();
        format!(
            "shape = \"plate\"\nsize = [{}, {}, {}]\ndiameter = {}\nposition = [0.0, 0.0, 0.0]",
            v[0], v[1], v[1], v[2]
        )
    } else {
        format!(
            "shape = \"tetrapod\"\ntype = \"{ty}\"\nparticles = {n}\nposition = [0.0, 0.0, 0.0]"
        )
    };
    let t0 = std::time::Instant::now();
    let r = spin_run::<f64>(
        &format!(
            "[time]\n{}\n{}",
            std::env::var("SPIN_TIME").unwrap_or_default(),
            std::env::var("SPIN_TABLES").unwrap_or_default()
        ),
        &body,
        w,
        t_end,
        20,
        if std::env::var("SPIN_GPU").is_ok() {
            Backend::Gpu
        } else {
            Backend::Cpu
        },
    )
    .unwrap();
    for x in &r.records {
        println!(
            "t {:.3} s: bond {:.4e} J, remainder {:+.3e} J ({:+.2e} of KE0), failed {:?}",
            x.time,
            x.bond_elastic,
            x.remainder,
            x.remainder / r.kinetic0,
            x.failed
        );
    }
    println!(
        "KE0 {:.4e} J, {} steps, wall {:.1} s",
        r.kinetic0,
        r.steps,
        t0.elapsed().as_secs_f64()
    );
}
