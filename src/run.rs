//! Running a scene to its end time: the driver behind `breakwater run`.

use crate::engine::gpu::{GpuEngine, GpuError, GpuReal};
use crate::engine::{Backend, Energy, Engine, EngineError, RunStats};
use crate::output::csv::{CsvSeries, Row};
use crate::output::netcdf::{Frame, NcHeader, NcWriter, SeriesRecord};
use crate::output::summary::Summary;
use crate::output::vtk::{VtkFrame, VtkSeries};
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
    /// Write a checkpoint every this many simulated seconds (CPU backend).
    pub checkpoint_every: Option<f64>,
    /// Set by a signal handler: write a checkpoint, flush outputs and stop.
    pub stop: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    /// The scene file's text and name (kept in outputs and checkpoints).
    pub scene_text: String,
    /// The scene file's name.
    pub scene_file: String,
}

/// A checkpoint: the scene, where the output loop stands, the outputs' progress and the engine's
/// complete state. Written atomically as JSON (floats round-trip exactly).
#[derive(serde::Serialize, serde::Deserialize)]
pub struct Checkpoint<T> {
    /// Format version.
    pub version: u32,
    /// The scene file's text.
    pub scene_text: String,
    /// The scene file's name.
    pub scene_file: String,
    /// Index of the next output time.
    pub next_output: u64,
    /// NetCDF frames and series records written.
    pub nc_frames: usize,
    /// NetCDF series records written.
    pub nc_records: usize,
    /// The CSV so far.
    pub csv_text: String,
    /// Energy at the start of the run.
    pub e_start: Option<Energy>,
    /// Next checkpoint time (None: no periodic checkpoints; JSON has no infinity).
    pub next_checkpoint: Option<f64>,
    /// VTK frames written.
    pub vtk: VtkSeries,
    /// Engine state.
    pub snapshot: crate::engine::snapshot::Snapshot<T>,
}

/// Reads a checkpoint's scene text and precision (to build the scene before the typed load).
pub fn checkpoint_header(path: &std::path::Path) -> Result<(String, String, Precision), String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read checkpoint: {e}", path.display()))?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| format!("{}: not a breakwater checkpoint: {e}", path.display()))?;
    let scene = v["scene_text"]
        .as_str()
        .ok_or_else(|| format!("{}: checkpoint has no scene_text", path.display()))?;
    let file = v["scene_file"].as_str().unwrap_or("<checkpoint>");
    let prec = match v["snapshot"]["precision"].as_str() {
        Some("f64") => Precision::F64,
        Some("f32") => Precision::F32,
        other => {
            return Err(format!(
                "{}: checkpoint precision {other:?} unknown",
                path.display()
            ))
        }
    };
    Ok((scene.to_string(), file.to_string(), prec))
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
    /// Interrupted by a signal; the checkpoint to restart from.
    #[error("interrupted at t = {time:.6e} s; outputs flushed, checkpoint written to {checkpoint}; continue with: breakwater run --restart {checkpoint}")]
    Interrupted {
        /// Simulated time.
        time: f64,
        /// Checkpoint file.
        checkpoint: String,
    },
    /// A NetCDF output failed.
    #[error(transparent)]
    NetCdf(#[from] crate::output::netcdf::NcError),
    /// A checkpoint could not be read.
    #[error("checkpoint: {0}")]
    Checkpoint(String),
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
        (Backend::Cpu, Precision::F64) => run_typed::<f64>(scene, built, opts, None),
        (Backend::Cpu, Precision::F32) => run_typed::<f32>(scene, built, opts, None),
        (Backend::Gpu, Precision::F64) => run_gpu::<f64>(scene, built, opts),
        (Backend::Gpu, Precision::F32) => run_gpu::<f32>(scene, built, opts),
    })
}

