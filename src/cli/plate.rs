//! `breakwater plate`: the paper's Figs. 7-8, a block against a reinforced plate; one run per
//! case, or a mode map over impact speeds.

use super::args::BackendArg;
use super::worker_threads;
use crate::engine::Backend;
use crate::scene;
use anyhow::{bail, Context, Result};
use std::path::PathBuf;

/// What `plate` is asked to do.
#[derive(clap::Args)]
pub struct PlateArgs {
    /// Plate case files (e.g. cases/plate_impact_1.2.toml).
    #[arg(required = true)]
    pub cases: Vec<PathBuf>,
    /// Plate particle diameter (m) instead of the case's (a coarse run).
    #[arg(long)]
    pub plate_diameter: Option<f64>,
    /// Block particles instead of the case's.
    #[arg(long)]
    pub block_particles: Option<usize>,
    /// Plate thickness (m) instead of the case's (a sensitivity study).
    #[arg(long)]
    pub plate_thickness: Option<f64>,
    /// Reinforcement in two layers, this depth (m) below each face, instead of the case's
    /// (a sensitivity study; the paper's is one layer at mid-thickness).
    #[arg(long)]
    pub rebar_cover: Option<f64>,
    /// Turn of the plate's lattice about its normal (degrees) instead of the case's (0: the
    /// in-plane bonds along the plate's diagonals; 45: along its edges).
    #[arg(long)]
    pub lattice_angle: Option<f64>,
    /// A mode map: one run per impact speed [m/s] (comma-separated) in the case's direction;
    /// outputs <case>_v<speed>.* and the table <case>_modes.csv.
    #[arg(long, value_delimiter = ',')]
    pub velocities: Vec<f64>,
    /// End time (s) instead of the case's.
    #[arg(long)]
    pub end: Option<f64>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output folder (per case: <name>.json and <name>_faces.png).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Backend (the run reads the state every step: on the GPU a read-back per step).
    #[arg(long, value_enum, default_value = "cpu")]
    pub backend: BackendArg,
}

/// Runs the cases (or the mode map), prints and writes their results.
pub fn execute(args: PlateArgs) -> Result<()> {
    let PlateArgs {
        cases,
        plate_diameter,
        block_particles,
        plate_thickness,
        rebar_cover,
        lattice_angle,
        velocities,
        end,
        threads,
        out,
        backend,
    } = args;
    let backend: Backend = backend.into();

    use crate::studies::plate::{run_plate, PlateOptions};
    if plate_diameter.is_some_and(|d| !(d.is_finite() && d > 0.0)) {
        bail!("--plate-diameter must be a positive length in m");
    }
    if block_particles == Some(0) {
        bail!("--block-particles must be at least 1");
    }
    if plate_thickness.is_some_and(|t| !(t.is_finite() && t > 0.0)) {
        bail!("--plate-thickness must be a positive length in m");
    }
    if rebar_cover.is_some_and(|c| !(c.is_finite() && c > 0.0)) {
        bail!("--rebar-cover must be a positive length in m");
    }
    // A plate impact lasts about 10 ms: a longer end is a mistake that would run for days
    // without an estimate of its own.
    if end.is_some_and(|t| !(t.is_finite() && t > 0.0 && t <= 10.0)) {
        bail!("--end must be a time of more than 0 and at most 10 s (an impact lasts about 10 ms)");
    }
    if lattice_angle.is_some_and(|a| !(a.is_finite() && a.abs() <= 360.0)) {
        bail!("--lattice-angle must be a turn of -360 to 360 degrees");
    }
    let threads = worker_threads(threads)?;
    // Ctrl-C ends the current run with a message (the finished runs' files are written).
    let stop = super::stop_on_signals()?;
    std::fs::create_dir_all(&out).with_context(|| format!("output folder {}", out.display()))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("thread pool")?;
    if let Some(v) = velocities
        .iter()
        .find(|v| !(v.is_finite() && **v > 0.0 && **v <= 100.0))
    {
        bail!("--velocities must be positive speeds of at most 100 m/s (got {v})");
    }
    for case in &cases {
        let stem = case
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_else(|| "plate".into());
        // One run at the case's speed, or one per speed of the mode map.
        let speeds: Vec<Option<f64>> = if velocities.is_empty() {
            vec![None]
        } else {
            velocities.iter().map(|v| Some(*v)).collect()
        };
        let mut table = String::from(
                    "velocity_m_s,peak_force_n,failed,plate_bonds,broken,f_cone,f_bending,line_fraction,f_back_half,mode,first_mode,first_mode_ms,steps,wall_time_s\n",
                );
        for speed in speeds {
            let s = scene::load(case)?;
            let opt = PlateOptions {
                plate_diameter,
                thickness: plate_thickness,
                rebar_cover,
                speed,
                lattice_angle_deg: lattice_angle,
                block_particles,
                end,
                backend,
                stop: Some(stop.clone()),
            };
            let file = case.display().to_string();
            let r = pool
                .install(|| run_plate(s, &file, opt))
                .map_err(|e| anyhow::anyhow!(e))?;
            print_plate_run(&r);
            let name = match speed {
                None => stem.clone(),
                Some(v) => format!("{stem}_v{v}"),
            };
            write_plate_run(&r, &out, &name)?;
            let c = &r.classification;
            let first = r
                .history
                .iter()
                .find(|(_, h)| h.mode != crate::validation::failure_mode::FailureMode::None);
            table += &format!(
                "{},{:.6e},{},{},{},{:.4},{:.4},{:.4},{:.4},{},{},{},{},{:.1}\n",
                // The speed as given (the run's, recomputed from the block's velocity,
                // carries round-off: 0.10500000000000001).
                speed.unwrap_or(r.velocity),
                r.peak_force,
                c.failed,
                r.plate_bonds,
                r.failure_modes[3],
                c.f_cone,
                c.f_bending,
                c.line_fraction,
                c.f_back_half,
                c.mode,
                first.map_or("none".to_string(), |(_, h)| h.mode.to_string()),
                first.map_or("".to_string(), |(t, _)| format!("{:.0}", t * 1e3)),
                r.steps,
                r.wall_time_s
            );
            // Rewritten after every run, so a map stopped part-way keeps its rows.
            if !velocities.is_empty() {
                let path = out.join(format!("{stem}_modes.csv"));
                crate::output::csv::write_atomic(&path, table.as_bytes())
                    .with_context(|| path.display().to_string())?;
                println!("mode map: {}", path.display());
            }
        }
    }

    Ok(())
}

