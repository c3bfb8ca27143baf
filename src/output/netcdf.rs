//! NetCDF-4 output for wave-structure analysis, following CF-1.8.
//!
//! One file, three unlimited axes:
//! - `time` (particle frames, every `output.frame_interval`): `position`, `velocity`,
//!   `angular_velocity` (time, particle, spatial), `failed` (any bond of the particle past its
//!   peak) and `broken_bonds` (time, particle); `block_id` (particle) is static. With each frame
//!   its cracks, the failed and broken bonds, as a CF contiguous ragged array on the third
//!   unlimited axis, `crack`: `crack_count` (time) rows per frame, and per row `crack_bond`,
//!   `crack_block`, `crack_area`, `crack_mode` (flag bits: tension, compression, shear, broken)
//!   (crack) and `crack_position` (the bond's contact point), `crack_normal` (crack, spatial).
//! - `series_time` (every `time.output_interval`): per block `block_centroid`, `block_velocity`
//!   and `block_contact_force` (from other blocks) (series_time, block, spatial), `block_orientation` (series_time, block, quaternion: the
//!   best-fit rotation since the start), `block_kinetic_energy`, `block_failed_bonds`,
//!   `block_broken_bonds` (series_time, block); for the whole structure the energy terms, `dt`,
//!   `external_force` (sum of applied forces, e.g. the wave force) and `wall_force` (series_time,
//!   wall, spatial: the contact force each plane, floor or caisson wall, takes).
//!
//! Global attributes make the file self-describing: Conventions, title, source (program and
//! version), the scene file's text, seed, backend, precision, run_id.
//!
//! Writing and syncing: time-series records are kept in memory and written together, one call
//! per variable, when [`SERIES_CHUNK`] are pending or a sync is due; a sync writes them and
//! flushes the file, after every particle frame, before every checkpoint, at the end (the driver
//! calls [`NcWriter::sync`]), when the writer is dropped (an error path), and otherwise when the
//! time since the last sync is [`SYNC_SHARE`]⁻¹ times that sync's own cost (at most
//! [`SYNC_MAX_INTERVAL`]). One write call per variable per record cost about 0.3 ms, a flush
//! 0.5 ms; batched, 100,000 records of a small scene cost a few per cent of its run
//! (BENCHMARKS.md). The CSV has every record at once (it is appended a row at a time). A crash (kill -9) between syncs leaves the file as of the last sync plus raw data
//! past its recorded extent, which readers ignore (`tests/data_safety.rs` kills a run at 20
//! moments and reads the file each time). HDF5 is not crash-safe in general, though: a kill
//! inside a flush, or while its metadata cache writes back between flushes, can leave the file
//! unreadable ("NetCDF: HDF error"; seen once, in a coupled run). So each checkpoint also keeps
//! a copy of the synced file, `run.nc.checkpoint` ([`NcWriter::keep_checkpoint_copy`], replaced
//! atomically), and a restart puts that copy back as `run.nc` before it reopens it and writes
//! from the record counts its checkpoint stored ([`NcWriter::resume`]): a restart never reads
//! a file a crash left.

use crate::engine::cracks::BondCrack;
use std::path::{Path, PathBuf};

/// An output error naming the file.
#[derive(Debug, thiserror::Error)]
#[error("NetCDF output {path}: {message}")]
pub struct NcError {
    /// The file.
    pub path: String,
    /// What failed.
    pub message: String,
}

/// What the run tells the file about itself.
#[derive(Clone, Debug)]
pub struct NcHeader {
    /// Scene title.
    pub title: String,
    /// The scene file's text.
    pub scene_text: String,
    /// Seed.
    pub seed: u64,
    /// Backend ("cpu", "gpu").
    pub backend: String,
    /// Precision ("f64", "f32").
    pub precision: String,
    /// Block (body) names.
    pub blocks: Vec<String>,
    /// Wall (plane) names.
    pub walls: Vec<String>,
    /// Block index per particle.
    pub block_id: Vec<u32>,
    /// Particle radius \[m\].
    pub radius: Vec<f64>,
    /// Store particle frames in single precision (halves the file; series stay double).
    pub frames_f32: bool,
    /// The run's identity (global attribute `run_id`): a restart checks that the file it
    /// continues is its run's.
    pub run_id: String,
}

