//! What a scene will cost, known before it is built or run: its particles and memory (from the
//! bodies' volumes and resolutions, so that a scene of 1e10 particles is refused in a
//! millisecond instead of filling the memory for minutes) and, once built, its time steps.

use super::tetrapod_dims;
use crate::geometry::lattice::grid_volume;
use crate::scene::{Scene, SceneError, Shape};

/// Bytes a particle costs, its bonds, neighbour list and outputs included: 2.5 kB measured
/// (`/usr/bin/time -f %M` of 20,000- and 80,000-particle FCC tetrapods in f64, 5.75 bonds per
/// particle, 2026-12-17), rounded up.
pub const BYTES_PER_PARTICLE: f64 = 3000.0;

/// Particle-steps per second of one CPU thread, for the run-time estimate: 4.1e5 to 5.1e5
/// measured with the default concrete (20,000 and 80,000 particles, one thread, 2026-12-17).
pub const PARTICLE_STEPS_PER_THREAD_S: f64 = 4e5;

/// A run longer than this many hours gets a warning with its estimate.
pub const LONG_RUN_HOURS: f64 = 12.0;

/// More steps than this cannot end on any machine (1e13 steps of even one particle are months).
pub const MAX_STEPS: f64 = 1e13;

/// Bytes a particle costs in one frame, run.nc and the VTK frame together: 1.19 kB measured
/// (`cases/freefall_1.toml`, 700 particles, 101 frames: 36.1 MB of run.nc and 48.2 MB of
/// frames/, 2026-12-18), rounded up. Cracked blocks add their crack faces.
pub const FRAME_BYTES_PER_PARTICLE: f64 = 1300.0;

/// Bytes a record costs (NetCDF series and CSV row) beyond its blocks: the CSV's row is 145 B.
pub const RECORD_BYTES: f64 = 400.0;

/// Bytes a record costs per block (centroid, velocity, orientation, energy, damage, force).
pub const RECORD_BYTES_PER_BLOCK: f64 = 200.0;

/// Seconds a frame costs per particle to write: 28 ms for 700 particles measured (the same
/// runs: 2.9 s more for 97 more frames and 990 more records, of which the records took
/// 0.14 s), rounded up.
pub const FRAME_SECONDS_PER_PARTICLE: f64 = 4.5e-5;

/// Seconds a record costs: 145 us measured for 700 particles (its energy terms and its
/// writing), as a fixed part and a part per particle.
pub const RECORD_SECONDS: f64 = 5e-5;

/// Seconds a record costs per particle (its energy pass).
pub const RECORD_SECONDS_PER_PARTICLE: f64 = 2e-7;

/// Outputs beyond this many bytes get a warning with their estimate.
pub const LARGE_OUTPUT_BYTES: f64 = 10e9;

/// What a run's records and frames will cost on the disk and in time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutputCost {
    /// Time-series records (every `time.output_interval`, and the end).
    pub records: f64,
    /// Particle frames (every `time.frame_interval`, and the end).
    pub frames: f64,
    /// Bytes on the disk (run.nc, timeseries.csv, frames/).
    pub bytes: f64,
    /// Seconds of writing them (records' energy terms included).
    pub seconds: f64,
}

/// The records and frames of a run to `end` with this time control, `particles` and `blocks`,
/// from the measured costs above (computed, never listed: a tiny interval is counted in a
/// microsecond).
pub fn output_cost(
    time: &crate::scene::TimeControl,
    end: f64,
    particles: f64,
    blocks: f64,
) -> OutputCost {
    let interval = time.output_interval;
    let records = (end / interval).ceil() + 1.0;
    let frame_every = (time.frame_interval.unwrap_or(10.0 * interval) / interval)
        .round()
        .max(1.0);
    let frames = (records / frame_every).ceil() + 1.0;
    OutputCost {
        records,
        frames,
        bytes: records * (RECORD_BYTES + RECORD_BYTES_PER_BLOCK * blocks)
            + frames * FRAME_BYTES_PER_PARTICLE * particles,
        seconds: records * (RECORD_SECONDS + RECORD_SECONDS_PER_PARTICLE * particles)
            + frames * FRAME_SECONDS_PER_PARTICLE * particles,
    }
}

