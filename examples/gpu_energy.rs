//! Development aid: the energy terms of CPU and GPU runs of a scene side by side, read through
//! the one engine interface (`Simulator::energy`, which does not advance either engine).
//!
//!     cargo run --release --example gpu_energy -- SCENE.toml [STEPS]
use breakwater::engine::{self, Backend};
fn main() {
    let path = std::env::args().nth(1).expect("scene");
    let steps: u64 = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(2000);
    let s = breakwater::scene::load(std::path::Path::new(&path)).unwrap();
    let m = breakwater::setup::build(&s, &path).unwrap().model;
    let mut sims = [
        engine::build::<f64>(&m, Backend::Cpu).unwrap(),
        engine::build::<f64>(&m, Backend::Gpu).unwrap(),
    ];
    for k in 0..20 {
        for sim in sims.iter_mut() {
            for _ in 0..steps / 20 {
                sim.step().unwrap();
            }
        }
        let e: Vec<_> = sims.iter().map(|s| s.energy().unwrap()).collect();
        println!(
            "{k:>3} t {:.4e}/{:.4e}  E cpu {:.6e} gpu {:.6e}  bonds {:?} {:?}",
            sims[0].time(),
            sims[1].time(),
            e[0].total(),
            e[1].total(),
            sims[0].bond_counts(),
            sims[1].bond_counts()
        );
    }
}
