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

/// The memory the operating system says is available \[bytes\] (Linux's MemAvailable), if known.
pub fn available_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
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