/// One particle frame.
pub struct Frame<'a> {
    /// Time \[s\].
    pub time: f64,
    /// Positions, flat xyz \[m\].
    pub x: &'a [f64],
    /// Velocities, flat xyz [m/s].
    pub v: &'a [f64],
    /// Angular velocities, flat xyz [rad/s].
    pub w: &'a [f64],
    /// Failed flag per particle.
    pub failed: &'a [u8],
    /// Broken bonds per particle.
    pub broken: &'a [u32],
    /// Failed and broken bonds.
    pub cracks: &'a [BondCrack],
}

/// One time-series record.
pub struct SeriesRecord {
    /// Time \[s\].
    pub time: f64,
    /// Time step \[s\].
    pub dt: f64,
    /// Kinetic, gravity, bond elastic, contact elastic energy, external work, dissipated \[J\].
    pub energy: [f64; 6],
    /// Sum of external forces \[N\].
    pub external_force: [f64; 3],
    /// Force on each wall \[N\].
    pub wall_force: Vec<[f64; 3]>,
    /// Per block: centroid \[m\], velocity [m/s], kinetic energy \[J\], failed and broken bonds.
    pub block_centroid: Vec<[f64; 3]>,
    /// Per block mass-weighted velocity.
    pub block_velocity: Vec<[f64; 3]>,
    /// Per block orientation, the best-fit rotation from the start (w, x, y, z).
    pub block_orientation: Vec<[f64; 4]>,
    /// Per block kinetic energy.
    pub block_kinetic: Vec<f64>,
    /// Per block failed bonds.
    pub block_failed: Vec<u32>,
    /// Per block broken bonds.
    pub block_broken: Vec<u32>,
    /// Per block contact force from other blocks.
    pub block_contact_force: Vec<[f64; 3]>,
}

/// Records per chunk of the time-series variables, and the most kept in memory.
pub const SERIES_CHUNK: usize = 256;

impl Drop for NcWriter {
    fn drop(&mut self) {
        // An error path: what was recorded still reaches the file.
        if !self.pending.is_empty() || !self.exchange_pending.is_empty() {
            let _ = self.sync();
        }
    }
}

/// The NetCDF writer.
pub struct NcWriter {
    path: PathBuf,
    file: netcdf::FileMut,
    /// Frames written.
    pub frames: usize,
    /// Series records written.
    pub records: usize,
    /// Rows written on the `crack` axis.
    crack_rows: usize,
    frames_f32: bool,
    /// When the file was last synced and what that cost.
    last_sync: std::time::Instant,
    sync_cost: std::time::Duration,
    /// Records added but not yet written (they count in `records`).
    pending: Vec<SeriesRecord>,
    /// The co-simulation's exchanged signals (empty: not a co-simulation).
    exchange: Vec<ExchangeSignal>,
    /// Windows recorded but not yet written: time and each signal's values.
    exchange_pending: Vec<(f64, Vec<Vec<f64>>)>,
    /// Windows recorded.
    pub windows: usize,
}

/// One exchanged co-simulation signal, recorded per window.
#[derive(Clone, Debug, PartialEq)]
pub struct ExchangeSignal {
    /// The giving partner.
    pub from: String,
    /// Its output.
    pub output: String,
    /// The taking partner.
    pub to: String,
    /// Its input.
    pub input: String,
    /// The unit.
    pub unit: String,
    /// The number of values.
    pub len: usize,
}

impl ExchangeSignal {
    /// The NetCDF variable's name: `exchange_<partner>_<output>` (other characters than
    /// letters, digits and `_` become `_`).
    pub fn variable(&self) -> String {
        format!("exchange_{}_{}", self.from, self.output)
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect()
    }
}

/// The copy of the file `path` that a checkpoint keeps: `run.nc.checkpoint` beside `run.nc`.
pub fn checkpoint_copy(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".checkpoint");
    path.with_file_name(name)
}

