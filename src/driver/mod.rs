//! The one run loop behind `breakwater run` and everything that runs a scene to its end:
//! outputs (NetCDF, VTK, CSV, summary), checkpoint/restart, progress bar and interruption,
//! written once against [`Simulator`] and working on both backends.

use crate::engine::gpu::GpuReal;
use crate::engine::{
    self, guard, Advanced, Backend, BlockFrame, Energy, EngineError, SimSnapshot, Simulator, Until,
};
use crate::output::csv::{CsvSeries, Row};
use crate::output::folder::{Claim, Mode};
use crate::output::netcdf::{Frame, NcHeader, NcWriter, SeriesRecord};
use crate::output::summary::Summary;
use crate::output::vtk::{VtkFrame, VtkSeries};
use crate::real::{dot, Real};
use crate::scene::Scene;
use crate::setup::Built;
use std::path::PathBuf;

pub mod cosim;

/// Floating-point precision of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Precision {
    /// Double precision (the paper's choice).
    F64,
    /// Single precision.
    F32,
}

impl Precision {
    /// "f64" or "f32".
    pub fn name(self) -> &'static str {
        match self {
            Precision::F64 => "f64",
            Precision::F32 => "f32",
        }
    }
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
    /// Write a checkpoint every this many simulated seconds.
    pub checkpoint_every: Option<f64>,
    /// Set by a signal handler: write a checkpoint, flush outputs and stop.
    pub stop: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    /// The scene file's text and name (kept in outputs and checkpoints).
    pub scene_text: String,
    /// The scene file's name.
    pub scene_file: String,
    /// A new run replaces an earlier run's outputs in `out` (else it refuses them).
    pub overwrite: bool,
}

/// A checkpoint: the scene, where the output loop stands, the outputs' progress and the engine's
/// complete state. Written atomically as JSON (floats round-trip exactly).
#[derive(serde::Serialize, serde::Deserialize)]
pub struct Checkpoint<T> {
    /// Format version.
    pub version: u32,
    /// The backend the snapshot is of (a checkpoint restarts on the same backend).
    pub backend: Backend,
    /// Precision of the snapshot ("f64", "f32").
    pub precision: String,
    /// The scene file's text.
    pub scene_text: String,
    /// The scene file's name.
    pub scene_file: String,
    /// FNV-1a of the scene text (hex), to name the scene in messages and compare it.
    pub scene_hash: String,
    /// The run's identity: also in its run.nc (`run_id`), so a restart knows its own files.
    pub run_id: String,
    /// Simulated time of the snapshot \[s\].
    pub time: f64,
    /// Index of the next output time.
    pub next_output: u64,
    /// NetCDF frames and series records written.
    pub nc_frames: usize,
    /// NetCDF series records written.
    pub nc_records: usize,
    /// Co-simulation windows recorded in the NetCDF file.
    #[serde(default)]
    pub nc_windows: usize,
    /// Bytes of timeseries.csv written (synced before the checkpoint).
    pub csv_bytes: u64,
    /// Rows of timeseries.csv written.
    pub csv_rows: u64,
    /// FNV-1a of those bytes.
    pub csv_hash: u64,
    /// Energy at the start of the run.
    pub e_start: Option<Energy>,
    /// Next checkpoint time (None: no periodic checkpoints; JSON has no infinity).
    pub next_checkpoint: Option<f64>,
    /// VTK frames written.
    pub vtk: VtkSeries,
    /// The run's own settings: a restart with no flags carries on with them.
    pub settings: RunSettings,
    /// Engine state.
    pub snapshot: SimSnapshot<T>,
}

/// What a run was asked to do beyond its scene, kept in its checkpoints: a restart finishes
/// the run that was started (to its end, with its checkpoints, on its threads) unless its
/// flags say otherwise.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunSettings {
    /// The end time in force (the scene's, or `--end`) \[s\].
    pub end: f64,
    /// The checkpoint interval \[s\] (None: no periodic checkpoints).
    pub checkpoint_every: Option<f64>,
    /// Worker threads.
    pub threads: usize,
}

/// The checkpoint format this version writes and reads (3: bonds carry their largest tensile
/// opening, the fracture-energy softening's memory; 4: the run's identity, the scene's hash and
/// the CSV's length and hash instead of its text; 5: the run's settings, and a hash of the
/// whole content as its last field).
pub const CHECKPOINT_VERSION: u32 = 5;

/// The field that closes a checkpoint's JSON: FNV-1a (hex) of everything before it, closed
/// with `}`. Any edit of the content (a shifted `snapshot.time`) or damage is refused.
const CONTENT_HASH_FIELD: &str = ",\"content_hash\":\"";

/// A checkpoint's JSON with its content hash as the last field.
pub fn checkpoint_json<T: serde::Serialize>(c: &Checkpoint<T>) -> Vec<u8> {
    let mut json = serde_json::to_vec(c).expect("checkpoint serialises");
    let hash = crate::output::csv::fnv1a(crate::output::csv::FNV_START, &json);
    json.pop(); // the closing brace, now after the hash
    json.extend_from_slice(format!("{CONTENT_HASH_FIELD}{hash:016x}\"}}").as_bytes());
    json
}

/// A checkpoint file's text after its content hash is checked; the message names the file
/// and what is wrong.
pub fn read_checkpoint_text(path: &std::path::Path) -> Result<String, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read checkpoint: {e}", path.display()))?;
    let body = text.trim_end();
    let at = body.rfind(CONTENT_HASH_FIELD).ok_or_else(|| {
        format!(
            "{}: field content_hash: missing (a checkpoint of an older breakwater, or not a checkpoint); it cannot be trusted for a restart",
            path.display()
        )
    })?;
    let stated = body[at + CONTENT_HASH_FIELD.len()..]
        .strip_suffix("\"}")
        .filter(|h| h.len() == 16)
        .and_then(|h| u64::from_str_radix(h, 16).ok());
    let mut content = body.as_bytes()[..at].to_vec();
    content.push(b'}');
    let actual = crate::output::csv::fnv1a(crate::output::csv::FNV_START, &content);
    if stated != Some(actual) {
        return Err(format!(
            "{}: field content_hash: the content does not match its hash (the file was edited or damaged); a restart from it would not continue the run it claims to",
            path.display()
        ));
    }
    Ok(text)
}

/// A new run's identity: the wall-clock time in nanoseconds and the process id (unique on a
/// host; it labels files, it enters no result).
pub fn new_run_id() -> String {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    format!("{nanos:x}-{}", std::process::id())
}

/// The scene text's FNV-1a, hex.
pub fn scene_hash(text: &str) -> String {
    format!(
        "{:016x}",
        crate::output::csv::fnv1a(crate::output::csv::FNV_START, text.as_bytes())
    )
}

