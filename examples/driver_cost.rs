//! What the one driver costs on top of the steps: the 64-block free fall stepped bare through
//! the `Simulator` interface, then run to the same time through `driver::run`, without output
//! files and with them, records every `T / records`. Interleaved repeats; prints medians with
//! min..max.
//!
//!     cargo run --release --example driver_cost -- [BLOCKS] [STEPS] [RECORDS] [REPEATS]
use breakwater::bench::freefall::freefall_scene;
use breakwater::driver::{run, Precision, RunOptions};
use breakwater::engine::Step;
use breakwater::engine::{Backend, Engine};
use std::time::Instant;

fn median(v: &mut [f64]) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    (v[v.len() / 2], v[0], v[v.len() - 1])
}

fn main() {
    let arg = |k: usize, d: f64| {
        std::env::args()
            .nth(k)
            .map(|s| s.parse().unwrap())
            .unwrap_or(d)
    };
    let (blocks, steps, records, repeats) = (
        arg(1, 64.0) as usize,
        arg(2, 200.0) as u64,
        arg(3, 10.0) as usize,
        arg(4, 3.0) as usize,
    );
    let threads = rayon::current_num_threads();
    let mut scene = freefall_scene(blocks, 700, 0.002, 3.0);
    let built = breakwater::setup::build(&scene, "<freefall>").unwrap();
    // The time the bare engine reaches in `steps` steps; the driver runs to it.
    let mut probe = Engine::<f64>::new(&built.model).unwrap();
    probe.steps(steps).unwrap();
    let t_end = probe.time();
    scene.time.end = t_end;
    scene.time.output_interval = t_end / records as f64;
    scene.time.frame_interval = Some(t_end);
    let (mut bare, mut quiet, mut files) = (vec![], vec![], vec![]);
    let dir = std::env::temp_dir().join(format!("bw-driver-cost-{}", std::process::id()));
    for _ in 0..repeats {
        let mut e = Engine::<f64>::new(&built.model).unwrap();
        let t0 = Instant::now();
        e.advance_to(t_end).unwrap();
        bare.push(t0.elapsed().as_secs_f64());
        for (out, list) in [(None, &mut quiet), (Some(dir.clone()), &mut files)] {
            let opts = RunOptions {
                precision: Precision::F64,
                threads,
                out,
                progress: false,
                backend: Backend::Cpu,
                checkpoint_every: None,
                stop: None,
                scene_text: String::new(),
                scene_file: "<freefall>".into(),
                overwrite: false,
            };
            let t0 = Instant::now();
            let s = run(&scene, &built, &opts).unwrap();
            list.push(t0.elapsed().as_secs_f64());
            assert_eq!(s.simulated_time, t_end);
        }
    }
    let (b, q, f) = (median(&mut bare), median(&mut quiet), median(&mut files));
    println!(
        "{blocks} blocks, {} particles, {threads} thread(s), {} steps to t = {t_end:.4e} s, {} records",
        built.model.particles.len(),
        steps,
        records + 1
    );
    println!(
        "bare advance_to:          {:.4} s ({:.4}..{:.4})",
        b.0, b.1, b.2
    );
    println!(
        "driver, no output files:  {:.4} s ({:.4}..{:.4})",
        q.0, q.1, q.2
    );
    println!(
        "driver, NetCDF/VTK/CSV:   {:.4} s ({:.4}..{:.4})",
        f.0, f.1, f.2
    );
    println!(
        "per record: {:.2} ms without files, {:.2} ms with them; one step {:.2} ms",
        1e3 * (q.0 - b.0) / (records + 1) as f64,
        1e3 * (f.0 - b.0) / (records + 1) as f64,
        1e3 * b.0 / steps as f64
    );
    let _ = std::fs::remove_dir_all(&dir);
}
