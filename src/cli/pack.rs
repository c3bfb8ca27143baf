//! `breakwater pack`: settles a breakwater's blocks and writes the packed state.

use super::worker_threads;
use crate::studies::pack::{pack_or_stop, PackOptions, INTERRUPTED};
use anyhow::{anyhow, Context, Result};
use std::path::{Path, PathBuf};

/// What `pack` is asked to do.
#[derive(clap::Args)]
pub struct PackArgs {
    /// Scene file with a [breakwater] table.
    pub scene: PathBuf,
    /// Output file (default: packed_seed<S>.json beside the scene).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Seed, overriding the scene's (each seed is one realisation's packing).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Largest simulated packing time [s].
    #[arg(long, default_value_t = 20.0)]
    pub max_time: f64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// Packs `scene` (with `seed` overriding its own) and writes the state to `out`; returns the
/// exit code (0 at rest, 3 if the blocks were still moving at `max_time`: the state is
/// written either way).
pub fn execute(args: PackArgs) -> Result<i32> {
    let PackArgs {
        scene,
        out,
        seed,
        max_time,
        threads,
    } = args;
    let scene = scene.as_path();
    if !(max_time.is_finite() && max_time > 0.0) {
        anyhow::bail!("--max-time must be a positive number of seconds (got {max_time})");
    }
    let file = scene.display().to_string();
    let text = std::fs::read_to_string(scene).with_context(|| format!("reading {file}"))?;
    let mut s = crate::scene::parse(&text, &file)?;
    if let Some(seed) = seed {
        if seed != s.seed {
            // The blocks' perturbations come from the seed: expand again with it.
            let mut raw: crate::scene::Scene =
                toml::from_str(&text).map_err(|e| anyhow!("{file}: {e}"))?;
            raw.seed = seed;
            // The load tables (the wave's heights are the breakwater's defaults).
            raw.loads = s.loads.clone();
            if let Some(b) = raw.breakwater.as_mut() {
                b.packed = None;
            }
            crate::scene::expand_breakwater(&mut raw, &file)?;
            s = raw;
        }
    }
    let out = out.unwrap_or_else(|| {
        scene
            .parent()
            .unwrap_or(Path::new("."))
            .join(format!("packed_seed{}.json", s.seed))
    });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(worker_threads(threads)?)
        .build()
        .expect("thread pool");
    let start = std::time::Instant::now();
    // SIGINT / SIGTERM: stop after the current window, write nothing, exit 130.
    let stop = super::stop_on_signals()?;
    let r = match pool.install(|| {
        pack_or_stop(
            &s,
            &file,
            PackOptions {
                max_time,
                ..PackOptions::default()
            },
            Some(&stop),
        )
    }) {
        Ok(r) => r,
        Err(e) if e.starts_with(INTERRUPTED) => {
            eprintln!("{file}: {e}; nothing written");
            return Ok(130);
        }
        Err(e) => return Err(anyhow!("{file}: {e}")),
    };
    let json = serde_json::to_vec_pretty(&r.state).expect("serialises");
    crate::output::csv::write_atomic(&out, &json)
        .with_context(|| format!("writing {}", out.display()))?;
    println!(
        "{}: {} blocks packed in {:.2} s simulated ({} steps, {:.1} s wall); kinetic energy {:.3e} J/kg of block mass ({}); wrote {}",
        file,
        r.state.blocks.len(),
        r.state.time,
        r.steps,
        start.elapsed().as_secs_f64(),
        r.specific_kinetic,
        if r.at_rest { "at rest" } else { "still moving at --max-time" },
        out.display()
    );
    Ok(if r.at_rest { 0 } else { 3 })
}