/// Continues a run from a checkpoint (CPU backend).
pub fn restart(
    scene: &Scene,
    built: &Built,
    opts: &RunOptions,
    path: &std::path::Path,
) -> Result<Summary, RunError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| RunError::Checkpoint(format!("{}: {e}", path.display())))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .expect("thread pool");
    pool.install(|| match opts.precision {
        Precision::F64 => {
            let c: Checkpoint<f64> = serde_json::from_str(&text)
                .map_err(|e| RunError::Checkpoint(format!("{}: {e}", path.display())))?;
            run_typed::<f64>(scene, built, opts, Some(c))
        }
        Precision::F32 => {
            let c: Checkpoint<f32> = serde_json::from_str(&text)
                .map_err(|e| RunError::Checkpoint(format!("{}: {e}", path.display())))?;
            run_typed::<f32>(scene, built, opts, Some(c))
        }
    })
}

/// A block's particle indices, their initial offsets from its initial centre of mass, and
/// their masses (for the best-fit orientation).
type BlockOffsets = (Vec<usize>, Vec<[f64; 3]>, Vec<f64>);

/// [`BlockOffsets`] of every block.
fn initial_offsets(built: &Built) -> Vec<BlockOffsets> {
    let mut out: Vec<BlockOffsets> = vec![(vec![], vec![], vec![]); built.bodies.len()];
    for (i, p) in built.model.particles.iter().enumerate() {
        let b = &mut out[p.body as usize];
        b.0.push(i);
        b.1.push(p.x);
        b.2.push(p.mass);
    }
    for b in out.iter_mut() {
        let m: f64 = b.2.iter().sum();
        let mut c = [0.0; 3];
        for (x, mi) in b.1.iter().zip(&b.2) {
            for k in 0..3 {
                c[k] += mi * x[k] / m;
            }
        }
        for x in b.1.iter_mut() {
            for k in 0..3 {
                x[k] -= c[k];
            }
        }
    }
    out
}

/// Per-block and whole-structure series values from the current state.
fn series_record<T: Real>(
    dissipated: f64,
    e: &Engine<T>,
    built: &Built,
    en: &Energy,
    offsets: &[BlockOffsets],
) -> SeriesRecord {
    let s = e.state();
    let nb = built.bodies.len();
    let mut m = vec![0.0; nb];
    let mut c = vec![[0.0; 3]; nb];
    let mut p = vec![[0.0; 3]; nb];
    let mut ke = vec![0.0; nb];
    let mut f_ext = [0.0; 3];
    let ext = e.external_forces();
    #[allow(clippy::needless_range_loop)]
    for i in 0..s.x.len() {
        let b = s.body[i] as usize;
        let mi = s.mass[i].f64();
        m[b] += mi;
        let r = s.radius[i].f64();
        let mut v2 = 0.0;
        let mut w2 = 0.0;
        for k in 0..3 {
            c[b][k] += mi * s.x[i][k].f64();
            p[b][k] += mi * s.v[i][k].f64();
            v2 += s.v[i][k].f64().powi(2);
            w2 += s.w[i][k].f64().powi(2);
            f_ext[k] += ext[i][k].f64();
        }
        ke[b] += 0.5 * mi * v2 + 0.5 * 0.4 * mi * r * r * w2;
    }
    let mut failed = vec![0u32; nb];
    let mut broken = vec![0u32; nb];
    for k in 0..s.bond_i.len() {
        let b = s.body[s.bond_i[k] as usize] as usize;
        let st = s.bond_state[k].status;
        failed[b] += (st & crate::physics::bond::status::FAILED != 0) as u32;
        broken[b] += (st & crate::physics::bond::status::BROKEN != 0) as u32;
    }
    SeriesRecord {
        time: en.time,
        dt: e.last_dt().0,
        energy: [
            en.kinetic,
            en.gravity,
            en.bond_elastic,
            en.contact_elastic,
            en.external_work,
            dissipated,
        ],
        external_force: f_ext,
        wall_force: e.wall_forces(),
        block_centroid: (0..nb).map(|b| c[b].map(|x| x / m[b])).collect(),
        block_velocity: (0..nb).map(|b| p[b].map(|x| x / m[b])).collect(),
        block_orientation: offsets
            .iter()
            .enumerate()
            .map(|(b, (idx, a, w))| {
                let cb = c[b].map(|x| x / m[b]);
                let now: Vec<[f64; 3]> = idx
                    .iter()
                    .map(|&i| {
                        [
                            s.x[i][0].f64() - cb[0],
                            s.x[i][1].f64() - cb[1],
                            s.x[i][2].f64() - cb[2],
                        ]
                    })
                    .collect();
                crate::geometry::fit::best_rotation(a, &now, w)
            })
            .collect(),
        block_kinetic: ke,
        block_failed: failed,
        block_broken: broken,
    }
}

