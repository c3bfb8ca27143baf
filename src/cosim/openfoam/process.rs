//! The solver's processes and what they own: OpenFOAM tools run with their logs, the log's
//! tail for errors, the handshake's named pipe, and the working copy handed to the solver's
//! user when the master runs as root.

use std::path::Path;
use std::process::{Command, Stdio};

/// Runs an OpenFOAM tool in `work` with its output in the log `log` there; an error names
/// the tool and quotes the log's end.
pub(super) fn run_tool(work: &Path, tool: &str, args: &[&str], log: &str) -> Result<(), String> {
    let out = std::fs::File::create(work.join(log))
        .map_err(|e| format!("cannot write {}: {e}", work.join(log).display()))?;
    let err = out.try_clone().map_err(|e| e.to_string())?;
    let status = Command::new(tool)
        .args(args)
        .arg("-case")
        .arg(work)
        .env("WM_PROJECT_DIR", wm_project_dir())
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err)
        .status()
        .map_err(|e| {
            format!("cannot run OpenFOAM's {tool} ({e}); is OpenFOAM installed (Debian: apt-get install openfoam) and on PATH?")
        })?;
    if !status.success() {
        return Err(format!(
            "OpenFOAM's {tool} failed ({status}); the end of {}:\n{}",
            work.join(log).display(),
            log_tail(&work.join(log), 25)
        ));
    }
    Ok(())
}

/// `WM_PROJECT_DIR` as the Debian package wants it (unless the environment sets one).
pub(super) fn wm_project_dir() -> String {
    std::env::var("WM_PROJECT_DIR").unwrap_or_else(|_| "/usr/share/openfoam".into())
}

/// The last `n` lines of a log, with the first FOAM FATAL message if there is one before them.
pub fn log_tail(path: &Path, n: usize) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let lines: Vec<&str> = text.lines().collect();
    let start = lines.len().saturating_sub(n);
    let mut out = String::new();
    if let Some(f) = lines[..start]
        .iter()
        .position(|l| l.contains("FOAM FATAL") || l.contains("FOAM parallel run exiting"))
    {
        out.push_str(&lines[f..(f + 8).min(start)].join("\n"));
        out.push_str("\n...\n");
    }
    out.push_str(&lines[start..].join("\n"));
    out
}

/// Hands a folder and everything in it to `uid:gid` (the solver's user when run as root).
pub(super) fn chown_tree(path: &Path, uid: u32, gid: u32) -> Result<(), String> {
    std::os::unix::fs::lchown(path, Some(uid), Some(gid))
        .map_err(|e| format!("cannot hand {} to uid {uid}: {e}", path.display()))?;
    if path.is_dir() && !path.is_symlink() {
        for entry in std::fs::read_dir(path).map_err(|e| e.to_string())? {
            chown_tree(&entry.map_err(|e| e.to_string())?.path(), uid, gid)?;
        }
    }
    Ok(())
}

/// Makes a named pipe (the handshake's) at `path`.
pub(super) fn mkfifo(path: &Path) -> Result<(), String> {
    let c = std::ffi::CString::new(path.as_os_str().as_encoded_bytes())
        .map_err(|_| format!("{}: a path with a NUL byte", path.display()))?;
    // SAFETY: a valid NUL-terminated path; mkfifo only reads it.
    if unsafe { libc::mkfifo(c.as_ptr(), 0o666) } != 0 {
        return Err(format!(
            "cannot make the pipe {}: {}",
            path.display(),
            std::io::Error::last_os_error()
        ));
    }
    // The mode is cut by the umask; the solver (another user) must read and write it.
    std::fs::set_permissions(path, std::os::unix::fs::PermissionsExt::from_mode(0o666))
        .map_err(|e| e.to_string())
}

/// Whether this process runs as root (OpenFOAM then skips `systemCall`).
pub(super) fn is_root() -> bool {
    // SAFETY: geteuid has no preconditions.
    unsafe { libc::geteuid() == 0 }
}