/// What a checkpoint says about itself: the scene text and file name, precision and backend
/// (read before the typed load, to build the scene and the engine it needs).
pub struct CheckpointHeader {
    /// The scene file's text.
    pub scene_text: String,
    /// The scene file's name.
    pub scene_file: String,
    /// Precision.
    pub precision: Precision,
    /// Backend.
    pub backend: Backend,
    /// The run's settings (end, checkpoint interval, threads).
    pub settings: RunSettings,
}

/// Reads a checkpoint's header (after checking its content hash).
pub fn checkpoint_header(path: &std::path::Path) -> Result<CheckpointHeader, String> {
    let v: serde_json::Value = match std::fs::read_to_string(path) {
        Ok(text) => serde_json::from_str(&text)
            .map_err(|e| format!("{}: not a breakwater checkpoint: {e}", path.display()))?,
        Err(e) => return Err(format!("{}: cannot read checkpoint: {e}", path.display())),
    };
    // The version first: an older checkpoint is named as such, not as a damaged one.
    if v["version"].as_u64() != Some(CHECKPOINT_VERSION as u64) {
        return Err(format!(
            "{}: checkpoint version {} cannot be read by this breakwater (it reads version {CHECKPOINT_VERSION})",
            path.display(),
            v["version"]
        ));
    }
    read_checkpoint_text(path)?;
    let scene = v["scene_text"]
        .as_str()
        .ok_or_else(|| format!("{}: checkpoint has no scene_text", path.display()))?;
    let settings: RunSettings = serde_json::from_value(v["settings"].clone())
        .map_err(|e| format!("{}: field settings: {e}", path.display()))?;
    let file = v["scene_file"].as_str().unwrap_or("<checkpoint>");
    let precision = match v["precision"].as_str() {
        Some("f64") => Precision::F64,
        Some("f32") => Precision::F32,
        other => {
            return Err(format!(
                "{}: field precision: {other:?} is not one of \"f64\", \"f32\"",
                path.display()
            ))
        }
    };
    let backend = match v["backend"].as_str() {
        Some("cpu") => Backend::Cpu,
        Some("gpu") => Backend::Gpu,
        other => {
            return Err(format!(
                "{}: field backend: {other:?} is not one of \"cpu\", \"gpu\"",
                path.display()
            ))
        }
    };
    Ok(CheckpointHeader {
        scene_text: scene.to_string(),
        scene_file: file.to_string(),
        precision,
        backend,
        settings,
    })
}

/// What an interrupted run tells its user about going on.
fn resume_hint(checkpoint: &Option<String>) -> String {
    match checkpoint {
        Some(c) => format!(
            "outputs flushed, checkpoint written to {c}; continue with: breakwater run --restart {c}"
        ),
        None => "the run wrote no files (a study's run: start it again to repeat it)".into(),
    }
}

