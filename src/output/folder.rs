//! An output folder is owned by one run at a time.
//!
//! The owner holds `DIR/.breakwater.lock`, created exclusively (`O_EXCL`) before any output is
//! opened and removed when the claim is dropped (every return, error and interrupt path; a
//! `kill -9` leaves it). It names the owner's pid and host. A second claim of the folder:
//! - while the owner runs (same host, its pid alive): refused, naming the owner;
//! - after the owner died (same host, pid gone: a crash or `kill -9`): the lock is stale; it is
//!   reported on stderr and taken over (re-created exclusively, so of two claimants only one
//!   wins), never silently;
//! - from another host (liveness cannot be checked): refused, saying how to remove it.
//!
//! A new run (not a restart) into a folder that holds an earlier run's outputs is refused unless
//! it is told to overwrite them; with `overwrite` those outputs (and only those: the names in
//! [`OUTPUTS`]) are removed after the lock is taken. A restart continues the outputs it finds.
//!
//! Claims nest within one process: a realisation claims its folder, and the run inside it
//! finds the claim already held and takes it over without checks (a no-op guard).

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The lock file's name inside the folder.
pub const LOCK: &str = ".breakwater.lock";

/// The files and folders a run or study writes (what `overwrite` removes).
pub const OUTPUTS: &[&str] = &[
    "run.nc",
    "run.nc.checkpoint",
    "run.nc.checkpoint.part",
    "timeseries.csv",
    "summary.json",
    "checkpoint.json",
    "frames",
    "frames.pvd",
    "cracks.pvd",
    "summary.csv",
    "packed.json",
    "scene.toml",
    "forces.csv",
    "blocks.csv",
    "impacts.csv",
    "forces.png",
    "block_damage.png",
    "cross_section.png",
];

/// A partial file an output's atomic write or copy left behind (a crash between writing
/// and renaming): `NAME.tmp` or `NAME.part` of an output's `NAME`, and the temporary names of
/// earlier versions (`checkpoint.tmp`). `overwrite` removes them with the outputs.
pub fn is_partial_output(name: &str) -> bool {
    let Some(stem) = name
        .strip_suffix(".tmp")
        .or_else(|| name.strip_suffix(".part"))
    else {
        return false;
    };
    OUTPUTS
        .iter()
        .any(|o| *o == stem || o.rsplit_once('.').is_some_and(|(base, _)| base == stem))
}

/// Folders claimed by this process (for nested claims).
static HELD: Mutex<Option<HashSet<PathBuf>>> = Mutex::new(None);

/// Why a folder cannot be claimed.
#[derive(Debug)]
pub enum ClaimError {
    /// Another live run owns it.
    InUse {
        /// The folder.
        dir: String,
        /// The owner as its lock file tells it.
        owner: String,
    },
    /// A lock from another host.
    Foreign {
        /// The lock file.
        lock: String,
        /// The owner.
        owner: String,
    },
    /// Earlier outputs and no `overwrite`.
    Occupied {
        /// The folder.
        dir: String,
        /// What it holds.
        found: Vec<String>,
    },
    /// A file system error.
    Io {
        /// The path.
        path: String,
        /// What was being done.
        what: &'static str,
        /// The error.
        source: std::io::Error,
    },
}

impl std::fmt::Display for ClaimError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ClaimError::InUse { dir, owner } => write!(
                f,
                "{dir} is in use by another run ({owner}); wait for it, or give this run another --out"
            ),
            ClaimError::Foreign { lock, owner } => write!(
                f,
                "{lock} is held by a run on another host ({owner}), which cannot be checked from here; if that run is over, remove the file"
            ),
            ClaimError::Occupied { dir, found } => write!(
                f,
                "{dir} holds an earlier run's outputs ({}); give another --out, pass --overwrite to replace them, or --restart DIR/checkpoint.json to continue that run",
                found.join(", ")
            ),
            ClaimError::Io { path, what, source } => write!(f, "{path}: {what}: {source}"),
        }
    }
}

impl std::error::Error for ClaimError {}

