//! The sub-commands' work: what `breakwater run`, `check`, `sweep`, `plate` and `bench` do with
//! their options, printing included. `main.rs` only parses the command line (clap) into these
//! options and dispatches; nothing here knows about clap.

pub mod bench;
pub mod goda;
pub mod pack;
pub mod plate;
pub mod run;
pub mod study;
pub mod sweep;

use crate::scene;
use anyhow::{bail, Result};

/// The --threads value: all cores when absent; at least 1.
pub fn worker_threads(threads: Option<usize>) -> Result<usize> {
    let n = threads.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    if n == 0 {
        bail!("--threads must be at least 1");
    }
    Ok(n)
}

/// A flag that SIGINT and SIGTERM set: a run given it finishes its step, flushes its outputs
/// (and writes a checkpoint where it has a folder) and stops.
pub fn stop_on_signals() -> Result<std::sync::Arc<std::sync::atomic::AtomicBool>> {
    use anyhow::Context;
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, stop.clone()).context("installing the signal handler")?;
    }
    Ok(stop)
}

/// Loads and builds a scene file.
pub fn load(path: &std::path::Path) -> Result<(scene::Scene, crate::setup::Built)> {
    let s = scene::load(path)?;
    let b = crate::setup::build(&s, &path.display().to_string())?;
    Ok((s, b))
}

/// `breakwater check`: validates a scene and reports its bodies without running it.
pub fn check(path: &std::path::Path) -> Result<()> {
    let (s, b) = load(path)?;
    println!("{}: ok ({})", path.display(), s.title);
    print_bodies(&b);
    Ok(())
}

/// Prints the bodies of a built scene: particles, bonds, diameter, volume, mass against nominal.
pub fn print_bodies(b: &crate::setup::Built) {
    for r in &b.bodies {
        let nominal = r
            .nominal_mass
            .map(|m| {
                format!(
                    " (nominal {:.1} t, {:+.1} %)",
                    m / 1e3,
                    100.0 * (r.mass / m - 1.0)
                )
            })
            .unwrap_or_default();
        let mut extra = String::new();
        if r.supported_particles > 0 {
            extra += &format!("  supported {}", r.supported_particles);
        }
        if r.rebar_bonds > 0 {
            extra += &format!("  rebar bonds {}", r.rebar_bonds);
        }
        if let (Some(p), Some(f)) = (r.crack_force, r.release_force) {
            extra += &format!(
                "  rigid until loaded to {:.3} MN ({:.2} of the leg's crack force {:.3} MN)",
                f / 1e6,
                f / p,
                p / 1e6
            );
        }
        println!(
            "  {:<12} {:<16} particles {:>6}  bonds {:>7}  d {:.4} m  volume {:.3} m^3  mass {:.2} t{}{}",
            r.name, r.kind, r.particles, r.bonds, r.diameter, r.volume, r.mass / 1e3, nominal, extra
        );
    }
}