/// Errors of a run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The run went numerically unstable (`engine::guard`) and was stopped.
    #[error("{message}; {kept}")]
    Unstable {
        /// What went wrong, where, when and the likely cause.
        message: String,
        /// What the run kept: its outputs and the checkpoint of its last good record.
        kept: String,
    },
    /// A co-simulation partner stopped as unstable (its message).
    #[error("{0}")]
    PartnerUnstable(String),
    /// A record's energy balance shows energy created beyond the bound (`engine::guard`);
    /// the run turns it into [`RunError::Unstable`].
    #[error("the run created {created:.3e} J of energy by t = {time:.6e} s, beyond a tenth of the {scale:.3e} J in play")]
    EnergyCreated {
        /// Time of the record \[s\].
        time: f64,
        /// Energy created \[J\].
        created: f64,
        /// Energy in play \[J\] (`guard::energy_scale`).
        scale: f64,
    },
    /// The engine stopped.
    #[error(transparent)]
    Engine(#[from] EngineError),
    /// Interrupted by a signal; the checkpoint to restart from, if the run had a folder.
    #[error("interrupted at t = {time:.6e} s; {}", resume_hint(checkpoint))]
    Interrupted {
        /// Simulated time.
        time: f64,
        /// Checkpoint file (None: the run wrote no files).
        checkpoint: Option<String>,
    },
    /// A NetCDF output failed.
    #[error(transparent)]
    NetCdf(#[from] crate::output::netcdf::NcError),
    /// A scene (or a scene made from it, e.g. a realisation) is invalid.
    #[error(transparent)]
    Scene(#[from] crate::scene::SceneError),
    /// Options the run cannot take.
    #[error("run options: {0}")]
    Options(String),
    /// A checkpoint could not be read.
    #[error("checkpoint: {0}")]
    Checkpoint(String),
    /// The output folder is another run's, or holds an earlier run's outputs.
    #[error(transparent)]
    Folder(#[from] crate::output::folder::ClaimError),
    /// An output could not be written.
    #[error("output {path}: {cause}")]
    Output {
        /// The file or folder.
        path: String,
        /// The cause (in the message; not a `source`, which would print it twice).
        cause: std::io::Error,
    },
}

/// Runs a built scene to its end time.
pub fn run(scene: &Scene, built: &Built, opts: &RunOptions) -> Result<Summary, RunError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .expect("thread pool");
    pool.install(|| match opts.precision {
        Precision::F64 => run_typed::<f64>(scene, built, opts, None, None),
        Precision::F32 => run_typed::<f32>(scene, built, opts, None, None),
    })
}

/// A study's view of a run beyond the driver's records (a peak force sampled per step, a
/// verdict every millisecond): the engine's one observer trait. With an observer the driver
/// steps one step at a time (on the GPU a read-back per step, if the observer reads the state);
/// without one it advances from record to record. `false` from `after_step` ends the run at
/// that step (its last record and the summary are written as at the end time).
pub use crate::engine::StepObserver;

/// Runs a built scene in f64 with `observer` called after every step (see [`StepObserver`]);
/// the outputs, interruption and summary are those of [`run`].
pub fn run_observed(
    scene: &Scene,
    built: &Built,
    opts: &RunOptions,
    observer: &mut (dyn StepObserver<f64> + Send),
) -> Result<Summary, RunError> {
    if opts.precision != Precision::F64 {
        return Err(RunError::Options(
            "an observed run (a study) runs in f64".into(),
        ));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .expect("thread pool");
    pool.install(move || {
        let observer: &mut dyn StepObserver<f64> = observer;
        run_typed::<f64>(scene, built, opts, None, Some(observer))
    })
}

/// Continues a run from a checkpoint, on the backend and in the precision it was written with.
pub fn restart(
    scene: &Scene,
    built: &Built,
    opts: &RunOptions,
    path: &std::path::Path,
) -> Result<Summary, RunError> {
    let text = read_checkpoint_text(path).map_err(RunError::Checkpoint)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .expect("thread pool");
    pool.install(|| match opts.precision {
        Precision::F64 => {
            let c: Checkpoint<f64> = serde_json::from_str(&text)
                .map_err(|e| RunError::Checkpoint(format!("{}: {e}", path.display())))?;
            run_typed::<f64>(scene, built, opts, Some(c), None)
        }
        Precision::F32 => {
            let c: Checkpoint<f32> = serde_json::from_str(&text)
                .map_err(|e| RunError::Checkpoint(format!("{}: {e}", path.display())))?;
            run_typed::<f32>(scene, built, opts, Some(c), None)
        }
    })
}

/// Per-block and whole-structure series values from the current state; the energy terms are
/// filled in by [`write_record`].
fn series_record<T: Real>(sim: &dyn Simulator<T>, frame: &BlockFrame) -> SeriesRecord {
    let blocks = sim.blocks(frame);
    let mut f_ext = [0.0; 3];
    for f in sim.applied_forces() {
        for k in 0..3 {
            f_ext[k] += f[k];
        }
    }
    SeriesRecord {
        time: sim.time(),
        dt: sim.last_dt().0,
        energy: [0.0; 6],
        external_force: f_ext,
        wall_force: sim.wall_forces(),
        block_centroid: blocks.iter().map(|b| b.centroid).collect(),
        block_velocity: blocks.iter().map(|b| b.velocity).collect(),
        block_orientation: blocks.iter().map(|b| b.orientation).collect(),
        block_kinetic: blocks.iter().map(|b| b.kinetic).collect(),
        block_failed: blocks.iter().map(|b| b.failed).collect(),
        block_broken: blocks.iter().map(|b| b.broken).collect(),
        block_contact_force: blocks.iter().map(|b| b.contact_force).collect(),
    }
}

/// A record whose state parts are taken and whose energy terms are still to come.
struct PendingRecord {
    series: Option<SeriesRecord>,
    row: Option<Row>,
}

/// Completes a record with its energy terms and writes it (NetCDF series, CSV row).
fn write_record(
    r: PendingRecord,
    en: Energy,
    e_start: &mut Option<Energy>,
    e_last: &mut Energy,
    nc: &mut Option<NcWriter>,
    csv: &mut Option<CsvSeries>,
    check_energy: Option<f64>,
) -> Result<(), RunError> {
    let e0 = *e_start.get_or_insert(en);
    *e_last = en;
    // An unstable run creates energy (engine::guard): the record is not written.
    if let Some((created, scale)) =
        check_energy.and_then(|eps| guard::energy_created(&e0, &en, eps))
    {
        return Err(RunError::EnergyCreated {
            time: en.time,
            created,
            scale,
        });
    }
    if let (Some(w), Some(mut series)) = (nc.as_mut(), r.series) {
        let dissipated = e0.total() + en.external_work - en.total();
        series.energy = [
            en.kinetic,
            en.gravity,
            en.bond_elastic,
            en.contact_elastic,
            en.external_work,
            dissipated,
        ];
        w.series(series)?;
    }
    if let (Some(c), Some(mut row)) = (csv.as_mut(), r.row) {
        row.kinetic = en.kinetic;
        row.gravity = en.gravity;
        row.bond_elastic = Some(en.bond_elastic);
        row.contact_elastic = Some(en.contact_elastic);
        row.external_work = en.external_work;
        c.push(&row).map_err(|source| RunError::Output {
            path: c.path().display().to_string(),
            cause: source,
        })?;
    }
    Ok(())
}

fn frame_of<T: Real>(
    sim: &dyn Simulator<T>,
    w: &mut NcWriter,
    vtk: &mut VtkSeries,
    built: &Built,
) -> Result<(), RunError> {
    let s = sim.state();
    let flat = |a: &[[T; 3]]| -> Vec<f64> { a.iter().flat_map(|v| v.map(|c| c.f64())).collect() };
    let (failed, broken) = engine::blocks::particle_damage(&s);
    let cracks = engine::cracks::bond_cracks(&s, &built.model);
    let (x, v) = (flat(&s.x), flat(&s.v));
    w.frame(&Frame {
        time: sim.time(),
        x: &x,
        v: &v,
        w: &flat(&s.w),
        failed: &failed,
        broken: &broken,
        cracks: &cracks,
    })?;
    let radius: Vec<f64> = built.model.particles.iter().map(|p| p.radius).collect();
    let block: Vec<u32> = built.model.particles.iter().map(|p| p.body).collect();
    vtk.write(&VtkFrame {
        time: sim.time(),
        x: &x,
        v: &v,
        radius: &radius,
        block: &block,
        failed: &failed,
        broken: &broken,
        cracks: &cracks,
    })
    .map_err(|source| RunError::Output {
        path: "frames.pvd".into(),
        cause: source,
    })?;
    Ok(())
}

/// One row of the time series from the engine's current state; the energy terms are filled in
/// by `write_record`.
pub fn row_of<T: Real>(sim: &dyn Simulator<T>) -> Row {
    let s = sim.state();
    let mut max_speed = 0.0f64;
    let (mut mz, mut m) = (0.0, 0.0);
    for i in 0..s.x.len() {
        max_speed = max_speed.max(dot(s.v[i], s.v[i]).f64().sqrt());
        mz += s.mass[i].f64() * s.x[i][2].f64();
        m += s.mass[i].f64();
    }
    let (failed, broken) = sim.bond_counts();
    Row {
        time: sim.time(),
        dt: sim.last_dt().0,
        kinetic: 0.0,
        gravity: 0.0,
        bond_elastic: None,
        contact_elastic: None,
        external_work: 0.0,
        failed,
        broken,
        max_speed,
        mean_z: mz / m,
    }
}

/// The output times of a scene: every `output_interval` from 0, and the end time exactly (the
/// last interval may be shorter). Computed one at a time, never held as a list: a tiny
/// interval is a long run (refused by its estimate), not an allocation of gigabytes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutputTimes {
    end: f64,
    interval: f64,
    len: u64,
}

/// More records than this cannot be written by any run (at ~100 bytes each they are 100 TB;
/// their count also stops being exact in the f64 the times are computed in).
pub const MAX_RECORDS: f64 = 1e12;

impl OutputTimes {
    /// The records of a run to `end` every `interval` (both positive and finite); `None` when
    /// they are more than [`MAX_RECORDS`].
    pub fn new(end: f64, interval: f64) -> Option<Self> {
        let n = (end / interval).ceil();
        if !(n.is_finite() && n <= MAX_RECORDS && end > 0.0 && interval > 0.0) {
            return None;
        }
        let n = (n as u64).max(1);
        // The last record is the end time itself, not (n - 1) * interval rounded below it.
        let last_regular = ((n - 1) as f64 * interval).min(end);
        let len = if crate::engine::reached(last_regular, end) {
            n
        } else {
            n + 1
        };
        Some(OutputTimes { end, interval, len })
    }

    /// How many records: the regular ones and the end.
    pub fn len(&self) -> usize {
        self.len as usize
    }

    /// Never empty (the end is always a record); for clippy's `len_without_is_empty`.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The `k`-th output time.
    pub fn get(&self, k: usize) -> f64 {
        if k as u64 + 1 >= self.len {
            self.end
        } else {
            (k as f64 * self.interval).min(self.end)
        }
    }

    /// The times from record `k0` on.
    pub fn from(self, k0: usize) -> impl Iterator<Item = (usize, f64)> {
        (k0..self.len()).map(move |k| (k, self.get(k)))
    }
}

/// The output times as a list (tests and small scenes; a run iterates [`OutputTimes`]).
pub fn output_times(end: f64, interval: f64) -> Vec<f64> {
    OutputTimes::new(end, interval)
        .map(|t| t.from(0).map(|(_, t)| t).collect())
        .unwrap_or_default()
}

/// The first checkpoint time after `t` on the grid of `every` (0, every, 2 every, ...), in
/// closed form: a loop adding `every` until it passes `t` never ends where `every` is below
/// the spacing of the floats near `t` (`--checkpoint-every 1e-300`). Where the grid is finer
/// than that spacing the next checkpoint is the next float after `t`, that is, at the next
/// record.
pub fn next_checkpoint_after(t: f64, every: f64) -> f64 {
    if !(every.is_finite() && every > 0.0) {
        return f64::INFINITY;
    }
    let next = ((t / every).floor() + 1.0) * every;
    if next > t {
        next
    } else {
        t.next_up()
    }
}

/// Replaces the engine's loads by those of the load models `active` at the current positions
/// (their tributary areas made from them).
pub fn refresh_loads<T: Real>(
    sim: &mut dyn Simulator<T>,
    active: &[&dyn crate::loads::model::ActiveLoad],
) -> Result<(), EngineError> {
    let loads = loads_now(sim, active);
    sim.clear_loads();
    for load in loads {
        sim.add_load(load)?;
    }
    Ok(())
}

/// The loads of the load models `active` at the engine's current positions.
pub fn loads_now<T: Real>(
    sim: &dyn Simulator<T>,
    active: &[&dyn crate::loads::model::ActiveLoad],
) -> Vec<crate::loads::SurfaceLoad> {
    let st = sim.state();
    let x: Vec<[f64; 3]> = st.x.iter().map(|p| p.map(|c| c.f64())).collect();
    let r: Vec<f64> = st.radius.iter().map(|r| r.f64()).collect();
    active.iter().flat_map(|l| l.loads(&x, &r)).collect()
}

fn run_typed<T: GpuReal>(
    scene: &Scene,
    built: &Built,
    opts: &RunOptions,
    resume: Option<Checkpoint<T>>,
    mut observer: Option<&mut dyn StepObserver<T>>,
) -> Result<Summary, RunError> {
    // The folder is this run's from before anything in it is opened until every return.
    let _claim = match &opts.out {
        Some(dir) => Some(Claim::take(dir, claim_mode(opts, resume.is_some()))?),
        None => None,
    };
    if let Some(c) = &scene.cosim {
        let refuse = |m: &str| Err(RunError::Options(format!("[cosim]: {m}")));
        // The DEM's state is the checkpoint's, the built-in wave's is its time, and an
        // OpenFOAM case restarts from its fields at the checkpoint's time; an FMU's state is
        // in neither.
        let tables = c.partner_tables().map_err(|(_, m)| RunError::Options(m))?;
        for (what, why) in tables.iter().filter_map(|(m, _)| m.not_restartable()) {
            if resume.is_some() {
                return refuse(&format!("a co-simulation run with {what} cannot resume from a checkpoint ({why}); run it again from the start"));
            }
            if opts.checkpoint_every.is_some() {
                return refuse(&format!("a co-simulation run with {what} writes no checkpoints (it cannot resume from one); leave out --checkpoint-every"));
            }
        }
        if let Some(every) = opts.checkpoint_every {
            if !crate::cosim::is_multiple(every, c.window) {
                return refuse(&format!(
                    "--checkpoint-every ({every} s) must be a multiple of the coupling window ({} s): the fluid writes its fields for a restart at window ends",
                    c.window
                ));
            }
        }
    }
    let mut sim = engine::build::<T>(&built.model, opts.backend)?;
    if opts.backend == Backend::Gpu {
        eprintln!("GPU adapter: {}", sim.device());
    }
    // The load models applied by the run itself: all but a table the DEM partner of a
    // co-simulation takes over (the wave, whose profile it takes from its partners).
    let taken = scene
        .cosim
        .as_ref()
        .map(|c| c.tables_taken())
        .unwrap_or_default();
    let direct_loads: Vec<&dyn crate::loads::model::ActiveLoad> = built
        .loads
        .iter()
        .map(|l| &**l)
        .filter(|l| !taken.contains(&l.table()))
        .collect();
    let end = scene.time.end;
    let interval = scene.time.output_interval;
    let times = OutputTimes::new(end, interval).ok_or_else(|| {
        RunError::Options(format!(
            "time.output_interval {interval} s to time.end {end} s gives more than {MAX_RECORDS:.0e} records, more than any run can write"
        ))
    })?;
    if let Some(c) = &resume {
        verify_checkpoint(c, scene, built, opts, times.len())?;
    }
    let run_id = resume
        .as_ref()
        .map_or_else(new_run_id, |c| c.run_id.clone());
    let frame_every = (scene.time.frame_interval.unwrap_or(10.0 * interval) / interval)
        .round()
        .max(1.0) as usize;
    let nc_path = opts.out.as_ref().map(|d| d.join("run.nc"));
    let ck_path = opts.out.as_ref().map(|d| d.join("checkpoint.json"));
    let mut k0 = 0;
    let mut restored_loop = None;
    let mut e_start = None;
    let mut next_checkpoint = opts.checkpoint_every.unwrap_or(f64::INFINITY);
    // A restart's engine state first (it checks its arrays), then its files.
    let resumed = resume.is_some();
    let mut restored = None;
    if let Some(c) = resume {
        sim.restore(c.snapshot)?;
        restored = Some((
            c.nc_frames,
            c.nc_records,
            c.csv_bytes,
            c.csv_rows,
            c.csv_hash,
            c.nc_windows,
        ));
        restored_loop = Some((c.vtk, c.next_output, c.e_start, c.next_checkpoint));
    }
    let mut csv = match (&opts.out, restored) {
        (Some(dir), Some((_, _, bytes, rows, hash, _))) => {
            let p = dir.join("timeseries.csv");
            Some(
                CsvSeries::resume(&p, bytes, rows, hash).map_err(|source| RunError::Output {
                    path: p.display().to_string(),
                    cause: source,
                })?,
            )
        }
        _ => open_outputs(opts)?,
    };
    let mut nc = match (&nc_path, restored) {
        (Some(p), Some((frames, records, ..))) => Some(NcWriter::resume(p, frames, records)?),
        (Some(p), None) => Some(NcWriter::create(
            p,
            &NcHeader {
                title: scene.title.clone(),
                scene_text: opts.scene_text.clone(),
                seed: scene.seed,
                backend: opts.backend.name().into(),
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
                run_id: run_id.clone(),
            },
        )?),
        _ => None,
    };
    let mut vtk = match &opts.out {
        Some(dir) => VtkSeries::new(dir).map_err(|source| RunError::Output {
            path: dir.join("frames").display().to_string(),
            cause: source,
        })?,
        None => VtkSeries::default(),
    };
    if let Some((v, next_output, e0, next_ck)) = restored_loop {
        vtk.frames = v.frames;
        k0 = next_output as usize;
        e_start = e0;
        next_checkpoint = next_ck.unwrap_or(f64::INFINITY);
    }
    let bar = if opts.progress {
        let b = indicatif::ProgressBar::new(times.len() as u64 - 1);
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
    let frame = BlockFrame::new(&built.model, built.bodies.len());
    // A restored snapshot carries its loads (the areas of its last record).
    if !direct_loads.is_empty() && !resumed {
        refresh_loads(&mut *sim, &direct_loads)?;
    }
    // A co-simulation's master takes the engine into its DEM partner.
    let mut stepper = match &scene.cosim {
        Some(c) => {
            // The observer goes with the engine into the DEM partner, for the run.
            let mut run = cosim::build(scene, built, c, opts, resumed, sim, observer.take())?;
            // The partner keeps the scene's own loads next to its wave loads.
            if !direct_loads.is_empty() {
                let loads = loads_now(&*run.sim_mut(), &direct_loads);
                run.set_scene_loads(loads)?;
            }
            if let Some(w) = nc.as_mut() {
                match restored {
                    Some((.., windows)) => w.resume_exchange(&run.signals(), windows),
                    None => {
                        w.define_exchange(&run.signals())?;
                        w.exchange(0.0, run.exchanged_now())?;
                    }
                }
            }
            Stepper::Cosim(run)
        }
        None => Stepper::Direct(sim),
    };
    let never = std::sync::atomic::AtomicBool::new(false);
    let stop = opts.stop.as_deref().unwrap_or(&never);
    let mut e_last = Energy::default();
    // A state the run can continue from, with the outputs' progress at it.
    let resumable = |sim: &dyn Simulator<T>,
                     next_output: usize,
                     nc: &Option<NcWriter>,
                     csv: &Option<CsvSeries>,
                     vtk: &VtkSeries,
                     e_start: Option<Energy>,
                     next_checkpoint: f64|
     -> Checkpoint<T> {
        Checkpoint {
            version: CHECKPOINT_VERSION,
            backend: sim.backend(),
            precision: T::NAME.into(),
            scene_text: opts.scene_text.clone(),
            scene_file: opts.scene_file.clone(),
            scene_hash: scene_hash(&opts.scene_text),
            run_id: run_id.clone(),
            time: sim.time(),
            next_output: next_output as u64,
            nc_frames: nc.as_ref().map_or(0, |w| w.frames),
            nc_records: nc.as_ref().map_or(0, |w| w.records),
            nc_windows: nc.as_ref().map_or(0, |w| w.windows),
            csv_bytes: csv.as_ref().map_or(0, |c| c.bytes()),
            csv_rows: csv.as_ref().map_or(0, |c| c.rows()),
            csv_hash: csv.as_ref().map_or(0, |c| c.hash()),
            e_start,
            next_checkpoint: next_checkpoint.is_finite().then_some(next_checkpoint),
            vtk: vtk.clone(),
            settings: RunSettings {
                end: scene.time.end,
                checkpoint_every: opts.checkpoint_every,
                threads: opts.threads,
            },
            snapshot: sim.snapshot(),
        }
    };
    let write_checkpoint = |c: &Checkpoint<T>,
                            nc: &mut Option<NcWriter>,
                            csv: &mut Option<CsvSeries>|
     -> Result<(), RunError> {
        let Some(path) = &ck_path else { return Ok(()) };
        // The outputs on the disk first: the checkpoint never names more than they hold.
        if let Some(c) = csv.as_mut() {
            flush_csv(c)?;
        }
        if let Some(w) = nc.as_mut() {
            w.keep_checkpoint_copy()?;
        }
        let json = checkpoint_json(c);
        crate::output::csv::write_atomic(path, &json).map_err(|source| RunError::Output {
            path: path.display().to_string(),
            cause: source,
        })
    };
    let checkpoint = |sim: &dyn Simulator<T>,
                      next_output: usize,
                      nc: &mut Option<NcWriter>,
                      csv: &mut Option<CsvSeries>,
                      vtk: &VtkSeries,
                      e_start: Option<Energy>,
                      next_checkpoint: f64|
     -> Result<(), RunError> {
        if ck_path.is_none() {
            return Ok(());
        }
        let c = resumable(sim, next_output, nc, csv, vtk, e_start, next_checkpoint);
        write_checkpoint(&c, nc, csv)
    };
    let mut ended = false;
    let mut pending: Option<PendingRecord> = None;
    // What the records cost (the summary's `records`): their own work, timed here.
    let loop_start = std::time::Instant::now();
    let mut record_time = std::time::Duration::ZERO;
    let mut records_written = 0u64;
    // The state a run that goes unstable leaves in its checkpoint.
    let mut last_good = LastGood::default();
    let keep_good = ck_path.is_some() && scene.cosim.is_none();
    let eps = if T::NAME == "f32" {
        f32::EPSILON as f64
    } else {
        f64::EPSILON
    };
    let outcome = (|| -> Result<(), RunError> {
        for (k, t) in times.from(k0) {
            // An interrupt is honoured at every record too, also where a window takes no step.
            let interrupted = stop.load(std::sync::atomic::Ordering::Relaxed);
            let reached = match (&mut stepper, observer.as_deref_mut()) {
                _ if interrupted => false,
                (Stepper::Cosim(c), _) => {
                    let go_on = c.advance_to(t, stop, &mut nc)?;
                    ended |= c.ended();
                    go_on
                }
                (Stepper::Direct(sim), obs) => {
                    match engine::advance(&mut **sim, Until::Time(t), stop, obs)? {
                        Advanced::Reached => true,
                        Advanced::Stopped => false,
                        Advanced::Ended => {
                            ended = true;
                            true
                        }
                    }
                }
            };
            // Work the partners did on the particles (a moved wall's), for the energy books.
            let coupled = matches!(stepper, Stepper::Cosim(_));
            let coupled_work = stepper.coupled_work();
            let mut sim = stepper.sim();
            // The previous record's energy: from this window's first step, or, if the window took
            // no step (an interrupt at once), read now at the record's own time.
            if let Some(record) = pending.take() {
                let t0 = std::time::Instant::now();
                let en = match sim.take_deferred_energy() {
                    Some(en) => en,
                    None => sim.energy()?,
                };
                write_record(
                    record,
                    en,
                    &mut e_start,
                    &mut e_last,
                    &mut nc,
                    &mut csv,
                    Some(eps),
                )?;
                record_time += t0.elapsed();
                records_written += 1;
                last_good.passed();
            }
            if !reached {
                let cosim = coupled;
                if cosim {
                    // No checkpoint now (a fluid partner has no fields at this time): the outputs
                    // so far are kept, flushed; the last periodic checkpoint, if any, stands.
                    if let Some(c) = csv.as_mut() {
                        flush_csv(c)?;
                    }
                    if let Some(w) = nc.as_mut() {
                        w.sync()?;
                    }
                } else {
                    checkpoint(&*sim, k, &mut nc, &mut csv, &vtk, e_start, next_checkpoint)?;
                }
                bar.finish_and_clear();
                return Err(RunError::Interrupted {
                    time: sim.time(),
                    checkpoint: ck_path
                        .as_ref()
                        .filter(|p| !cosim || p.exists())
                        .map(|p| p.display().to_string()),
                });
            }
            let last = k + 1 == times.len() || ended;
            if keep_good {
                // Before this record's frame: a restart from it writes the record again. (Its
                // copy of the state is part of what the records cost.)
                let t0 = std::time::Instant::now();
                last_good.taken(resumable(
                    &*sim,
                    k,
                    &nc,
                    &csv,
                    &vtk,
                    e_start,
                    next_checkpoint,
                ));
                record_time += t0.elapsed();
            }
            if let Some(w) = nc.as_mut() {
                if k % frame_every == 0 || last {
                    frame_of(&*sim, w, &mut vtk, built)?;
                }
            }
            // The record's state parts are taken now, at t; its energy terms are those of t too:
            // on the CPU the next window's first step evaluates them at its start (for the cost of
            // one energy pass, no copy of the state); at the last record, before a checkpoint, and
            // on the GPU they are read without stepping (`Query::energy`, on a copy).
            let t0 = std::time::Instant::now();
            let record = PendingRecord {
                series: nc.is_some().then(|| series_record(&*sim, &frame)),
                row: csv.as_ref().map(|_| row_of(&*sim)),
            };
            let checkpoint_due = t >= next_checkpoint && !last;
            // (A co-simulation's energy is read now: the next window may move a wall first.)
            if sim.can_defer_energy() && !last && !checkpoint_due && !coupled {
                sim.defer_energy();
                pending = Some(record);
            } else {
                let mut en = sim.energy()?;
                en.external_work += coupled_work;
                write_record(
                    record,
                    en,
                    &mut e_start,
                    &mut e_last,
                    &mut nc,
                    &mut csv,
                    Some(eps),
                )?;
                records_written += 1;
                last_good.passed();
            }
            record_time += t0.elapsed();
            if checkpoint_due {
                next_checkpoint =
                    next_checkpoint_after(t, opts.checkpoint_every.unwrap_or(f64::INFINITY));
                checkpoint(
                    &*sim,
                    k + 1,
                    &mut nc,
                    &mut csv,
                    &vtk,
                    e_start,
                    next_checkpoint,
                )?;
            }
            // The loads' exposure follows the blocks: new areas from the positions at each record
            // (in a co-simulation the DEM partner keeps its wave loads next to them).
            if !direct_loads.is_empty() {
                let loads = loads_now(&*sim, &direct_loads);
                drop(sim);
                match &mut stepper {
                    Stepper::Direct(s) => {
                        s.clear_loads();
                        for load in loads {
                            s.add_load(load)?;
                        }
                    }
                    Stepper::Cosim(run) => run.set_scene_loads(loads)?,
                }
            }
            bar.set_position(k as u64);
            bar.set_message(format!("{t:.4} s"));
            if ended {
                break;
            }
        }
        Ok(())
    })();
    if let Err(e) = outcome {
        bar.finish_and_clear();
        if !e.is_instability() {
            return Err(e);
        }
        // Never a silent explosion, never lost outputs: the records so far are flushed (the one
        // whose energy the failing window computed first among them), and the last good
        // record's state is the checkpoint.
        let mut sim = stepper.sim();
        let message = describe_instability(&e, &*sim, built);
        if let Some(record) = pending.take() {
            if let Some(en) = sim.take_deferred_energy() {
                let checked = Some(eps);
                match write_record(
                    record,
                    en,
                    &mut e_start,
                    &mut e_last,
                    &mut nc,
                    &mut csv,
                    checked,
                ) {
                    Ok(()) => last_good.passed(),
                    Err(e) if e.is_instability() => {}
                    Err(e) => return Err(e),
                }
            }
        }
        if let Some(c) = csv.as_mut() {
            flush_csv(c)?;
        }
        if let Some(w) = nc.as_mut() {
            w.sync()?;
        }
        let kept = match (&opts.out, &ck_path, last_good.good) {
            (None, ..) => "the run writes no files".to_string(),
            (Some(dir), Some(path), Some(g)) => {
                write_checkpoint(&g, &mut nc, &mut csv)?;
                format!(
                    "the outputs in {} are kept, flushed; the state of the last good record (t = {:.6e} s) is in {}",
                    dir.display(),
                    g.time,
                    path.display()
                )
            }
            (Some(dir), ..) => format!(
                "the outputs in {} are kept, flushed; no checkpoint ({})",
                dir.display(),
                if scene.cosim.is_some() {
                    "a co-simulation run writes none"
                } else {
                    "it went bad before its first record was checked"
                }
            ),
        };
        return Err(RunError::Unstable { message, kept });
    }
    bar.finish_and_clear();
    let coupling = match &stepper {
        Stepper::Cosim(c) => Some(c.cost()),
        Stepper::Direct(_) => None,
    };
    if let Stepper::Cosim(c) = &mut stepper {
        observer = observer.or(c.take_observer());
    }
    let sim = stepper.sim();
    if let Some(obs) = observer.as_mut() {
        obs.finish(&*sim);
    }
    let precision = match opts.backend {
        Backend::Cpu => T::NAME.to_string(),
        Backend::Gpu => format!("{} on GPU", T::NAME),
    };
    let mut summary = Summary::new(
        &scene.title,
        &precision,
        if opts.backend == Backend::Cpu {
            opts.threads
        } else {
            1
        },
        sim.n_particles(),
        sim.n_bonds(),
        &sim.stats(),
        sim.time(),
        e_start.unwrap_or_default(),
        e_last,
        sim.bond_counts(),
        sim.failure_modes(),
        &sim.timers(),
        opts.backend.name(),
    );
    summary.crack_area =
        engine::cracks::crack_area(&engine::cracks::bond_cracks(&sim.state(), &built.model));
    summary.coupling = coupling;
    let timers = sim.timers();
    summary.records = crate::output::summary::RecordCost {
        records: records_written,
        record_seconds: record_time.as_secs_f64(),
        energy_seconds: timers.energy_extra(),
        run_seconds: loop_start.elapsed().as_secs_f64(),
    };
    if let Some(c) = csv.as_mut() {
        flush_csv(c)?;
    }
    if let Some(w) = nc.as_mut() {
        w.sync()?;
    }
    write_summary(opts, &summary)?;
    Ok(summary)
}

impl RunError {
    /// Whether the run was stopped as numerically unstable (a non-finite state, a bound of
    /// `engine::guard` passed, or energy created).
    pub fn is_instability(&self) -> bool {
        matches!(
            self,
            RunError::Engine(EngineError::NonFinite { .. } | EngineError::Unstable { .. })
                | RunError::EnergyCreated { .. }
                | RunError::PartnerUnstable(_)
                | RunError::Unstable { .. }
        )
    }
}

/// An instability in words with the body of the particle it names (the fastest one, where
/// energy was created) and, for energy created, the likely cause.
fn describe_instability<T: Real>(e: &RunError, sim: &dyn Simulator<T>, built: &Built) -> String {
    let of_body = |p: usize| {
        built
            .model
            .particles
            .get(p)
            .and_then(|q| built.bodies.get(q.body as usize))
            .map_or(String::new(), |b| format!(" (of {})", b.name))
    };
    match e {
        RunError::Engine(en) => match en.unstable_particle() {
            Some(p) => {
                let named = format!("particle {p} ");
                en.to_string()
                    .replacen(&named, &format!("particle {p}{} ", of_body(p)), 1)
            }
            None => en.to_string(),
        },
        RunError::EnergyCreated { .. } => {
            let state = sim.state();
            let (fastest, speed) = state
                .v
                .iter()
                .map(|v| dot(*v, *v).f64().sqrt())
                .enumerate()
                .fold((0, 0.0), |a, (i, s)| if s > a.1 { (i, s) } else { a });
            let (dt, limit) = sim.last_dt();
            let cause = guard::likely_cause(&built.model.dt, dt, limit, sim.elastic_limit());
            format!(
                "numerical instability: {e}; the fastest particle is {fastest}{} at {speed:.3e} m/s; likely cause: {cause}",
                of_body(fastest)
            )
        }
        other => other.to_string(),
    }
}

/// The last record whose energy passed the check and the one taken since, which passes when
/// its energy does (at once, or with the next window's first step where the energy is
/// deferred).
struct LastGood<T> {
    good: Option<Checkpoint<T>>,
    candidate: Option<Checkpoint<T>>,
}

impl<T> Default for LastGood<T> {
    fn default() -> Self {
        LastGood {
            good: None,
            candidate: None,
        }
    }
}

impl<T> LastGood<T> {
    /// A record's state, taken before its energy is checked.
    fn taken(&mut self, c: Checkpoint<T>) {
        self.candidate = Some(c);
    }

    /// The record taken last passed its energy check.
    fn passed(&mut self) {
        if let Some(c) = self.candidate.take() {
            self.good = Some(c);
        }
    }
}

/// What advances a run between records: the engine itself, or a co-simulation master with
/// the engine in its DEM partner.
enum Stepper<'o, T: GpuReal> {
    Direct(Box<dyn Simulator<T>>),
    Cosim(cosim::CosimRun<'o, T>),
}

impl<T: GpuReal> Stepper<'_, T> {
    /// Work the co-simulation partners did on the particles so far \[J\] (0: a plain run).
    fn coupled_work(&self) -> f64 {
        match self {
            Stepper::Direct(_) => 0.0,
            Stepper::Cosim(c) => c.coupled_work(),
        }
    }

    fn sim(&mut self) -> SimRef<'_, T> {
        match self {
            Stepper::Direct(s) => SimRef::Direct(&mut **s),
            Stepper::Cosim(c) => SimRef::Cosim(c.sim_mut()),
        }
    }
}

/// The engine of a [`Stepper`], borrowed: the run's own, or the DEM partner's.
enum SimRef<'a, T: GpuReal> {
    Direct(&'a mut dyn Simulator<T>),
    Cosim(std::cell::RefMut<'a, dyn Simulator<T>>),
}

impl<'a, T: GpuReal> std::ops::Deref for SimRef<'a, T> {
    type Target = dyn Simulator<T> + 'a;
    fn deref(&self) -> &Self::Target {
        match self {
            SimRef::Direct(s) => &**s,
            SimRef::Cosim(s) => &**s,
        }
    }
}

impl<T: GpuReal> std::ops::DerefMut for SimRef<'_, T> {
    fn deref_mut(&mut self) -> &mut Self::Target {
        match self {
            SimRef::Direct(s) => &mut **s,
            SimRef::Cosim(s) => &mut **s,
        }
    }
}

/// How a run claims its folder: a restart continues it, a new run refuses or replaces earlier
/// outputs.
pub fn claim_mode(opts: &RunOptions, resuming: bool) -> Mode {
    match (resuming, opts.overwrite) {
        (true, _) => Mode::Resume,
        (false, true) => Mode::Overwrite,
        (false, false) => Mode::New,
    }
}

/// Syncs the CSV to the disk, naming the file in the error.
fn flush_csv(c: &mut CsvSeries) -> Result<(), RunError> {
    c.flush().map_err(|source| RunError::Output {
        path: c.path().display().to_string(),
        cause: source,
    })
}

/// Checks that a checkpoint can continue this scene into these outputs, before anything is
/// restored or written: its format, backend and precision, its scene, its time against the
/// scene's end, and that the output files in the folder are the ones it was written with.
fn verify_checkpoint<T: Real>(
    c: &Checkpoint<T>,
    scene: &Scene,
    built: &Built,
    opts: &RunOptions,
    n_times: usize,
) -> Result<(), RunError> {
    let bad = |m: String| Err(RunError::Checkpoint(m));
    if c.version != CHECKPOINT_VERSION {
        return bad(format!(
            "format version {} (this breakwater reads {CHECKPOINT_VERSION})",
            c.version
        ));
    }
    if c.precision != T::NAME {
        return bad(format!(
            "field precision is {:?}, but its snapshot was read as {}",
            c.precision,
            T::NAME
        ));
    }
    let snap_backend = match &c.snapshot {
        SimSnapshot::Cpu(_) => Backend::Cpu,
        SimSnapshot::Gpu(_) => Backend::Gpu,
    };
    if c.backend != snap_backend || c.backend != opts.backend {
        return bad(format!(
            "field backend is {}, its snapshot is of the {} backend, the run is on {}",
            c.backend.name(),
            snap_backend.name(),
            opts.backend.name()
        ));
    }
    if c.scene_hash != scene_hash(&c.scene_text) || c.scene_text != opts.scene_text {
        return bad("its scene text does not match its scene hash or this run's scene".into());
    }
    if !(c.time.is_finite() && c.time >= 0.0) {
        return bad(format!("field time is {}, not a time reached", c.time));
    }
    if c.time >= scene.time.end {
        return bad(format!(
            "it stands at t = {} s, not before the end time {} s: give a later --end to go on",
            c.time, scene.time.end
        ));
    }
    if c.next_output as usize > n_times || (c.next_output == 0 && c.time > 0.0) {
        return bad(format!(
            "field next_output is {}, outside the scene's {n_times} output times",
            c.next_output
        ));
    }
    if let Some(dir) = &opts.out {
        // The file the restart continues: the checkpoint's copy where it kept one.
        let nc = dir.join("run.nc");
        let copy = crate::output::netcdf::checkpoint_copy(&nc);
        let nc = if copy.exists() { copy } else { nc };
        NcWriter::verify(
            &nc,
            &c.run_id,
            built.model.particles.len(),
            c.nc_frames,
            c.nc_records,
        )?;
        let p = dir.join("timeseries.csv");
        CsvSeries::verify(&p, c.csv_bytes, c.csv_hash).map_err(|source| RunError::Output {
            path: p.display().to_string(),
            cause: source,
        })?;
    }
    Ok(())
}

/// Output folder and CSV writer, created if asked for.
fn open_outputs(opts: &RunOptions) -> Result<Option<CsvSeries>, RunError> {
    match &opts.out {
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(|source| RunError::Output {
                path: dir.display().to_string(),
                cause: source,
            })?;
            let p = dir.join("timeseries.csv");
            Ok(Some(CsvSeries::new(&p).map_err(|source| {
                RunError::Output {
                    path: p.display().to_string(),
                    cause: source,
                }
            })?))
        }
        None => Ok(None),
    }
}