/// Prints a plate run: set-up, contact, failures, the verdict and its history.
pub fn print_plate_run(r: &crate::studies::plate::PlateRun) {
    let c = &r.classification;
    println!("{} (impact at {} m/s)", r.title, r.velocity);
    println!(
        "  plate {} particles (d {:.3} m), {} bonds + {} rebar; block {} particles",
        r.plate_particles, r.plate_diameter, r.plate_bonds, r.rebar_bonds, r.block_particles
    );
    println!(
        "  block placed at {:.4?} m (1 mm from the plate)",
        r.block_position
    );
    println!(
        "  peak force {:.4e} N, contact {:.4e} s, rebound {:.3} m/s; {} steps to {:.4} s in {:.1} s",
        r.peak_force, r.contact_duration, r.rebound_velocity, r.steps, r.time, r.wall_time_s
    );
    println!(
        "  failed bonds {} (tension {}, compression {}, shear {}; broken {})",
        c.failed, r.failure_modes[0], r.failure_modes[1], r.failure_modes[2], r.failure_modes[3]
    );
    let k = &r.crack_classification;
    println!(
        "  crack geometry: {} (crack area {:.4} m^2: in the cone {:.1} %, cone sectors {}/8, depth quarters {}/4; on the best line at {:.0} deg outside the cone {:.1} %, at the back face {}, depth span {:.3} m, opening across the line {:.2})",
        k.mode,
        k.area,
        100.0 * k.f_cone,
        k.cone_sectors,
        k.cone_quarters,
        k.line_angle_deg,
        100.0 * k.f_line,
        k.line_at_back,
        k.line_depth_span,
        k.line_opening
    );
    println!(
        "  failure mode (failed-bond count classifier): {} (in the cone {:.1} %, back half outside it {:.1} %, of those on a line at {:.0} deg {:.1} %; in the back half {:.1} %)",
        c.mode,
        100.0 * c.f_cone,
        100.0 * c.f_bending,
        c.line_angle_deg,
        100.0 * c.line_fraction,
        100.0 * c.f_back_half
    );
    let hist: Vec<String> = r
        .history
        .iter()
        .map(|(t, h)| {
            format!(
                "{:.0} ms {} ({:.0}/{:.0}/{:.0} %)",
                t * 1e3,
                h.mode,
                100.0 * h.f_cone,
                100.0 * h.f_bending,
                100.0 * h.line_fraction
            )
        })
        .collect();
    println!("  history (cone/back/line): {}", hist.join(", "));
}

/// Writes a plate run's face images and its JSON result as `<name>*` in `out`.
pub fn write_plate_run(
    r: &crate::studies::plate::PlateRun,
    out: &std::path::Path,
    name: &str,
) -> Result<()> {
    let png = out.join(format!("{name}_faces.png"));
    r.write_faces(&png, false)
        .map_err(|e| anyhow::anyhow!("{}: {e}", png.display()))?;
    let png_broken = out.join(format!("{name}_faces_broken.png"));
    r.write_faces(&png_broken, true)
        .map_err(|e| anyhow::anyhow!("{}: {e}", png_broken.display()))?;
    let json = out.join(format!("{name}.json"));
    crate::output::csv::write_atomic(&json, serde_json::to_string_pretty(r)?.as_bytes())
        .with_context(|| json.display().to_string())?;
    println!(
        "  images: {}, {}  result: {}",
        png.display(),
        png_broken.display(),
        json.display()
    );
    Ok(())
}
