//! `breakwater run`: a scene file, the built-in default, or a checkpoint, through the one driver.

use super::args::{BackendArg, PrecisionArg};
use super::{print_bodies, worker_threads};
use crate::driver::{run, Precision, RunOptions};
use crate::engine::Backend;
use crate::scene;
use anyhow::{bail, Result};
use std::io::IsTerminal;
use std::path::PathBuf;

/// What `run` is asked to do.
#[derive(clap::Args)]
pub struct RunArgs {
    /// Scene file (TOML).
    pub scene: Option<PathBuf>,
    /// Run the built-in default scene (a small breakwater slice under one Goda wave cycle).
    #[arg(long)]
    pub default: bool,
    /// Floating-point precision (default f64; a restart takes its checkpoint's).
    #[arg(long, value_enum)]
    pub precision: Option<PrecisionArg>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output folder for run.nc, timeseries.csv and summary.json (default "out"; a restart
    /// continues in its checkpoint's folder).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Backend (overrides the scene's `backend`).
    #[arg(long, value_enum)]
    pub backend: Option<BackendArg>,
    /// Write DIR/checkpoint.json every this many simulated seconds.
    #[arg(long)]
    pub checkpoint_every: Option<f64>,
    /// Continue from a checkpoint (its folder is the output folder).
    #[arg(long)]
    pub restart: Option<PathBuf>,
    /// End time (s), overriding the scene's (e.g. to extend a restarted run).
    #[arg(long)]
    pub end: Option<f64>,
    /// A [breakwater] scene: how many realisations (each packed from its own seed).
    #[arg(long, default_value_t = 1)]
    pub realisations: usize,
    /// A [breakwater] scene: the first realisation's seed (default the scene's); the
    /// others take the next seeds.
    #[arg(long)]
    pub seed: Option<u64>,
    /// A [breakwater] scene: realisations run at once, each on threads / jobs worker
    /// threads (default: as many as there are realisations and threads).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Replace an earlier run's outputs in --out (without it such a folder is refused).
    #[arg(long)]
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

    let precision: Option<Precision> = precision.map(Into::into);
    let mut backend: Option<Backend> = backend.map(Into::into);
    // A restart finishes the run that was started: its end, checkpoint interval and threads
    // unless a flag says otherwise.
    let mut carried: Option<crate::driver::RunSettings> = None;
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
            carried = Some(h.settings);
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
    }
    if let Some(c) = checkpoint_every {
        if !(c.is_finite() && c > 0.0) {
            bail!("--checkpoint-every must be a positive time in seconds, got {c}");
        }
    }
    let (end, checkpoint_every, threads) = match carried {
        Some(run) => carry_on(run, end, checkpoint_every, threads)?,
        None => (end, checkpoint_every, worker_threads(threads)?),
    };
    if let Some(t) = end {
        s.time.end = t;
    }
    if let Some(c) = checkpoint_every {
        if c < s.time.output_interval {
            eprintln!(
                "warning: --checkpoint-every {c} s is shorter than time.output_interval ({} s): checkpoints are written at records, so one is written at every record (each a copy of the whole state and of run.nc)",
                s.time.output_interval
            );
        }
    }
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
    let out = restart
        .as_ref()
        .and_then(|ck| ck.parent().map(|p| p.to_path_buf()))
        .unwrap_or(out);
    super::report_estimate(&b, &s.time, s.time.end, threads, backend, Some(&out), 1)?;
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
        Err(e) if e.is_instability() => {
            // Its own exit status: a script can tell a run the detector stopped (outputs
            // kept, a checkpoint of the last good record) from a scene it refused (2).
            eprintln!("error: run stopped: {e}");
            return Ok(3);
        }
        Err(e) => {
            let hint = failure_hint(&e, &out);
            if hint.is_empty() {
                return Err(anyhow::Error::new(e).context("run failed"));
            }
            bail!("run failed: {e}{hint}");
        }
    }

    Ok(0)
}

/// A restart's end, checkpoint interval and threads: each flag given, else the run's own from
/// its checkpoint (threads: at most this machine's). Says what it carries on with.
fn carry_on(
    run: crate::driver::RunSettings,
    end: Option<f64>,
    checkpoint_every: Option<f64>,
    threads: Option<usize>,
) -> Result<(Option<f64>, Option<f64>, usize)> {
    let from = |given: bool| {
        if given {
            "given"
        } else {
            "the run's, from its checkpoint"
        }
    };
    let end_t = end.unwrap_or(run.end);
    let every = checkpoint_every.or(run.checkpoint_every);
    let hw = super::hardware_threads();
    let threads = match threads {
        Some(n) => worker_threads(Some(n))?,
        None if run.threads <= hw => run.threads,
        None => {
            eprintln!(
                "restart: the run had {} threads; this machine runs {hw}, the restart takes {hw}",
                run.threads
            );
            hw
        }
    };
    eprintln!(
        "restart: continues to t = {end_t} s ({}), {} ({}), on {threads} thread(s)",
        from(end.is_some()),
        every.map_or("no periodic checkpoints".to_string(), |c| format!(
            "a checkpoint every {c} s"
        )),
        from(checkpoint_every.is_some()),
    );
    Ok((Some(end_t), every, threads))
}

/// What a failed run leaves to go on with: a full disk named as such (HDF5 says only "HDF
/// error"), and the checkpoint that still stands.
fn failure_hint(e: &crate::driver::RunError, out: &std::path::Path) -> String {
    use crate::driver::RunError;
    if !matches!(e, RunError::Output { .. } | RunError::NetCdf(_)) {
        return String::new();
    }
    let mut hint = String::new();
    if let Some(free) = crate::setup::estimate::free_disk(out) {
        if free < 64e6 {
            hint += &format!(
                " (the disk holding {} has {} free)",
                out.display(),
                crate::setup::estimate::human_bytes(free)
            );
        }
    }
    let ck = out.join("checkpoint.json");
    if crate::driver::checkpoint_header(&ck).is_ok() {
        hint += &format!(
            "; the outputs up to its last checkpoint are kept: make room and continue with: breakwater run --restart {}",
            ck.display()
        );
    }
    hint
}
