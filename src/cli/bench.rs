//! `breakwater bench freefall`: the paper's Fig. 4 case timed per stage on the chosen backends.

use super::args::{BackendArg, PrecisionArg};
use crate::bench::freefall::{run_freefall, FreefallResult};
use crate::driver::Precision;
use crate::engine::Backend;
use anyhow::Result;

/// What `bench freefall` is asked to do.
#[derive(clap::Args)]
pub struct FreefallArgs {
    /// Block counts, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "1,8")]
    pub blocks: Vec<usize>,
    /// Timed steps per measurement.
    #[arg(long, default_value_t = 200)]
    pub steps: u64,
    /// Thread counts, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "1")]
    pub threads: Vec<usize>,
    /// Precisions, comma separated.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "f64")]
    pub precision: Vec<PrecisionArg>,
    /// Particles per block.
    #[arg(long, default_value_t = 700)]
    pub particles: usize,
    /// Backends, comma separated; with both, the acceleration rate CPU / GPU is printed
    /// per stage and in total (the paper's Fig. 4).
    #[arg(long, value_enum, value_delimiter = ',', default_value = "cpu")]
    pub backend: Vec<BackendArg>,
    /// Repetitions per measurement; the median is reported with the smallest and largest.
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// Evaluate a wave load (a pressure profile on the blocks' faces seen from upstream,
    /// periodic in time) in every step, to price the load mechanism.
    #[arg(long)]
    pub load: bool,
    /// Fill the blocks with a random packing (`resolution.packing = "random"`) instead of
    /// the FCC lattice, to price it.
    #[arg(long)]
    pub random_packing: bool,
    /// Print JSON lines instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Runs the measurements and prints them (and the acceleration rates with both backends).
pub fn freefall(args: FreefallArgs) -> Result<()> {
    let FreefallArgs {
        blocks,
        steps,
        threads,
        precision,
        particles,
        backend,
        repeat,
        json,
        load,
        random_packing,
    } = args;
    let precision: Vec<Precision> = precision.into_iter().map(Into::into).collect();
    let backend: Vec<Backend> = backend.into_iter().map(Into::into).collect();
    for &t in &threads {
        super::worker_threads(Some(t))?;
    }
    if let Some(n) = blocks.iter().find(|&&n| n == 0 || n > 10_000) {
        anyhow::bail!("--blocks {n}: give 1 to 10000 blocks (the paper's case has up to 64)");
    }
    if particles == 0 {
        anyhow::bail!("--particles must be at least 1 (particles per block)");
    }
    if !(1..=1_000_000).contains(&steps) {
        anyhow::bail!("--steps {steps}: give 1 to 1000000 timed steps");
    }
    if !(1..=100).contains(&repeat) {
        anyhow::bail!("--repeat {repeat}: give 1 to 100 repetitions");
    }

    if !json {
        println!(
                        "{:>4} {:>6} {:>8} {:>8} {:>4} {:>5} {:>10} {:>10} {:>10} {:>10} {:>10} {:>21} {:>12} {:>12} {:>12}",
                        "be", "blocks", "particle", "bonds", "thr", "prec", "Grid[s]", "Force[s]", "Move[s]", "Dt[s]", "wall[s]", "(min..max)", "p-steps/s", "b-steps/s", "b-st/s/thr"
                    );
        println!("(b-steps count the intact bonds of each step; wall is the median total over the repeats)");
    }
    let mut all: Vec<FreefallResult> = Vec::new();
    for &p in &precision {
        for &n in &blocks {
            for &be in &backend {
                let thread_list: Vec<usize> = if be == Backend::Gpu {
                    vec![1]
                } else {
                    threads.clone()
                };
                for &t in &thread_list {
                    let r =
                        run_freefall(be, n, particles, steps, t, p, repeat, load, random_packing)?;
                    if json {
                        println!("{}", serde_json::to_string(&r)?);
                    } else {
                        println!(
                                        "{:>4} {:>6} {:>8} {:>8} {:>4} {:>5} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>21} {:>12.4e} {:>12.4e} {:>12.4e}",
                                        r.backend.name(),
                                        r.blocks,
                                        r.particles,
                                        r.bonds,
                                        r.threads,
                                        r.precision,
                                        r.stage_seconds[0].1,
                                        r.stage_seconds[1].1,
                                        r.stage_seconds[2].1,
                                        r.stage_seconds[3].1,
                                        r.total_seconds,
                                        format!("({:.4}..{:.4})", r.total_min_max.0, r.total_min_max.1),
                                        r.particle_steps_per_s,
                                        r.bond_steps_per_s,
                                        r.bond_steps_per_s_per_thread
                                    );
                    }
                    all.push(r);
                }
            }
        }
    }
    if backend.contains(&Backend::Cpu) && backend.contains(&Backend::Gpu) && !json {
        println!(
            "\nacceleration rate (CPU time / GPU time, CPU with {} thread(s)); GPU: {}",
            threads[0],
            all.iter()
                .find(|r| r.backend == Backend::Gpu)
                .map(|r| r.device.clone())
                .unwrap_or_default()
        );
        println!(
            "{:>6} {:>5} {:>11} {:>15} {:>14} {:>12} {:>8}",
            "blocks",
            "prec",
            "UpdateGrid",
            "ForceParticles",
            "MoveParticles",
            "DetermineDt",
            "total"
        );
        for c in all
            .iter()
            .filter(|r| r.backend == Backend::Cpu && r.threads == threads[0])
        {
            if let Some(g) = all.iter().find(|r| {
                r.backend == Backend::Gpu && r.blocks == c.blocks && r.precision == c.precision
            }) {
                let rate = |k: usize| c.stage_seconds[k].1 / g.stage_seconds[k].1.max(1e-12);
                println!(
                    "{:>6} {:>5} {:>11.2} {:>15.2} {:>14.2} {:>12.2} {:>8.2}",
                    c.blocks,
                    c.precision,
                    rate(0),
                    rate(1),
                    rate(2),
                    rate(3),
                    c.total_seconds / g.total_seconds
                );
            }
        }
    }
    Ok(())
}
