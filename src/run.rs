//! Running a scene to its end time: the driver behind `breakwater run`.

use crate::engine::gpu::{GpuEngine, GpuError, GpuReal};
use crate::engine::{Backend, Energy, Engine, EngineError, RunStats};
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
    /// Backend.
    pub backend: Backend,
}

/// Errors of a run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The engine stopped.
    #[error(transparent)]
    Engine(#[from] EngineError),
    /// The GPU backend stopped or could not start.
    #[error(transparent)]
    Gpu(#[from] GpuError),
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
    pool.install(|| match (opts.backend, opts.precision) {
        (Backend::Cpu, Precision::F64) => run_typed::<f64>(scene, built, opts),
        (Backend::Cpu, Precision::F32) => run_typed::<f32>(scene, built, opts),
        (Backend::Gpu, Precision::F64) => run_gpu::<f64>(scene, built, opts),
        (Backend::Gpu, Precision::F32) => run_gpu::<f32>(scene, built, opts),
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
        bond_elastic: Some(en.bond_elastic),
        contact_elastic: Some(en.contact_elastic),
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
    let mut csv = open_outputs(opts)?;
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
        true,
    );
    write_summary(opts, &summary)?;
    Ok(summary)
}

/// Output folder and CSV writer, created if asked for.
fn open_outputs(opts: &RunOptions) -> Result<Option<CsvSeries>, RunError> {
    match &opts.out {
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(|source| RunError::Output {
                path: dir.display().to_string(),
                source,
            })?;
            Ok(Some(CsvSeries::new(&dir.join("timeseries.csv"))))
        }
        None => Ok(None),
    }
}

/// A time-series row from state read back from the GPU: kinetic energy from the half-step
/// velocities, gravity; the elastic terms are not computed on the GPU (left empty).
fn gpu_row<T: GpuReal>(built: &Built, g: &GpuEngine<T>, gravity: [f64; 3]) -> (Row, Energy) {
    let s = g.read_state();
    let (mut ke, mut pe, mut mz, mut m, mut vmax) = (0.0, 0.0, 0.0, 0.0, 0.0f64);
    for (i, p) in built.model.particles.iter().enumerate() {
        let x = s.x[i].map(|c| c.f64());
        let v = s.v[i].map(|c| c.f64());
        let w = s.w[i].map(|c| c.f64());
        let speed2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        vmax = vmax.max(speed2.sqrt());
        mz += p.mass * x[2];
        m += p.mass;
        if !p.fixed {
            let inertia = 0.4 * p.mass * p.radius * p.radius;
            ke += 0.5 * p.mass * speed2 + 0.5 * inertia * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
            pe -= p.mass * (gravity[0] * x[0] + gravity[1] * x[1] + gravity[2] * x[2]);
        }
    }
    let c = g.counters();
    let row = Row {
        time: c.time,
        dt: c.dt,
        kinetic: ke,
        gravity: pe,
        bond_elastic: None,
        contact_elastic: None,
        external_work: 0.0,
        failed: c.failed,
        broken: c.broken,
        max_speed: vmax,
        mean_z: mz / m,
    };
    let en = Energy {
        time: c.time,
        kinetic: ke,
        gravity: pe,
        ..Default::default()
    };
    (row, en)
}

fn run_gpu<T: GpuReal>(
    scene: &Scene,
    built: &Built,
    opts: &RunOptions,
) -> Result<Summary, RunError> {
    let mut g = GpuEngine::<T>::new(&built.model)?;
    eprintln!(
        "GPU adapter: {} ({:?})",
        g.adapter().name,
        g.adapter().device_type
    );
    let mut csv = open_outputs(opts)?;
    let gravity = if built.model.effects.gravity {
        built.model.gravity
    } else {
        [0.0; 3]
    };
    let end = scene.time.end;
    let interval = scene.time.output_interval;
    let n_out = (end / interval).ceil() as u64;
    let t0 = std::time::Instant::now();
    let mut e_start = None;
    let mut e_last = Energy::default();
    for k in 0..=n_out {
        let t = (k as f64 * interval).min(end);
        g.advance_to(t)?;
        let (row, en) = gpu_row(built, &g, gravity);
        e_start.get_or_insert(en);
        e_last = en;
        if let Some(c) = csv.as_mut() {
            c.push(&row);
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
        if t >= end {
            break;
        }
    }
    let c = g.counters();
    let names = [
        "Elastic", "Tensile", "Contact", "Maximum", "Fixed", "Landing",
    ];
    let stats = RunStats {
        steps: c.steps,
        dt_min: c.dt_min,
        dt_max: c.dt_max,
        limited_by: names
            .iter()
            .zip(c.limited_by)
            .filter(|(_, v)| *v > 0)
            .map(|(n, v)| (n.to_string(), v))
            .collect(),
        fixed_dt_violations: c.fixed_dt_violations,
        grid_rebuilds: c.steps,
    };
    let timers = crate::engine::StageTimers {
        force_particles: t0.elapsed(),
        steps: c.steps,
        ..Default::default()
    };
    let status: Vec<u8> = g.read_state().bond_status;
    let mut modes = [0usize; 4];
    for st in status {
        for (k, bit) in [1u8, 2, 4, 8].iter().enumerate() {
            if st & bit != 0 {
                modes[k] += 1;
            }
        }
    }
    let summary = Summary::new(
        &scene.title,
        &format!("{} on GPU", T::NAME),
        1,
        g.n_particles(),
        g.n_bonds(),
        &stats,
        e_last.time,
        e_start.unwrap_or_default(),
        e_last,
        g.bond_counts(),
        modes,
        &timers,
        false,
    );
    write_summary(opts, &summary)?;
    Ok(summary)
}

fn write_summary(opts: &RunOptions, summary: &Summary) -> Result<(), RunError> {
    if let Some(dir) = &opts.out {
        let path = dir.join("summary.json");
        let json = serde_json::to_string_pretty(summary).expect("summary serialises");
        crate::output::csv::write_atomic(&path, json.as_bytes()).map_err(|source| {
            RunError::Output {
                path: path.display().to_string(),
                source,
            }
        })?;
    }
    Ok(())
}