fn write_summary(opts: &RunOptions, summary: &Summary) -> Result<(), RunError> {
    if let Some(dir) = &opts.out {
        let path = dir.join("summary.json");
        let json = serde_json::to_string_pretty(summary).expect("summary serialises");
        crate::output::csv::write_atomic(&path, json.as_bytes()).map_err(|source| {
            RunError::Output {
                path: path.display().to_string(),
                cause: source,
            }
        })?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The list the driver built before issue 30, kept here to show the lazy times equal it.
    fn listed(end: f64, interval: f64) -> Vec<f64> {
        let n = (end / interval).ceil() as u64;
        let mut t: Vec<f64> = (0..n).map(|k| (k as f64 * interval).min(end)).collect();
        if t.last().is_some_and(|&l| crate::engine::reached(l, end)) {
            t.pop();
        }
        t.push(end);
        t
    }

    #[test]
    fn the_lazy_output_times_are_the_old_list_bit_for_bit() {
        for (end, interval) in [
            (0.01, 0.001),
            (0.02, 0.001),
            (0.03, 0.0002),
            (0.01, 0.0003),
            (5.0, 0.01),
            (0.1, 0.1),
            (0.1, 0.3),
            (0.6, 0.05),
            (1.0, 1e-5),
            (0.3, 1.0 / 3.0 / 100.0),
        ] {
            let lazy: Vec<f64> = OutputTimes::new(end, interval)
                .unwrap()
                .from(0)
                .map(|(_, t)| t)
                .collect();
            let old = listed(end, interval);
            assert_eq!(lazy.len(), old.len(), "{end} {interval}");
            assert!(
                lazy.iter()
                    .zip(&old)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "{end} {interval}"
            );
        }
        // A tiny interval is a count, not an allocation; past MAX_RECORDS it is refused.
        let t = OutputTimes::new(0.01, 1e-12).unwrap();
        assert_eq!(t.len(), 10_000_000_001);
        assert_eq!(t.get(t.len() - 1), 0.01);
        assert!(OutputTimes::new(0.01, 1e-300).is_none());
    }

    #[test]
    fn the_next_checkpoint_is_after_now_for_any_interval() {
        assert_eq!(next_checkpoint_after(0.0105, 0.002), 0.012);
        assert_eq!(next_checkpoint_after(0.01, 0.01), 0.02);
        // Below the floats' spacing at t: the next float, i.e. the next record.
        let t = 0.0123;
        assert_eq!(next_checkpoint_after(t, 1e-300), t.next_up());
        assert!(next_checkpoint_after(t, 1e-300) > t);
        assert_eq!(next_checkpoint_after(t, f64::INFINITY), f64::INFINITY);
    }

    #[test]
    fn a_checkpoint_is_read_only_with_its_content_hash() {
        let dir = std::env::temp_dir().join(format!("bw-ck-hash-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("c.json");
        let body = br#"{"version":5,"time":0.01}"#;
        let h = crate::output::csv::fnv1a(crate::output::csv::FNV_START, body);
        let signed = format!("{{\"version\":5,\"time\":0.01,\"content_hash\":\"{h:016x}\"}}");
        std::fs::write(&p, &signed).unwrap();
        assert_eq!(read_checkpoint_text(&p).unwrap(), signed);
        std::fs::write(&p, signed.replace("0.01", "0.02")).unwrap();
        let e = read_checkpoint_text(&p).unwrap_err();
        assert!(
            e.contains("content_hash: the content does not match"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
