//! Running a scene to its end time: the driver behind `breakwater run`.

use crate::engine::{Energy, Engine, EngineError};
use crate::output::csv::{CsvSeries, Row};
use crate::output::summary::Summary;
use crate::real::{dot, Real};
use crate::scene::{Built, Scene};
use std::path::PathBuf;

/// Floating-point precision of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
pub enum Precision {
    /// Double precision (the paper's choice).
    F64,
    /// Single precision.
    F32,
}

/// How to run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Precision.
    pub precision: Precision,
    /// Worker threads (rayon).
    pub threads: usize,
    /// Output folder (created if missing); `None` writes nothing.
    pub out: Option<PathBuf>,
    /// Show a progress bar.
    pub progress: bool,
}

/// Errors of a run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The engine stopped.
    #[error(transparent)]
    Engine(#[from] EngineError),
    /// An output could not be written.
    #[error("output {path}: {source}")]
    Output {
        /// The file or folder.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
}

/// Runs a built scene to its end time.
pub fn run(scene: &Scene, built: &Built, opts: &RunOptions) -> Result<Summary, RunError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .expect("thread pool");
    pool.install(|| match opts.precision {
        Precision::F64 => run_typed::<f64>(scene, built, opts),
        Precision::F32 => run_typed::<f32>(scene, built, opts),
    })
}

/// One row of the time series from the engine and its synchronised energy.
pub fn row_of<T: Real>(e: &Engine<T>, en: &Energy) -> Row {
    let s = e.state();
    let mut max_speed = 0.0f64;
    let (mut mz, mut m) = (0.0, 0.0);
    for i in 0..s.x.len() {
        max_speed = max_speed.max(dot(s.v[i], s.v[i]).f64().sqrt());
        mz += s.mass[i].f64() * s.x[i][2].f64();
        m += s.mass[i].f64();
    }
    let (failed, broken) = e.bond_counts();
    Row {
        time: en.time,
        dt: e.last_dt().0,
        kinetic: en.kinetic,
        gravity: en.gravity,
        bond_elastic: en.bond_elastic,
        contact_elastic: en.contact_elastic,
        external_work: en.external_work,
        failed,
        broken,
        max_speed,
        mean_z: mz / m,
    }
}

fn run_typed<T: Real>(
    scene: &Scene,
    built: &Built,
    opts: &RunOptions,
) -> Result<Summary, RunError> {
    let mut engine = Engine::<T>::new(&built.model)?;
    let mut csv = match &opts.out {
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(|source| RunError::Output {
                path: dir.display().to_string(),
                source,
            })?;
            Some(CsvSeries::new(&dir.join("timeseries.csv")))
        }
        None => None,
    };
    let end = scene.time.end;
    let interval = scene.time.output_interval;
    let n_out = (end / interval).ceil() as u64;
    let bar = if opts.progress {
        let b = indicatif::ProgressBar::new(n_out);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} frames  t = {msg}  ({elapsed} elapsed, eta {eta})",
            )
            .expect("template"),
        );
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let mut e_start = None;
    let mut e_last = Energy::default();
    for k in 0..=n_out {
        let t = (k as f64 * interval).min(end);
        engine.advance_to(t)?;
        let en = engine.step_with_energy()?;
        e_start.get_or_insert(en);
        e_last = en;
        if let Some(c) = csv.as_mut() {
            c.push(&row_of(&engine, &en));
            c.flush().map_err(|source| RunError::Output {
                path: opts
                    .out
                    .as_ref()
                    .expect("csv")
                    .join("timeseries.csv")
                    .display()
                    .to_string(),
                source,
            })?;
        }
        bar.set_position(k);
        bar.set_message(format!("{t:.4} s"));
        if t >= end {
            break;
        }
    }
    bar.finish_and_clear();
    let summary = Summary::new(
        &scene.title,
        T::NAME,
        opts.threads,
        engine.n_particles(),
        engine.n_bonds(),
        engine.stats(),
        e_last.time,
        e_start.unwrap_or_default(),
        e_last,
        engine.bond_counts(),
        engine.failure_modes(),
        engine.timers(),
    );
    if let Some(dir) = &opts.out {
        let path = dir.join("summary.json");
        let json = serde_json::to_string_pretty(&summary).expect("summary serialises");
        crate::output::csv::write_atomic(&path, json.as_bytes()).map_err(|source| {
            RunError::Output {
                path: path.display().to_string(),
                source,
            }
        })?;
    }
    Ok(summary)
}
