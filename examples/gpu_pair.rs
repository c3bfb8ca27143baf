//! Development aid: two spheres head-on, CPU vs GPU force per step.
use breakwater::engine::gpu::GpuEngine;
use breakwater::engine::Engine;
fn main() {
    let s = breakwater::scene::load(std::path::Path::new("/tmp/hz.toml")).unwrap();
    let m = breakwater::scene::build(&s, "hz").unwrap().model;
    let mut c = Engine::<f64>::new(&m).unwrap();
    let mut g = GpuEngine::<f64>::new(&m).unwrap();
    for k in 0..400 {
        c.step().unwrap();
        g.steps(1).unwrap();
        let gs = g.read_state();
        let cs = c.state();
        if cs.force[0][0] != 0.0 || gs.force[0][0] != 0.0 {
            println!("{k} dt {:.4e} {:.4e} f0 cpu {:.6e} gpu {:.6e} f1 cpu {:.6e} gpu {:.6e} x1 {:.9} {:.9}", c.last_dt().0, g.counters().dt, cs.force[0][0], gs.force[0][0], cs.force[1][0], gs.force[1][0], cs.x[1][0], gs.x[1][0]);
        }
    }
}
