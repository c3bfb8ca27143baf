//! The sub-commands' work: what `breakwater run`, `check`, `sweep`, `plate` and `bench` do with
//! their options, printing included. `main.rs` only parses the command line (clap) into these
//! options (each sub-command's one `Args` struct, declared here with its help) and
//! dispatches.

// The option structs' doc comments are clap's help text, where `[m]` is a unit and
// `<case>` a placeholder, not a link or a tag.
#![allow(rustdoc::broken_intra_doc_links, rustdoc::invalid_html_tags)]

pub mod args;
pub mod bench;
pub mod damage;
pub mod fmu;
pub mod goda;
pub mod pack;
pub mod plate;
pub mod run;
pub mod study;
pub mod sweep;

use crate::scene;
use anyhow::{bail, Result};

/// The threads this machine runs at once.
pub fn hardware_threads() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// The --threads value: all hardware threads when absent; at least 1 and at most the
/// machine's hardware threads (more only share the same cores, and tens of thousands of
/// threads exhaust the process's resources before the first step).
pub fn worker_threads(threads: Option<usize>) -> Result<usize> {
    let hw = hardware_threads();
    let n = threads.unwrap_or(hw);
    if n == 0 {
        bail!("--threads must be at least 1");
    }
    if n > hw {
        bail!("--threads {n}: this machine runs {hw} threads at once; give at most {hw}");
    }
    Ok(n)
}

/// Prints what a built scene will cost before it runs (memory; the longest step, steps per
/// simulated second and steps to `end`; the records and frames on the disk; a wall-time
/// estimate on the CPU, writing included), warns when the run will take very long or write
/// very much, and refuses one that cannot end or whose outputs cannot fit on the disk of
/// `out` (where the run has a folder) for all `runs` (a study's realisations each write
/// their own).
pub fn report_estimate(
    b: &crate::setup::Built,
    time: &crate::scene::TimeControl,
    end: f64,
    threads: usize,
    backend: crate::engine::Backend,
    out: Option<&std::path::Path>,
    runs: usize,
) -> Result<()> {
    use crate::setup::estimate::*;
    let particles = b.model.particles.len() as f64;
    let prep = crate::engine::prepared::Prepared::<f64>::new(&b.model)?;
    let (dt, law, contact_dt) = prep.largest_dt(&b.model);
    let io = output_cost(time, end, particles, b.bodies.len() as f64);
    // A record between two steps shortens one of them: every record can cost a step.
    let steps = end / dt + io.records;
    let wall = |steps: f64| match backend {
        crate::engine::Backend::Cpu => {
            Some(steps * particles / (PARTICLE_STEPS_PER_THREAD_S * threads as f64) + io.seconds)
        }
        // No rate of a real GPU is measured yet (BENCHMARKS.md).
        crate::engine::Backend::Gpu => None,
    };
    let took = |steps: f64| match wall(steps) {
        Some(w) => format!(" (about {})", human_seconds(w)),
        None => String::new(),
    };
    let mut line = format!(
        "estimate: {} of memory; steps of at most {dt:.3e} s ({law}): at least {:.2e} steps per simulated second, {:.2e} steps to {end} s{}",
        human_bytes(particles * BYTES_PER_PARTICLE),
        1.0 / dt,
        steps,
        took(steps)
    );
    if let Some(c) = contact_dt {
        let contact_steps = end / c + io.records;
        line += &format!(
            "; in contact steps of about {c:.3e} s, {contact_steps:.2e} steps{} if contacts last throughout",
            took(contact_steps)
        );
    }
    if wall(1.0).is_some() {
        line += &format!(
            "; times on {threads} thread(s) at {PARTICLE_STEPS_PER_THREAD_S:.0e} particle-steps/s each"
        );
    }
    println!("{line}");
    println!(
        "outputs: {} records, {} frames, about {} on disk (about {} of writing)",
        count(io.records),
        count(io.frames),
        human_bytes(io.bytes),
        human_seconds(io.seconds)
    );
    if io.records.is_nan() || io.records > MAX_STEPS {
        bail!(
            "time.output_interval {:e} s: {} records to {end} s, more than any run can take ({MAX_STEPS:.0e} steps; every record costs a step); give a longer output_interval",
            time.output_interval,
            count(io.records)
        );
    }
    if let Some(c) = contact_dt {
        if !(c > 0.0 && (end / c).is_finite()) {
            bail!(
                "bodies' velocities: the contact step at the scene's speeds is {c:.3e} s, which cannot advance the time (a speed out of range); check the bodies' velocity and angular_velocity"
            );
        }
    }
    if steps.is_nan() || steps > MAX_STEPS {
        bail!(
            "the run needs at least {steps:.2e} steps (steps of at most {dt:.3e} s, set by {law}, to {end} s), more than any run can take ({MAX_STEPS:.0e}); check the time step's keys and the materials' moduli"
        );
    }
    let all = io.bytes * runs as f64;
    let of_runs = if runs > 1 {
        format!(" for the {runs} realisations")
    } else {
        String::new()
    };
    if runs > 1 {
        println!("outputs{of_runs}: about {} on disk", human_bytes(all));
    }
    if let Some(dir) = out {
        if let Some(free) = free_disk(dir) {
            if all > free {
                bail!(
                    "time.output_interval {:e} s (and frame_interval): the outputs to {end} s would be about {}{of_runs} ({} records, {} frames of {particles} particles each), more than the {} free on the disk of {}; give a longer output_interval or frame_interval{}",
                    time.output_interval,
                    human_bytes(all),
                    count(io.records),
                    count(io.frames),
                    human_bytes(free),
                    dir.display(),
                    if runs > 1 { ", or fewer realisations" } else { "" }
                );
            }
        }
    }
    if all > LARGE_OUTPUT_BYTES {
        eprintln!(
            "warning: the outputs will take about {} on disk{of_runs} ({} records, {} frames each); a longer time.output_interval or frame_interval makes them smaller",
            human_bytes(all),
            count(io.records),
            count(io.frames)
        );
    }
    if let Some(w) = wall(steps) {
        if w > LONG_RUN_HOURS * 3600.0 {
            eprintln!(
                "warning: this run will take about {} (estimated, {:.2e} steps of {particles} particles, {} of writing); a coarser resolution, a shorter end time or fewer records shortens it",
                human_seconds(w),
                steps,
                human_seconds(io.seconds)
            );
        }
    }
    Ok(())
}

/// Writes `text` to standard output; a reader that closed the pipe early (`| head`) ends
/// the command quietly, as other Unix tools do, instead of a panic.
pub fn print_or_pipe_closed(text: &str) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => Ok(r?),
    }
}

/// A count as people read it: whole below a million, else with an exponent.
fn count(n: f64) -> String {
    if n < 1e6 {
        format!("{n:.0}")
    } else {
        format!("{n:.3e}")
    }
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
    report_estimate(
        &b,
        &s.time,
        s.time.end,
        hardware_threads(),
        s.backend,
        None,
        1,
    )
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