/// A claim of an output folder; dropping it releases the folder.
#[derive(Debug)]
pub struct Claim {
    dir: PathBuf,
    /// Whether this guard created the lock (a nested claim does not own it).
    owner: bool,
}

/// How a claim treats earlier outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// A new run: earlier outputs are refused.
    New,
    /// A new run that replaces earlier outputs.
    Overwrite,
    /// A restart: the outputs are continued.
    Resume,
}

fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| std::fs::read_to_string("/etc/hostname"))
        .map(|h| h.trim().to_string())
        .unwrap_or_else(|_| "unknown".into())
}

/// Whether process `pid` is alive on this host (Linux: its /proc entry).
fn alive(pid: u32) -> bool {
    Path::new(&format!("/proc/{pid}")).exists()
}

fn io<'a>(path: &'a Path, what: &'static str) -> impl FnOnce(std::io::Error) -> ClaimError + 'a {
    move |source| ClaimError::Io {
        path: path.display().to_string(),
        what,
        source,
    }
}

/// The earlier outputs in `dir` (names from [`OUTPUTS`] and realisation folders).
pub fn earlier_outputs(dir: &Path) -> Vec<String> {
    let mut found: Vec<String> = OUTPUTS
        .iter()
        .filter(|n| dir.join(n).exists())
        .map(|n| n.to_string())
        .collect();
    if let Ok(rd) = std::fs::read_dir(dir) {
        let mut subs: Vec<String> = rd
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with("realisation_seed") || is_partial_output(n))
            .filter(|n| !OUTPUTS.contains(&n.as_str()))
            .collect();
        subs.sort();
        found.extend(subs);
    }
    found
}

fn canonical(dir: &Path) -> PathBuf {
    std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf())
}

