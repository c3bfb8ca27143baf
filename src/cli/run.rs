//! `breakwater run`: a scene file, the built-in default, or a checkpoint, through the one driver.

use super::{print_bodies, worker_threads};
use crate::driver::{run, Precision, RunOptions};
use crate::engine::Backend;
use crate::scene;
use anyhow::{bail, Result};
use std::io::IsTerminal;
use std::path::PathBuf;

/// What `run` is asked to do.
pub struct RunArgs {
    /// Scene file (TOML).
    pub scene: Option<PathBuf>,
    /// Run the built-in default scene.
    pub default: bool,
    /// Precision (default f64).
    pub precision: Option<Precision>,
    /// Worker threads (default: all cores).
    pub threads: Option<usize>,
    /// Output folder (default "out").
    pub out: Option<PathBuf>,
    /// Backend, overriding the scene's.
    pub backend: Option<Backend>,
    /// Checkpoint interval \[s\] of simulated time.
    pub checkpoint_every: Option<f64>,
    /// Continue from this checkpoint.
    pub restart: Option<PathBuf>,
    /// End time \[s\], overriding the scene's.
    pub end: Option<f64>,
    /// Realisations of a `[breakwater]` scene.
    pub realisations: usize,
    /// The first realisation's seed.
    pub seed: Option<u64>,
    /// Realisations run at once.
    pub jobs: Option<usize>,
    /// Replace an earlier run's outputs in `out`.
    pub overwrite: bool,
}

/// Runs; returns the process exit code (0, or 130 after an interrupt with its checkpoint
/// written).
pub fn execute(args: RunArgs) -> Result<i32> {
    let RunArgs {
        scene,
        default,
        precision,
        threads,
        out,
        backend,
        checkpoint_every,
        restart,
        end,
        realisations,
        seed,
        jobs,
        overwrite,
    } = args;

    let mut backend: Option<Backend> = backend;
    let (mut s, text, file, precision) = match (scene, default, &restart) {
        (Some(p), false, None) => {
            let (s, text) = scene::load_with_text(&p)?;
            (
                s,
                text,
                p.display().to_string(),
                precision.unwrap_or(Precision::F64),
            )
        }
        (None, true, None) => {
            let s = scene::parse(scene::DEFAULT_SCENE, "<built-in default>")?;
            (
                s,
                scene::DEFAULT_SCENE.to_string(),
                "<built-in default>".to_string(),
                precision.unwrap_or(Precision::F64),
            )
        }
        (None, false, Some(ck)) => {
            let h = crate::driver::checkpoint_header(ck).map_err(anyhow::Error::msg)?;
            // What a restart continues is the checkpoint's: a flag that says otherwise is an
            // error, not ignored.
            if let Some(b) = backend {
                if b != h.backend {
                    bail!(
                        "{}: the checkpoint is of the {} backend; a restart continues on it (leave out --backend)",
                        ck.display(),
                        h.backend.name()
                    );
                }
            }
            if let Some(p) = precision {
                if p != h.precision {
                    bail!(
                        "{}: the checkpoint is in {}; a restart continues in it (leave out --precision)",
                        ck.display(),
                        h.precision.name()
                    );
                }
            }
            let folder = ck.parent().map(|p| p.to_path_buf()).unwrap_or_default();
            if let Some(o) = &out {
                let same = |a: &std::path::Path| std::fs::canonicalize(a).ok();
                if same(o).is_none() || same(o) != same(&folder) {
                    bail!(
                        "{}: a restart continues in the checkpoint's folder {}; leave out --out {}",
                        ck.display(),
                        folder.display(),
                        o.display()
                    );
                }
            }
            if overwrite {
                bail!("--overwrite starts a new run; --restart continues one (give one of them)");
            }
            if realisations != 1 || seed.is_some() || jobs.is_some() {
                bail!(
                    "--realisations, --seed and --jobs start a study; --restart continues one run"
                );
            }
            backend = Some(h.backend);
            (
                scene::parse(&h.scene_text, &h.scene_file)?,
                h.scene_text,
                h.scene_file,
                h.precision,
            )
        }
        _ => bail!("give one of: a scene file, --default, or --restart CHECKPOINT"),
    };
    if let Some(t) = end {
        if !(t.is_finite() && t > 0.0) {
            bail!("--end must be a positive time in seconds, got {t}");
        }
        s.time.end = t;
    }
    if let Some(c) = checkpoint_every {
        if !(c.is_finite() && c > 0.0) {
            bail!("--checkpoint-every must be a positive time in seconds, got {c}");
        }
    }
    let threads = worker_threads(threads)?;
    let out = out.unwrap_or_else(|| PathBuf::from("out"));
    let backend = backend.unwrap_or(s.backend);
    // Open the GPU once before anything else: a missing driver or f64 support is reported in
    // a second, not after a breakwater's packing, and leaves no outputs behind.
    if backend == Backend::Gpu {
        crate::engine::gpu::GpuContext::open(precision == Precision::F64)?;
    }
    if s.breakwater.is_some() && restart.is_none() {
        return super::study::execute(super::study::StudyArgs {
            scene: s,
            text,
            file,
            realisations,
            seed,
            jobs,
            overwrite,
            precision,
            threads,
            out,
            backend,
            checkpoint_every,
        });
    }
    if realisations != 1 || seed.is_some() || jobs.is_some() {
        bail!("--realisations, --seed and --jobs are for scenes with a [breakwater] table");
    }
    let b = crate::setup::build(&s, &file)?;
    // SIGINT / SIGTERM: finish the current step, write a checkpoint, flush, exit 130.
    let stop = super::stop_on_signals()?;
    println!("{}", s.title);
    print_bodies(&b);
    super::report_estimate(&b, s.time.end, threads, backend)?;
    let out = restart
        .as_ref()
        .and_then(|ck| ck.parent().map(|p| p.to_path_buf()))
        .unwrap_or(out);
    let opts = RunOptions {
        precision,
        threads,
        out: Some(out.clone()),
        progress: std::io::stderr().is_terminal(),
        backend,
        checkpoint_every,
        stop: Some(stop),
        scene_text: text,
        scene_file: file,

        overwrite,
    };
    let result = match &restart {
        Some(ck) => crate::driver::restart(&s, &b, &opts, ck),
        None => run(&s, &b, &opts),
    };
    match result {
        Ok(summary) => {
            print!("{}", summary.text());
            println!(
                "outputs: {} (run.nc, timeseries.csv, summary.json)",
                out.display()
            );
        }
        Err(e @ crate::driver::RunError::Interrupted { .. }) => {
            eprintln!("{e}");
            return Ok(130);
        }
        Err(e) => return Err(anyhow::Error::new(e).context("run failed")),
    }

    Ok(0)
}