fn frame_of<T: Real>(
    e: &Engine<T>,
    w: &mut NcWriter,
    vtk: &mut VtkSeries,
    built: &Built,
) -> Result<(), RunError> {
    let s = e.state();
    let flat = |a: &[[T; 3]]| -> Vec<f64> { a.iter().flat_map(|v| v.map(|c| c.f64())).collect() };
    let (failed, broken) = e.particle_damage();
    let (x, v) = (flat(s.x), flat(s.v));
    w.frame(&Frame {
        time: e.time(),
        x: &x,
        v: &v,
        w: &flat(s.w),
        failed: &failed,
        broken: &broken,
    })?;
    let radius: Vec<f64> = built.model.particles.iter().map(|p| p.radius).collect();
    let block: Vec<u32> = built.model.particles.iter().map(|p| p.body).collect();
    vtk.write(&VtkFrame {
        time: e.time(),
        x: &x,
        v: &v,
        radius: &radius,
        block: &block,
        failed: &failed,
        broken: &broken,
    })
    .map_err(|source| RunError::Output {
        path: "frames.pvd".into(),
        source,
    })?;
    Ok(())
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
    resume: Option<Checkpoint<T>>,
) -> Result<Summary, RunError> {
    let mut engine = Engine::<T>::new(&built.model)?;
    let mut csv = open_outputs(opts)?;
    let end = scene.time.end;
    let interval = scene.time.output_interval;
    let n_out = (end / interval).ceil() as u64;
    let frame_every = (scene.time.frame_interval.unwrap_or(10.0 * interval) / interval)
        .round()
        .max(1.0) as u64;
    let nc_path = opts.out.as_ref().map(|d| d.join("run.nc"));
    let ck_path = opts.out.as_ref().map(|d| d.join("checkpoint.json"));
    let mut k0 = 0;
    let mut e_start = None;
    let mut next_checkpoint = opts.checkpoint_every.unwrap_or(f64::INFINITY);
    let mut nc = match (&nc_path, &resume) {
        (Some(p), Some(c)) => Some(NcWriter::reopen(p, c.nc_frames, c.nc_records)?),
        (Some(p), None) => Some(NcWriter::create(
            p,
            &NcHeader {
                title: scene.title.clone(),
                scene_text: opts.scene_text.clone(),
                seed: scene.seed,
                backend: "cpu".into(),
                precision: T::NAME.into(),
                blocks: built.bodies.iter().map(|b| b.name.clone()).collect(),
                walls: scene
                    .planes
                    .iter()
                    .enumerate()
                    .map(|(k, p)| p.name.clone().unwrap_or_else(|| format!("plane{k}")))
                    .collect(),
                block_id: built.model.particles.iter().map(|p| p.body).collect(),
                radius: built.model.particles.iter().map(|p| p.radius).collect(),
                frames_f32: scene.output.frames_f32,
            },
        )?),
        _ => None,
    };
    let mut vtk = match &opts.out {
        Some(dir) => VtkSeries::new(dir).map_err(|source| RunError::Output {
            path: dir.join("frames").display().to_string(),
            source,
        })?,
        None => VtkSeries::default(),
    };
    if let Some(c) = resume {
        engine.restore(c.snapshot).map_err(RunError::Checkpoint)?;
        vtk.frames = c.vtk.frames;
        k0 = c.next_output;
        e_start = c.e_start;
        next_checkpoint = c.next_checkpoint.unwrap_or(f64::INFINITY);
        if let (Some(dir), Some(_)) = (&opts.out, &csv) {
            csv = Some(CsvSeries::resume(&dir.join("timeseries.csv"), c.csv_text));
        }
    }
    let bar = if opts.progress {
        let b = indicatif::ProgressBar::new(n_out);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} records  t = {msg}  ({elapsed} elapsed, eta {eta})",
            )
            .expect("template"),
        );
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let offsets = initial_offsets(built);
    let never = std::sync::atomic::AtomicBool::new(false);
    let stop = opts.stop.as_deref().unwrap_or(&never);
    let mut e_last = Energy::default();
    let checkpoint = |engine: &Engine<T>,
                      next_output: u64,
                      nc: &Option<NcWriter>,
                      csv: &Option<CsvSeries>,
                      vtk: &VtkSeries,
                      e_start: Option<Energy>,
                      next_checkpoint: f64|
     -> Result<(), RunError> {
        let Some(path) = &ck_path else { return Ok(()) };
        let c = Checkpoint {
            version: 1,
            scene_text: opts.scene_text.clone(),
            scene_file: opts.scene_file.clone(),
            next_output,
            nc_frames: nc.as_ref().map_or(0, |w| w.frames),
            nc_records: nc.as_ref().map_or(0, |w| w.records),
            csv_text: csv
                .as_ref()
                .map(|c| c.text().to_string())
                .unwrap_or_default(),
            e_start,
            next_checkpoint: next_checkpoint.is_finite().then_some(next_checkpoint),
            vtk: vtk.clone(),
            snapshot: engine.snapshot(),
        };
        let json = serde_json::to_vec(&c).expect("checkpoint serialises");
        crate::output::csv::write_atomic(path, &json).map_err(|source| RunError::Output {
            path: path.display().to_string(),
            source,
        })
    };
    for k in k0..=n_out {
        let t = (k as f64 * interval).min(end);
        if !engine.advance_to_or_stop(t, stop)? {
            checkpoint(&engine, k, &nc, &csv, &vtk, e_start, next_checkpoint)?;
            bar.finish_and_clear();
            return Err(RunError::Interrupted {
                time: engine.time(),
                checkpoint: ck_path
                    .as_ref()
                    .map(|p| p.display().to_string())
                    .unwrap_or_else(|| "(no output folder)".into()),
            });
        }
        if let Some(w) = nc.as_mut() {
            if k % frame_every == 0 || t >= end {
                frame_of(&engine, w, &mut vtk, built)?;
            }
        }
        let en = engine.step_with_energy()?;
        e_start.get_or_insert(en);
        e_last = en;
        if let Some(w) = nc.as_mut() {
            let e0 = e_start.expect("set above");
            let dissipated = e0.total() + en.external_work - en.total();
            w.series(&series_record(dissipated, &engine, built, &en, &offsets))?;
        }
        if let Some(c) = csv.as_mut() {
            c.push(&row_of(&engine, &en));
            flush_csv(c, opts)?;
        }
        if t >= next_checkpoint && t < end {
            while next_checkpoint <= t {
                next_checkpoint += opts.checkpoint_every.unwrap_or(f64::INFINITY);
            }
            checkpoint(&engine, k + 1, &nc, &csv, &vtk, e_start, next_checkpoint)?;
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

/// Writes the CSV so far (atomically), naming the file in the error.
fn flush_csv(c: &CsvSeries, opts: &RunOptions) -> Result<(), RunError> {
    c.flush().map_err(|source| RunError::Output {
        path: opts
            .out
            .as_ref()
            .map(|d| d.join("timeseries.csv").display().to_string())
            .unwrap_or_default(),
        source,
    })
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
            flush_csv(c, opts)?;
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