/// The particles a body will have, estimated from its resolution without filling it.
/// `volumes` keeps the tetrapod volumes computed so far by dimensions (a breakwater repeats one
/// block type many times).
fn body_particles(s: &Scene, k: usize, volumes: &mut Vec<([f64; 5], f64)>) -> (f64, String) {
    let b = &s.bodies[k];
    if let Some(n) = b.particles {
        return (n as f64, format!("bodies[{k}].particles"));
    }
    let (d, key) = match (b.diameter, s.resolution.diameter) {
        (Some(d), _) => (d, format!("bodies[{k}].diameter")),
        (None, Some(d)) => (d, "resolution.diameter".to_string()),
        (None, None) => {
            return (
                s.resolution.particles_per_block as f64,
                "resolution.particles_per_block".to_string(),
            )
        }
    };
    let volume = match b.shape {
        Shape::Tetrapod => {
            let t = tetrapod_dims(b);
            let key = [t.d, t.s, t.h, t.r1, t.r2];
            match volumes.iter().find(|(k, _)| *k == key) {
                Some(&(_, v)) => v,
                None => {
                    let (lo, hi) = t.bounds();
                    // A coarse grid: an estimate, not the fill's 160^3 volume.
                    let v = grid_volume(&|p| t.inside(p), lo, hi, 40);
                    volumes.push((key, v));
                    v
                }
            }
        }
        Shape::Plate => b.size.map_or(0.0, |z| z[0] * z[1] * z[2]),
        Shape::Cylinder => b
            .size
            .map_or(0.0, |z| std::f64::consts::PI / 4.0 * z[0] * z[0] * z[2]),
    };
    // FCC: one sphere per d^3 / sqrt(2); a random dense packing of mean diameter d holds
    // about as many (`geometry::packing::count_for_diameter`).
    (volume * std::f64::consts::SQRT_2 / d.powi(3), key)
}

/// The memory this process can still take \[bytes\], if known: the least of the machine's
/// MemAvailable, what the process's resource limits leave (`ulimit -v`: RLIMIT_AS less the
/// address space in use; `ulimit -d`: RLIMIT_DATA less the data in use) and what its cgroup's
/// `memory.max` leaves. A limit is what aborts a run, not the machine's free memory.
pub fn available_memory() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let in_use = |field: &str| kb_field(&status, field).unwrap_or(0.0);
    let candidates = [
        std::fs::read_to_string("/proc/meminfo")
            .ok()
            .and_then(|t| kb_field(&t, "MemAvailable:")),
        rlimit(libc::RLIMIT_AS).map(|l| l - in_use("VmSize:")),
        rlimit(libc::RLIMIT_DATA).map(|l| l - in_use("VmData:")),
        cgroup_memory_left(),
    ];
    candidates
        .into_iter()
        .flatten()
        .map(|b| b.max(0.0))
        .reduce(f64::min)
}

