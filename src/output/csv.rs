//! Whole-structure time series as CSV, written through a temporary file and renamed into place
//! on every flush, so a reader never sees a half-written file and an interruption loses nothing
//! already flushed.

use std::io::Write;
use std::path::{Path, PathBuf};

/// One row of the time series.
#[derive(Clone, Copy, Debug, Default)]
pub struct Row {
    /// Time \[s\].
    pub time: f64,
    /// Time step \[s\].
    pub dt: f64,
    /// Kinetic energy \[J\].
    pub kinetic: f64,
    /// Gravitational potential energy \[J\].
    pub gravity: f64,
    /// Bond elastic energy \[J\] (`None`: not computed by this backend; the CSV field is left
    /// empty, as is the total).
    pub bond_elastic: Option<f64>,
    /// Contact elastic energy \[J\] (`None`: not computed).
    pub contact_elastic: Option<f64>,
    /// Work of external forces \[J\].
    pub external_work: f64,
    /// Failed bonds.
    pub failed: usize,
    /// Broken bonds.
    pub broken: usize,
    /// Largest particle speed [m/s].
    pub max_speed: f64,
    /// Mass-weighted mean height \[m\].
    pub mean_z: f64,
}

const HEADER: &str = "time_s,dt_s,kinetic_J,gravity_J,bond_elastic_J,contact_elastic_J,external_work_J,total_J,failed_bonds,broken_bonds,max_speed_m_s,mean_z_m";

/// A CSV time-series writer.
pub struct CsvSeries {
    path: PathBuf,
    text: String,
}

impl CsvSeries {
    /// A series that will be written to `path`.
    pub fn new(path: &Path) -> Self {
        CsvSeries {
            path: path.to_path_buf(),
            text: format!("{HEADER}\n"),
        }
    }

    /// A series that continues `text` (a restart), written to `path`.
    pub fn resume(path: &Path, text: String) -> Self {
        CsvSeries {
            path: path.to_path_buf(),
            text,
        }
    }

    /// The text so far (kept in checkpoints).
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Appends a row (kept in memory until `flush`).
    pub fn push(&mut self, r: &Row) {
        let opt = |v: Option<f64>| v.map(|x| format!("{x:.9e}")).unwrap_or_default();
        let total = match (r.bond_elastic, r.contact_elastic) {
            (Some(b), Some(c)) => Some(r.kinetic + r.gravity + b + c),
            _ => None,
        };
        self.text.push_str(&format!(
            "{:.9e},{:.6e},{:.9e},{:.9e},{},{},{:.9e},{},{},{},{:.6e},{:.9e}\n",
            r.time,
            r.dt,
            r.kinetic,
            r.gravity,
            opt(r.bond_elastic),
            opt(r.contact_elastic),
            r.external_work,
            opt(total),
            r.failed,
            r.broken,
            r.max_speed,
            r.mean_z
        ));
    }

    /// Writes the whole series atomically (temporary file, fsync, rename).
    pub fn flush(&self) -> std::io::Result<()> {
        write_atomic(&self.path, self.text.as_bytes())
    }
}

/// Writes `bytes` to `path` via a temporary file in the same folder and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension("tmp");
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}