impl Claim {
    /// Claims `dir` (created if missing) for a run.
    pub fn take(dir: &Path, mode: Mode) -> Result<Claim, ClaimError> {
        std::fs::create_dir_all(dir).map_err(io(dir, "cannot create the output folder"))?;
        let key = canonical(dir);
        {
            let mut held = HELD.lock().expect("no poisoning");
            if held.get_or_insert_with(HashSet::new).contains(&key) {
                return Ok(Claim {
                    dir: key,
                    owner: false,
                });
            }
        }
        let lock = dir.join(LOCK);
        let me = format!(
            "pid {}\nhost {}\nstarted {}\n",
            std::process::id(),
            host(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs())
        );
        let mut tries = 0;
        loop {
            tries += 1;
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&lock)
            {
                Ok(mut f) => {
                    use std::io::Write;
                    f.write_all(me.as_bytes())
                        .map_err(io(&lock, "cannot write the folder's lock file"))?;
                    f.sync_all()
                        .map_err(io(&lock, "cannot write the folder's lock file"))?;
                    break;
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && tries < 3 => {
                    let text = std::fs::read_to_string(&lock).unwrap_or_default();
                    let field = |k: &str| {
                        text.lines()
                            .find_map(|l| l.strip_prefix(k).map(|v| v.trim().to_string()))
                    };
                    let pid = field("pid ").and_then(|p| p.parse::<u32>().ok());
                    let owner_host = field("host ").unwrap_or_default();
                    let owner = format!(
                        "pid {}, host {}",
                        pid.map_or("?".into(), |p| p.to_string()),
                        if owner_host.is_empty() {
                            "?"
                        } else {
                            &owner_host
                        }
                    );
                    if owner_host != host() {
                        return Err(ClaimError::Foreign {
                            lock: lock.display().to_string(),
                            owner,
                        });
                    }
                    match pid {
                        Some(p) if alive(p) => {
                            return Err(ClaimError::InUse {
                                dir: dir.display().to_string(),
                                owner,
                            })
                        }
                        _ => {
                            eprintln!(
                                "{}: a stale lock ({owner}: that process is gone, a crashed or killed run); taking it over",
                                lock.display()
                            );
                            // Only a lock still holding what we read is removed.
                            if std::fs::read_to_string(&lock).unwrap_or_default() == text {
                                let _ = std::fs::remove_file(&lock);
                            }
                        }
                    }
                }
                Err(e) => return Err(io(&lock, "cannot create the folder's lock file")(e)),
            }
        }
        let claim = Claim {
            dir: key.clone(),
            owner: true,
        };
        HELD.lock()
            .expect("no poisoning")
            .get_or_insert_with(HashSet::new)
            .insert(key);
        match mode {
            Mode::Resume => {}
            Mode::New => {
                let found = earlier_outputs(dir);
                if !found.is_empty() {
                    return Err(ClaimError::Occupied {
                        dir: dir.display().to_string(),
                        found,
                    });
                }
            }
            Mode::Overwrite => {
                for name in earlier_outputs(dir) {
                    let p = dir.join(&name);
                    let r = if p.is_dir() {
                        std::fs::remove_dir_all(&p)
                    } else {
                        std::fs::remove_file(&p)
                    };
                    r.map_err(io(&p, "cannot remove an earlier output (--overwrite)"))?;
                }
            }
        }
        Ok(claim)
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

impl Drop for Claim {
    fn drop(&mut self) {
        if !self.owner {
            return;
        }
        if let Ok(mut held) = HELD.lock() {
            if let Some(h) = held.as_mut() {
                h.remove(&self.dir);
            }
        }
        let lock = self.dir.join(LOCK);
        // Ours only: a lock naming this process.
        let mine = std::fs::read_to_string(&lock)
            .map(|t| t.lines().next() == Some(&format!("pid {}", std::process::id())))
            .unwrap_or(false);
        if mine {
            let _ = std::fs::remove_file(&lock);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("bw-claim-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn a_claim_locks_refuses_earlier_outputs_and_releases() {
        let d = tmp("basic");
        {
            let c = Claim::take(&d, Mode::New).unwrap();
            assert!(d.join(LOCK).is_file());
            std::fs::write(d.join("run.nc"), b"x").unwrap();
            // Nested within this process: a no-op guard.
            let inner = Claim::take(&d, Mode::New).unwrap();
            drop(inner);
            assert!(d.join(LOCK).is_file());
            drop(c);
        }
        assert!(!d.join(LOCK).exists());
        let e = Claim::take(&d, Mode::New).unwrap_err();
        assert!(e.to_string().contains("run.nc"), "{e}");
        // The refusal released the lock it took.
        assert!(!d.join(LOCK).exists());
        let c = Claim::take(&d, Mode::Overwrite).unwrap();
        assert!(!d.join("run.nc").exists());
        drop(c);
        std::fs::write(d.join("run.nc"), b"x").unwrap();
        let c = Claim::take(&d, Mode::Resume).unwrap();
        assert!(d.join("run.nc").exists());
        drop(c);
        std::fs::remove_dir_all(&d).ok();
    }

    #[test]
    fn a_live_owner_is_refused_and_a_dead_one_taken_over() {
        let d = tmp("owners");
        std::fs::create_dir_all(&d).unwrap();
        // pid 1 lives on every Linux host.
        std::fs::write(d.join(LOCK), format!("pid 1\nhost {}\nstarted 0\n", host())).unwrap();
        let e = Claim::take(&d, Mode::New).unwrap_err();
        assert!(matches!(e, ClaimError::InUse { .. }), "{e}");
        assert!(e.to_string().contains("pid 1"), "{e}");
        // A pid above the kernel's limit is no process.
        std::fs::write(
            d.join(LOCK),
            format!("pid 4294967290\nhost {}\nstarted 0\n", host()),
        )
        .unwrap();
        let c = Claim::take(&d, Mode::New).unwrap();
        let text = std::fs::read_to_string(d.join(LOCK)).unwrap();
        assert!(text.starts_with(&format!("pid {}\n", std::process::id())));
        drop(c);
        std::fs::write(d.join(LOCK), "pid 1\nhost elsewhere\nstarted 0\n").unwrap();
        let e = Claim::take(&d, Mode::New).unwrap_err();
        assert!(matches!(e, ClaimError::Foreign { .. }), "{e}");
        std::fs::remove_dir_all(&d).ok();
    }
}