/// The largest share of the run's wall time the record syncs may take. (2 % made the syncs
/// about a third of the records' cost at a record every 10 steps of the smallest scene; a
/// sync more often than every second buys little: a restart recomputes what followed its
/// checkpoint, from the checkpoint's own copy of the file.)
pub const SYNC_SHARE: f64 = 0.005;

/// The longest time records go unsynced \[s\].
pub const SYNC_MAX_INTERVAL: f64 = 1.0;

fn err(path: &Path, e: impl std::fmt::Display) -> NcError {
    NcError {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Chunks of [`SERIES_CHUNK`] records along the series axis (set right after the variable is
/// defined): the default of one record per chunk makes every append and sync cost more as the
/// file grows (10,000 records took 58 s instead of 1 s).
fn chunk_series(v: &mut netcdf::VariableMut<'_>) -> netcdf::Result<()> {
    let chunk: Vec<usize> = v
        .dimensions()
        .iter()
        .map(|d| {
            if d.is_unlimited() {
                SERIES_CHUNK
            } else {
                d.len()
            }
        })
        .collect();
    v.set_chunking(&chunk)
}

fn var_attrs(
    v: &mut netcdf::VariableMut<'_>,
    units: &str,
    long_name: &str,
    standard_name: Option<&str>,
) -> netcdf::Result<()> {
    if !units.is_empty() {
        v.put_attribute("units", units)?;
    }
    v.put_attribute("long_name", long_name)?;
    if let Some(s) = standard_name {
        v.put_attribute("standard_name", s)?;
    }
    Ok(())
}

impl NcWriter {
    /// Creates the file with its dimensions, variables and attributes.
    pub fn create(path: &Path, h: &NcHeader) -> Result<Self, NcError> {
        let mut f = netcdf::create(path).map_err(|e| err(path, e))?;
        let n = h.block_id.len();
        (|| -> netcdf::Result<()> {
            f.add_attribute("Conventions", "CF-1.8")?;
            f.add_attribute("title", h.title.as_str())?;
            f.add_attribute(
                "source",
                format!(
                    "breakwater {} (DEM of concrete armour blocks)",
                    env!("CARGO_PKG_VERSION")
                )
                .as_str(),
            )?;
            f.add_attribute("institution", "breakwater")?;
            f.add_attribute("history", "created by breakwater run")?;
            f.add_attribute("scene", h.scene_text.as_str())?;
            f.add_attribute("seed", h.seed as i64)?;
            f.add_attribute("backend", h.backend.as_str())?;
            f.add_attribute("precision", h.precision.as_str())?;
            f.add_attribute("run_id", h.run_id.as_str())?;
            f.add_attribute("block_names", h.blocks.join(", ").as_str())?;
            f.add_attribute("wall_names", h.walls.join(", ").as_str())?;
            f.add_unlimited_dimension("time")?;
            f.add_unlimited_dimension("series_time")?;
            f.add_unlimited_dimension("crack")?;
            f.add_dimension("particle", n)?;
            f.add_dimension("spatial", 3)?;
            f.add_dimension("block", h.blocks.len().max(1))?;
            f.add_dimension("wall", h.walls.len().max(1))?;
            f.add_dimension("quaternion", 4)?;
            let mut t = f.add_variable::<f64>("time", &["time"])?;
            var_attrs(&mut t, "s", "time of the particle frame", Some("time"))?;
            t.put_attribute("axis", "T")?;
            let mut t = f.add_variable::<f64>("series_time", &["series_time"])?;
            chunk_series(&mut t)?;
            var_attrs(&mut t, "s", "time of the time-series record", Some("time"))?;
            let mut s = f.add_variable::<u8>("spatial", &["spatial"])?;
            var_attrs(&mut s, "", "Cartesian axis (0 x, 1 y, 2 z up)", None)?;
            s.put_values(b"xyz", ..)?;
            let mut b = f.add_variable::<i32>("block_id", &["particle"])?;
            var_attrs(
                &mut b,
                "1",
                "index of the block the particle belongs to",
                None,
            )?;
            let ids: Vec<i32> = h.block_id.iter().map(|&k| k as i32).collect();
            b.put_values(&ids, ..)?;
            let mut r = f.add_variable::<f64>("radius", &["particle"])?;
            var_attrs(&mut r, "m", "particle radius", None)?;
            r.put_values(&h.radius, ..)?;
            for (name, units, long) in [
                ("position", "m", "particle centre position"),
                (
                    "velocity",
                    "m s-1",
                    "particle velocity (leapfrog half step)",
                ),
                ("angular_velocity", "rad s-1", "particle angular velocity"),
            ] {
                let dims = ["time", "particle", "spatial"];
                let mut v = if h.frames_f32 { f.add_variable::<f32>(name, &dims)? } else { f.add_variable::<f64>(name, &dims)? };
                var_attrs(&mut v, units, long, None)?;
            }
            let mut v = f.add_variable::<u8>("failed", &["time", "particle"])?;
            var_attrs(
                &mut v,
                "1",
                "1 where a bond of the particle is past its peak (the paper's black particles)",
                None,
            )?;
            let mut v = f.add_variable::<u32>("broken_bonds", &["time", "particle"])?;
            var_attrs(
                &mut v,
                "1",
                "number of the particle's bonds that are broken",
                None,
            )?;
            let mut v = f.add_variable::<u32>("crack_count", &["time"])?;
            var_attrs(&mut v, "1", "number of cracks (failed and broken bonds) of the frame", None)?;
            v.put_attribute("sample_dimension", "crack")?;
            let mut v = f.add_variable::<i32>("crack_bond", &["crack"])?;
            var_attrs(&mut v, "1", "index of the bond", None)?;
            let mut v = f.add_variable::<i32>("crack_block", &["crack"])?;
            var_attrs(&mut v, "1", "index of the block of the bond's first particle", None)?;
            let mut v = f.add_variable::<f64>("crack_area", &["crack"])?;
            var_attrs(&mut v, "m2", "bond cross-section area (the crack area it opens when broken)", None)?;
            let mut v = f.add_variable::<u8>("crack_mode", &["crack"])?;
            var_attrs(&mut v, "1", "failure bits of the bond", None)?;
            v.put_attribute("flag_masks", vec![1u8, 2, 4, 8])?;
            v.put_attribute("flag_meanings", "tension compression shear broken")?;
            for (name, units, long) in [
                ("crack_position", "m", "contact point of the bond (between the particle centres, at r_i / (r_i + r_j) from i)"),
                ("crack_normal", "1", "unit vector from the bond's first particle to its second: the normal of the crack plane"),
            ] {
                let mut v = f.add_variable::<f64>(name, &["crack", "spatial"])?;
                var_attrs(&mut v, units, long, None)?;
            }
            for (name, units, long) in [
                ("block_centroid", "m", "block centre of mass"),
                (
                    "block_velocity",
                    "m s-1",
                    "block mass-weighted mean velocity",
                ),
                (
                    "block_contact_force",
                    "N",
                    "contact force the block takes from other blocks (walls not included)",
                ),
            ] {
                let mut v = f.add_variable::<f64>(name, &["series_time", "block", "spatial"])?;
            chunk_series(&mut v)?;
                var_attrs(&mut v, units, long, None)?;
            }
            let mut v = f.add_variable::<f64>("block_orientation", &["series_time", "block", "quaternion"])?;
            chunk_series(&mut v)?;
            var_attrs(&mut v, "1", "block rotation from its initial orientation, unit quaternion (w, x, y, z), mass-weighted best fit of its particles (Horn 1987)", None)?;
            let mut v = f.add_variable::<f64>("block_kinetic_energy", &["series_time", "block"])?;
            chunk_series(&mut v)?;
            var_attrs(
                &mut v,
                "J",
                "block kinetic energy (translation and particle spin)",
                None,
            )?;
            let mut v = f.add_variable::<u32>("block_failed_bonds", &["series_time", "block"])?;
            chunk_series(&mut v)?;
            var_attrs(&mut v, "1", "bonds of the block past their peak", None)?;
            let mut v = f.add_variable::<u32>("block_broken_bonds", &["series_time", "block"])?;
            chunk_series(&mut v)?;
            var_attrs(&mut v, "1", "bonds of the block broken", None)?;
            for (name, long) in [
                ("kinetic_energy", "kinetic energy of all particles"),
                (
                    "gravity_energy",
                    "gravitational potential energy (zero at z = 0)",
                ),
                ("bond_elastic_energy", "elastic energy in intact bonds"),
                ("contact_elastic_energy", "elastic energy in contacts"),
                ("external_work", "work of external forces since the start"),
                ("dissipated_energy", "energy dissipated since the start by damping, friction, plastic slip and breaking (the balance E0 + W_ext - E)"),
            ] {
                let mut v = f.add_variable::<f64>(name, &["series_time"])?;
            chunk_series(&mut v)?;
                var_attrs(&mut v, "J", long, None)?;
            }
            let mut v = f.add_variable::<f64>("dt", &["series_time"])?;
            chunk_series(&mut v)?;
            var_attrs(&mut v, "s", "time step", None)?;
            let mut v = f.add_variable::<f64>("external_force", &["series_time", "spatial"])?;
            chunk_series(&mut v)?;
            var_attrs(
                &mut v,
                "N",
                "sum of the external forces applied (wave force)",
                None,
            )?;
            let mut v = f.add_variable::<f64>("wall_force", &["series_time", "wall", "spatial"])?;
            chunk_series(&mut v)?;
            var_attrs(
                &mut v,
                "N",
                "contact force on each plane (floor, caisson wall)",
                None,
            )?;
            Ok(())
        })()
        .map_err(|e| err(path, e))?;
        f.sync().map_err(|e| err(path, e))?;
        Ok(NcWriter {
            path: path.to_path_buf(),
            file: f,
            frames: 0,
            records: 0,
            crack_rows: 0,
            frames_f32: h.frames_f32,
            last_sync: std::time::Instant::now(),
            sync_cost: std::time::Duration::ZERO,
            pending: Vec::new(),
            exchange: Vec::new(),
            exchange_pending: Vec::new(),
            windows: 0,
        })
    }

    /// Reopens an existing file to continue at the given record counts (restart).
    /// Checks, reading only, that `path` is the file of run `run_id` with `particles`
    /// particles and at least `frames` frames and `records` series records (what a checkpoint
    /// recorded); nothing is written.
    pub fn verify(
        path: &Path,
        run_id: &str,
        particles: usize,
        frames: usize,
        records: usize,
    ) -> Result<(), NcError> {
        let file = netcdf::open(path).map_err(|e| err(path, e))?;
        let id = file
            .attribute("run_id")
            .and_then(|a| a.value().ok())
            .and_then(|v| match v {
                netcdf::AttributeValue::Str(s) => Some(s),
                _ => None,
            })
            .unwrap_or_default();
        if id != run_id {
            return Err(err(
                path,
                format!(
                    "it is the output of another run (run_id {:?}, the checkpoint's is {run_id:?}): a later run wrote over this folder",
                    id
                ),
            ));
        }
        let dim = |name: &str| file.dimension(name).map_or(0, |d| d.len());
        if dim("particle") != particles {
            return Err(err(
                path,
                format!(
                    "{} particles, the checkpoint's scene {particles}",
                    dim("particle")
                ),
            ));
        }
        if dim("time") < frames || dim("series_time") < records {
            return Err(err(
                path,
                format!(
                    "{} frames and {} records, fewer than the checkpoint's {frames} and {records}",
                    dim("time"),
                    dim("series_time")
                ),
            ));
        }
        Ok(())
    }

    /// Syncs the file and keeps a copy of it as synced beside it ([`checkpoint_copy`]), for a
    /// checkpoint: a restart continues from the copy, whatever a crash left in the file.
    pub fn keep_checkpoint_copy(&mut self) -> Result<(), NcError> {
        self.sync()?;
        let copy = checkpoint_copy(&self.path);
        crate::output::csv::copy_atomic(&self.path, &copy).map_err(|e| err(&copy, e))
    }

    /// Continues a checkpointed run's file: puts its checkpoint's copy back as the file (where
    /// the checkpoint kept one; the file as left otherwise) and reopens it after `frames`
    /// frames and `records` records.
    pub fn resume(path: &Path, frames: usize, records: usize) -> Result<Self, NcError> {
        let copy = checkpoint_copy(path);
        if copy.exists() {
            crate::output::csv::copy_atomic(&copy, path).map_err(|e| err(path, e))?;
        }
        Self::reopen(path, frames, records)
    }

    /// Opens the file of a checkpointed run to go on writing after `frames` frames and
    /// `records` records (see [`NcWriter::verify`]).
    pub fn reopen(path: &Path, frames: usize, records: usize) -> Result<Self, NcError> {
        let file = netcdf::append(path).map_err(|e| err(path, e))?;
        let frames_f32 = file
            .variable("position")
            .map(|v| {
                v.vartype() == netcdf::types::NcVariableType::Float(netcdf::types::FloatType::F32)
            })
            .unwrap_or(false);
        // The crack rows of the frames kept (a crashed run's later rows are overwritten).
        let crack_rows = match file.variable("crack_count") {
            Some(v) if frames > 0 => v
                .get_values::<u32, _>(..frames)
                .map_err(|e| err(path, format!("crack_count: {e}")))?
                .iter()
                .map(|&c| c as usize)
                .sum(),
            _ => 0,
        };
        Ok(NcWriter {
            path: path.to_path_buf(),
            file,
            frames,
            records,
            crack_rows,
            frames_f32,
            last_sync: std::time::Instant::now(),
            sync_cost: std::time::Duration::ZERO,
            pending: Vec::new(),
            exchange: Vec::new(),
            exchange_pending: Vec::new(),
            windows: 0,
        })
    }

    fn put<T: netcdf::NcTypeDescriptor>(
        &mut self,
        name: &str,
        values: &[T],
        ext: Vec<netcdf::Extent>,
    ) -> Result<(), NcError> {
        let path = self.path.clone();
        let mut v = self
            .file
            .variable_mut(name)
            .ok_or_else(|| err(&path, format!("variable {name} missing")))?;
        v.put_values(values, ext)
            .map_err(|e| err(&path, format!("{name}: {e}")))
    }

    /// Appends a particle frame and syncs the file.
    pub fn frame(&mut self, fr: &Frame<'_>) -> Result<(), NcError> {
        let k = self.frames;
        self.put("time", &[fr.time], vec![k.into()])?;
        for (name, data) in [
            ("position", fr.x),
            ("velocity", fr.v),
            ("angular_velocity", fr.w),
        ] {
            if self.frames_f32 {
                let single: Vec<f32> = data.iter().map(|&x| x as f32).collect();
                self.put(name, &single, vec![k.into(), (..).into(), (..).into()])?;
            } else {
                self.put(name, data, vec![k.into(), (..).into(), (..).into()])?;
            }
        }
        self.put("failed", fr.failed, vec![k.into(), (..).into()])?;
        self.put("broken_bonds", fr.broken, vec![k.into(), (..).into()])?;
        let (r0, n) = (self.crack_rows, fr.cracks.len());
        if n > 0 {
            let c = fr.cracks;
            let rows = || vec![(r0..r0 + n).into()];
            let rows3 = || vec![(r0..r0 + n).into(), (..).into()];
            let bond: Vec<i32> = c.iter().map(|c| c.bond as i32).collect();
            self.put("crack_bond", &bond, rows())?;
            let block: Vec<i32> = c.iter().map(|c| c.block as i32).collect();
            self.put("crack_block", &block, rows())?;
            let area: Vec<f64> = c.iter().map(|c| c.area).collect();
            self.put("crack_area", &area, rows())?;
            let mode: Vec<u8> = c.iter().map(|c| c.status).collect();
            self.put("crack_mode", &mode, rows())?;
            let pos: Vec<f64> = c.iter().flat_map(|c| c.position).collect();
            self.put("crack_position", &pos, rows3())?;
            let nrm: Vec<f64> = c.iter().flat_map(|c| c.normal).collect();
            self.put("crack_normal", &nrm, rows3())?;
        }
        self.put("crack_count", &[n as u32], vec![k.into()])?;
        self.crack_rows += n;
        self.frames += 1;
        self.sync()
    }

    /// Writes the pending records and syncs the file to the disk now (HDF5 flush).
    pub fn sync(&mut self) -> Result<(), NcError> {
        let t0 = std::time::Instant::now();
        self.write_pending()?;
        self.write_exchange()?;
        self.file.sync().map_err(|e| err(&self.path, e))?;
        self.sync_cost = t0.elapsed();
        self.last_sync = std::time::Instant::now();
        Ok(())
    }

    /// Defines the co-simulation's variables: the `window` axis, `window_time` (s, each
    /// window's end) and per connection `exchange_<partner>_<output>` (window, and its length
    /// if above 1) with its units, the partners and signals in attributes. Once, after
    /// [`NcWriter::create`]; a signal given by one output to several inputs is recorded once.
    pub fn define_exchange(&mut self, signals: &[ExchangeSignal]) -> Result<(), NcError> {
        let path = self.path.clone();
        let mut kept: Vec<ExchangeSignal> = Vec::new();
        for s in signals {
            if let Some(k) = kept.iter_mut().find(|k| k.variable() == s.variable()) {
                k.to = format!("{}, {}", k.to, s.to);
                k.input = format!("{}, {}", k.input, s.input);
            } else {
                kept.push(s.clone());
            }
        }
        let f = &mut self.file;
        (|| -> netcdf::Result<()> {
            f.add_unlimited_dimension("window")?;
            let mut t = f.add_variable::<f64>("window_time", &["window"])?;
            chunk_series(&mut t)?;
            var_attrs(&mut t, "s", "end of the co-simulation window", Some("time"))?;
            for s in &kept {
                let name = s.variable();
                let mut dims = vec!["window".to_string()];
                if s.len > 1 {
                    let d = format!("{name}_len");
                    f.add_dimension(&d, s.len)?;
                    dims.push(d);
                }
                let dims: Vec<&str> = dims.iter().map(String::as_str).collect();
                let mut v = f.add_variable::<f64>(&name, &dims)?;
                chunk_series(&mut v)?;
                let unit = if s.unit == "1" { "1" } else { s.unit.as_str() };
                var_attrs(
                    &mut v,
                    unit,
                    &format!("{}.{} -> {}.{}", s.from, s.output, s.to, s.input),
                    None,
                )?;
                v.put_attribute("partner", s.from.as_str())?;
                v.put_attribute("signal", s.output.as_str())?;
                v.put_attribute("to", s.to.as_str())?;
                v.put_attribute("input", s.input.as_str())?;
            }
            Ok(())
        })()
        .map_err(|e| err(&path, e))?;
        // Values come per connection: keep the index of each kept signal's first connection.
        self.exchange = signals.to_vec();
        Ok(())
    }

    /// Takes up the co-simulation's variables of a reopened file: `windows` windows kept (a
    /// crashed run's later ones are overwritten).
    pub fn resume_exchange(&mut self, signals: &[ExchangeSignal], windows: usize) {
        self.exchange = signals.to_vec();
        self.windows = windows;
    }

    /// Records one window's exchanged values (one per connection given to
    /// [`NcWriter::define_exchange`]), written with the series records.
    pub fn exchange(&mut self, time: f64, values: Vec<Vec<f64>>) -> Result<(), NcError> {
        self.exchange_pending.push((time, values));
        self.windows += 1;
        if self.exchange_pending.len() >= SERIES_CHUNK {
            self.write_exchange()?;
        }
        Ok(())
    }

    /// Writes the pending windows, one call per variable.
    fn write_exchange(&mut self) -> Result<(), NcError> {
        if self.exchange_pending.is_empty() {
            return Ok(());
        }
        let rows = std::mem::take(&mut self.exchange_pending);
        let m = rows.len();
        let k = self.windows - m;
        let times: Vec<f64> = rows.iter().map(|r| r.0).collect();
        self.put("window_time", &times, vec![netcdf::Extent::from(k..k + m)])?;
        let mut done: Vec<String> = Vec::new();
        for (i, s) in self.exchange.clone().iter().enumerate() {
            let name = s.variable();
            if done.contains(&name) {
                continue;
            }
            let flat: Vec<f64> = rows.iter().flat_map(|r| r.1[i].iter().copied()).collect();
            let mut ext = vec![netcdf::Extent::from(k..k + m)];
            if s.len > 1 {
                ext.push(netcdf::Extent::from(..));
            }
            self.put(&name, &flat, ext)?;
            done.push(name);
        }
        Ok(())
    }

    /// Adds a time-series record: kept in memory and written with the others in one call per
    /// variable when [`SERIES_CHUNK`] are pending or a sync is due (see the module docs).
    pub fn series(&mut self, r: SeriesRecord) -> Result<(), NcError> {
        self.pending.push(r);
        self.records += 1;
        let since = self.last_sync.elapsed().as_secs_f64();
        if self.pending.len() >= SERIES_CHUNK
            || since >= SYNC_MAX_INTERVAL
            || since * SYNC_SHARE >= self.sync_cost.as_secs_f64()
        {
            self.sync()?;
        }
        Ok(())
    }

    /// Writes the pending records, one call per variable.
    fn write_pending(&mut self) -> Result<(), NcError> {
        if self.pending.is_empty() {
            return Ok(());
        }
        let rs = std::mem::take(&mut self.pending);
        let m = rs.len();
        let k = self.records - m;
        let rows = || vec![netcdf::Extent::from(k..k + m)];
        let rows_all = |n: usize| {
            let mut e = vec![netcdf::Extent::from(k..k + m)];
            e.extend((0..n).map(|_| netcdf::Extent::from(..)));
            e
        };
        let col = |f: &dyn Fn(&SeriesRecord) -> f64| -> Vec<f64> { rs.iter().map(f).collect() };
        self.put("series_time", &col(&|r| r.time), rows())?;
        self.put("dt", &col(&|r| r.dt), rows())?;
        for (e, name) in [
            "kinetic_energy",
            "gravity_energy",
            "bond_elastic_energy",
            "contact_elastic_energy",
            "external_work",
            "dissipated_energy",
        ]
        .iter()
        .enumerate()
        {
            self.put(name, &col(&|r| r.energy[e]), rows())?;
        }
        let flat3 = |f: &dyn Fn(&SeriesRecord) -> &[[f64; 3]]| -> Vec<f64> {
            rs.iter()
                .flat_map(|r| f(r).iter().flatten().copied())
                .collect()
        };
        let ext: Vec<f64> = rs.iter().flat_map(|r| r.external_force).collect();
        self.put("external_force", &ext, rows_all(1))?;
        if !rs[0].wall_force.is_empty() {
            self.put("wall_force", &flat3(&|r| &r.wall_force), rows_all(2))?;
        }
        self.put(
            "block_centroid",
            &flat3(&|r| &r.block_centroid),
            rows_all(2),
        )?;
        self.put(
            "block_velocity",
            &flat3(&|r| &r.block_velocity),
            rows_all(2),
        )?;
        self.put(
            "block_contact_force",
            &flat3(&|r| &r.block_contact_force),
            rows_all(2),
        )?;
        let q: Vec<f64> = rs
            .iter()
            .flat_map(|r| r.block_orientation.iter().flatten().copied())
            .collect();
        self.put("block_orientation", &q, rows_all(2))?;
        let kin: Vec<f64> = rs
            .iter()
            .flat_map(|r| r.block_kinetic.iter().copied())
            .collect();
        self.put("block_kinetic_energy", &kin, rows_all(1))?;
        let failed: Vec<u32> = rs
            .iter()
            .flat_map(|r| r.block_failed.iter().copied())
            .collect();
        self.put("block_failed_bonds", &failed, rows_all(1))?;
        let broken: Vec<u32> = rs
            .iter()
            .flat_map(|r| r.block_broken.iter().copied())
            .collect();
        self.put("block_broken_bonds", &broken, rows_all(1))?;
        Ok(())
    }
}
