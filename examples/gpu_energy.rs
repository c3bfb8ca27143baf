//! Development aid: energy (kinetic + gravity) of CPU and GPU runs of a scene side by side.
use breakwater::engine::gpu::GpuEngine;
use breakwater::engine::Engine;
fn energy(m: &breakwater::engine::Model, x: &[[f64; 3]], v: &[[f64; 3]], w: &[[f64; 3]]) -> f64 {
    let mut e = 0.0;
    for (i, p) in m.particles.iter().enumerate() {
        let i_s = 0.4 * p.mass * p.radius * p.radius;
        e += 0.5 * p.mass * (v[i][0].powi(2) + v[i][1].powi(2) + v[i][2].powi(2))
            + 0.5 * i_s * (w[i][0].powi(2) + w[i][1].powi(2) + w[i][2].powi(2))
            + p.mass * 9.81 * x[i][2];
    }
    e
}
fn main() {
    let path = std::env::args().nth(1).expect("scene");
    let steps: u64 = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(2000);
    let s = breakwater::scene::load(std::path::Path::new(&path)).unwrap();
    let m = breakwater::scene::build(&s, &path).unwrap().model;
    let mut c = Engine::<f64>::new(&m).unwrap();
    let mut g = GpuEngine::<f64>::new(&m).unwrap();
    for k in 0..20 {
        for _ in 0..steps / 20 {
            c.step().unwrap();
        }
        g.steps(steps / 20).unwrap();
        let st = c.state();
        let gs = g.read_state();
        println!(
            "{k:>3} t {:.4e}/{:.4e}  E cpu {:.6e} gpu {:.6e}  bonds {:?} {:?}",
            c.time(),
            g.time(),
            energy(&m, st.x, st.v, st.w),
            energy(&m, &gs.x, &gs.v, &gs.w),
            c.bond_counts(),
            g.bond_counts()
        );
    }
}
