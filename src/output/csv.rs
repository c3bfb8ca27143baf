//! Whole-structure time series as CSV, appended a row at a time (O(1) per record).
//!
//! Crash safety: each row goes to the file with one `write` as it is recorded, so a killed
//! process loses nothing already recorded (the kernel has it); `flush` syncs it to the disk,
//! which the driver does before every checkpoint and at the end, so a checkpoint never names
//! more bytes than the disk holds. A crash in the middle of a write can leave a torn last line:
//! it is the one line that does not end in a newline, and a restart drops it, since it cuts the
//! file back to the length its checkpoint recorded (and the rows after it are computed again,
//! bit for bit).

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
    file: std::fs::File,
    /// Rows not yet handed to the file (written in batches: one system call per row was a
    /// third of a record's cost).
    pending: Vec<u8>,
    /// When the pending rows were last handed over.
    last_write: std::time::Instant,
    bytes: u64,
    rows: u64,
    hash: u64,
}

/// FNV-1a (64 bit) of `bytes` continued from `h` (start from [`FNV_START`]): the checkpoint's
/// fingerprint of the CSV it continues.
pub fn fnv1a(mut h: u64, bytes: &[u8]) -> u64 {
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The FNV-1a offset basis.
pub const FNV_START: u64 = 0xcbf2_9ce4_8422_2325;

impl CsvSeries {
    /// A new series at `path` (created, or emptied: the caller owns the folder), with its header.
    pub fn new(path: &Path) -> std::io::Result<Self> {
        let mut file = std::fs::File::create(path)?;
        let header = format!("{HEADER}\n");
        file.write_all(header.as_bytes())?;
        Ok(CsvSeries {
            path: path.to_path_buf(),
            file,
            pending: Vec::new(),
            last_write: std::time::Instant::now(),
            bytes: header.len() as u64,
            rows: 0,
            hash: fnv1a(FNV_START, header.as_bytes()),
        })
    }

    /// Checks, reading only, that `path` holds the series a checkpoint recorded: at least
    /// `bytes` bytes, the header first, and the first `bytes` bytes hashing to `hash`.
    pub fn verify(path: &Path, bytes: u64, hash: u64) -> std::io::Result<()> {
        let data = std::fs::read(path)?;
        if (data.len() as u64) < bytes {
            return Err(std::io::Error::other(format!(
                "{} bytes, but the checkpoint recorded {bytes}: it is not the file the checkpoint was written with",
                data.len()
            )));
        }
        if !data.starts_with(format!("{HEADER}\n").as_bytes()) {
            return Err(std::io::Error::other(
                "its first line is not the time-series header",
            ));
        }
        if fnv1a(FNV_START, &data[..bytes as usize]) != hash {
            return Err(std::io::Error::other(
                "its rows differ from the ones the checkpoint recorded: another run wrote it",
            ));
        }
        Ok(())
    }

    /// Continues the series at `path` from a checkpoint that recorded `bytes`, `rows` and
    /// `hash` (check it with [`CsvSeries::verify`] first): the file is cut back to `bytes`, so
    /// rows after the checkpoint and a torn last line go.
    pub fn resume(path: &Path, bytes: u64, rows: u64, hash: u64) -> std::io::Result<Self> {
        use std::io::Seek;
        let mut file = std::fs::OpenOptions::new().write(true).open(path)?;
        file.set_len(bytes)?;
        file.seek(std::io::SeekFrom::End(0))?;
        Ok(CsvSeries {
            path: path.to_path_buf(),
            file,
            pending: Vec::new(),
            last_write: std::time::Instant::now(),
            bytes,
            rows,
            hash,
        })
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Bytes written (the header included).
    pub fn bytes(&self) -> u64 {
        self.bytes
    }

    /// Rows written.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// FNV-1a of every byte written.
    pub fn hash(&self) -> u64 {
        self.hash
    }

    /// Appends a row: to the file when 64 KiB are pending or a second has passed since the
    /// last write, else kept for the next ([`CsvSeries::flush`] and dropping the series write
    /// them too). Bytes, rows and hash count it at once.
    pub fn push(&mut self, r: &Row) -> std::io::Result<()> {
        use std::fmt::Write as _;
        let opt = |v: Option<f64>| v.map(|x| format!("{x:.9e}")).unwrap_or_default();
        let total = match (r.bond_elastic, r.contact_elastic) {
            (Some(b), Some(c)) => Some(r.kinetic + r.gravity + b + c),
            _ => None,
        };
        let mut line = String::with_capacity(200);
        writeln!(
            line,
            "{:.9e},{:.6e},{:.9e},{:.9e},{},{},{:.9e},{},{},{},{:.6e},{:.9e}",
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
        )
        .expect("writing to a String");
        self.pending.extend_from_slice(line.as_bytes());
        self.hash = fnv1a(self.hash, line.as_bytes());
        self.bytes += line.len() as u64;
        self.rows += 1;
        if self.pending.len() >= 64 * 1024 || self.last_write.elapsed().as_secs_f64() >= 1.0 {
            self.write_pending()?;
        }
        Ok(())
    }

    fn write_pending(&mut self) -> std::io::Result<()> {
        self.file.write_all(&self.pending)?;
        self.pending.clear();
        self.last_write = std::time::Instant::now();
        Ok(())
    }

    /// Writes the pending rows and syncs the file to the disk.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.write_pending()?;
        self.file.sync_data()
    }
}

impl Drop for CsvSeries {
    /// The pending rows reach the file on every way out of a run (an error included).
    fn drop(&mut self) {
        let _ = self.write_pending();
    }
}

/// Copies `from` to `to` via a temporary file beside `to`, synced, and a rename: `to` is always
/// either its old content or the whole copy.
pub fn copy_atomic(from: &Path, to: &Path) -> std::io::Result<()> {
    let tmp = temporary(to, "part");
    let r = std::fs::copy(from, &tmp)
        .and_then(|_| std::fs::File::open(&tmp)?.sync_all())
        .and_then(|_| std::fs::rename(&tmp, to));
    if r.is_err() {
        // A full disk (or any failure) leaves no partial file behind.
        let _ = std::fs::remove_file(&tmp);
    }
    r
}

/// Writes `bytes` to `path` via a temporary file in the same folder (`NAME.tmp`) and a
/// rename; on failure the temporary file is removed and `path` is as it was.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = temporary(path, "tmp");
    let r = std::fs::File::create(&tmp)
        .and_then(|mut f| {
            f.write_all(bytes)?;
            f.sync_all()
        })
        .and_then(|_| std::fs::rename(&tmp, path));
    if r.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    r
}

/// `path` with `.ext` appended to its file name (`checkpoint.json.tmp`): one temporary name
/// per file, so that `summary.json` and `summary.csv` never share one.
fn temporary(path: &Path, ext: &str) -> std::path::PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".");
    name.push(ext);
    path.with_file_name(name)
}