/// A `Name:  123 kB` field of a /proc file, in bytes.
fn kb_field(text: &str, name: &str) -> Option<f64> {
    let line = text.lines().find(|l| l.starts_with(name))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// A resource limit's soft value \[bytes\]; `None` when unlimited.
fn rlimit(resource: libc::__rlimit_resource_t) -> Option<f64> {
    let mut r = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit writes the struct it is given and nothing else.
    let ok = unsafe { libc::getrlimit(resource, &mut r) } == 0;
    (ok && r.rlim_cur != libc::RLIM_INFINITY).then_some(r.rlim_cur as f64)
}

/// What this process's cgroup (v2) leaves under its `memory.max` \[bytes\]; `None` without one.
fn cgroup_memory_left() -> Option<f64> {
    let cg = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let rel = cg.lines().find_map(|l| l.strip_prefix("0::"))?.trim();
    let dir = std::path::Path::new("/sys/fs/cgroup").join(rel.trim_start_matches('/'));
    let max: f64 = std::fs::read_to_string(dir.join("memory.max"))
        .ok()?
        .trim()
        .parse()
        .ok()?; // "max": no limit
    let current: f64 = std::fs::read_to_string(dir.join("memory.current"))
        .ok()
        .and_then(|t| t.trim().parse().ok())
        .unwrap_or(0.0);
    Some(max - current)
}

/// Free space for an unprivileged writer on the filesystem holding `dir` (or its nearest
/// existing parent) \[bytes\], if known.
pub fn free_disk(dir: &std::path::Path) -> Option<f64> {
    let mut p = dir;
    loop {
        if p.as_os_str().is_empty() {
            p = std::path::Path::new(".");
        }
        if p.exists() {
            break;
        }
        p = p.parent()?;
    }
    let c = std::ffi::CString::new(p.as_os_str().as_encoded_bytes()).ok()?;
    // SAFETY: statvfs reads the NUL-terminated path and writes the struct it is given.
    let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
    let ok = unsafe { libc::statvfs(c.as_ptr(), &mut st) } == 0;
    ok.then_some(st.f_bavail as f64 * st.f_frsize as f64)
}

/// The scene's particles and memory, estimated before it is built.
pub struct Estimate {
    /// Particles, all bodies.
    pub particles: f64,
    /// Memory \[bytes\].
    pub bytes: f64,
    /// The key that sets the largest body's resolution.
    pub key: String,
}

/// Estimates the particles and memory of a scene before it is built.
pub fn estimate(s: &Scene) -> Estimate {
    let mut particles = 0.0;
    let mut key = String::new();
    let mut largest = 0.0;
    let mut volumes = Vec::new();
    for k in 0..s.bodies.len() {
        let (n, kk) = body_particles(s, k, &mut volumes);
        particles += n;
        if n > largest {
            largest = n;
            key = kk;
        }
    }
    Estimate {
        particles,
        bytes: particles * BYTES_PER_PARTICLE,
        key,
    }
}

/// Refuses a scene whose estimated memory exceeds what the machine has available.
pub fn check_memory(s: &Scene, file: &str, available: Option<f64>) -> Result<Estimate, SceneError> {
    let e = estimate(s);
    if let Some(avail) = available {
        if e.bytes > avail {
            return Err(SceneError::new(
                file,
                e.key.clone(),
                format!(
                    "the scene needs about {:.3e} particles, about {} of memory ({} per particle), more than the {} this machine has available; lower the resolution",
                    e.particles,
                    human_bytes(e.bytes),
                    human_bytes(BYTES_PER_PARTICLE),
                    human_bytes(avail)
                ),
            ));
        }
    }
    Ok(e)
}

/// Bytes in kB, MB, GB or TB.
pub fn human_bytes(b: f64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB"];
    let mut v = b;
    let mut u = 0;
    while v >= 1000.0 && u + 1 < units.len() {
        v /= 1000.0;
        u += 1;
    }
    if u + 1 == units.len() && v >= 1000.0 {
        return format!("{b:.2e} B");
    }
    format!("{v:.1} {}", units[u])
}

/// A duration in seconds as s, min, h, days or years.
pub fn human_seconds(t: f64) -> String {
    if t < 120.0 {
        format!("{t:.1} s")
    } else if t < 7200.0 {
        format!("{:.0} min", t / 60.0)
    } else if t < 2.0 * 86400.0 {
        format!("{:.1} h", t / 3600.0)
    } else if t < 730.0 * 86400.0 {
        format!("{:.0} days", t / 86400.0)
    } else {
        format!("{:.1e} years", t / (365.25 * 86400.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(body: &str) -> Scene {
        crate::scene::parse(
            &format!("[[bodies]]\nshape = \"tetrapod\"\ntype = \"80t\"\nposition = [0.0, 0.0, 5.0]\n{body}"),
            "t.toml",
        )
        .unwrap()
    }

    #[test]
    fn the_estimate_follows_the_resolution_keys() {
        assert_eq!(estimate(&scene("particles = 500")).particles, 500.0);
        let e = estimate(&scene(""));
        assert_eq!(e.particles, 700.0);
        assert_eq!(e.key, "resolution.particles_per_block");
        // The 80t block's 700 particles come at a spacing of about 0.36 m; at 0.36 m the
        // estimate is within 20 % of the fill.
        let e = estimate(&scene("diameter = 0.36"));
        let built = crate::setup::build(&scene("diameter = 0.36"), "t.toml").unwrap();
        let n = built.bodies[0].particles as f64;
        assert!(
            (e.particles / n - 1.0).abs() < 0.2,
            "{} vs {n}",
            e.particles
        );
    }

    #[test]
    fn a_scene_beyond_the_memory_is_refused_naming_its_resolution_key() {
        let e = check_memory(&scene("particles = 10000000000"), "t.toml", Some(16e9))
            .err()
            .unwrap();
        assert_eq!(e.key, "bodies[0].particles");
        assert!(
            e.message.contains("30.0 TB") && e.message.contains("16.0 GB"),
            "{e}"
        );
        assert!(check_memory(&scene("diameter = 1e-4"), "t.toml", Some(16e9)).is_err());
        assert!(check_memory(&scene(""), "t.toml", Some(16e9)).is_ok());
    }

    #[test]
    fn durations_and_sizes_read_as_people_write_them() {
        assert_eq!(human_bytes(2.5e9), "2.5 GB");
        assert_eq!(human_seconds(90.0), "90.0 s");
        assert_eq!(human_seconds(5.0 * 3600.0), "5.0 h");
        assert_eq!(human_seconds(3.0e9), "9.5e1 years");
    }
}
