//! `breakwater sweep`: the paper's Fig. 6, a 0.5t block against a rigid wall at several speeds.

use crate::engine::{Backend, BondMode};
use anyhow::{bail, Context, Result};
use std::path::PathBuf;

/// What `sweep` is asked to do.
pub struct SweepArgs {
    /// Impact speeds [m/s].
    pub velocities: Vec<f64>,
    /// Particles per block.
    pub particles: usize,
    /// Bond law.
    pub bonds: BondMode,
    /// Orientations; the first is fitted and plotted.
    pub orientations: Vec<crate::validation::wall::Orientation>,
    /// Output folder.
    pub out: PathBuf,
    /// Backend.
    pub backend: Backend,
    /// Area-scaled contact with the paper's reference diameter.
    pub area_contact: bool,
    /// A random packing instead of the FCC lattice.
    pub random_packing: bool,
    /// The random packing's seeds (realisations); each runs at every velocity.
    pub seeds: Vec<u64>,
    /// The bonds' dynamic increase factor of strength.
    pub strain_rate_effect: bool,
}

/// Runs the sweep, prints the table and writes `wall_sweep.csv` and `wall_sweep.png`.
pub fn execute(args: SweepArgs) -> Result<()> {
    let SweepArgs {
        velocities,
        particles,
        bonds,
        orientations,
        out,
        backend,
        area_contact,
        random_packing,
        seeds,
        strain_rate_effect,
    } = args;
    let reference = area_contact.then(crate::validation::wall::paper_reference_diameter);
    if let Some(d) = reference {
        println!("area-scaled contact, reference diameter {d:.4} m");
    }
    if seeds.is_empty() {
        bail!("--seeds needs at least one seed");
    }
    if seeds.len() > 1 && !random_packing {
        bail!("--seeds with more than one seed needs --random-packing (the FCC block has one realisation)");
    }
    let packing = if random_packing {
        crate::scene::PackingKind::Random
    } else {
        crate::scene::PackingKind::Fcc
    };

    // The block starts 1 mm from the wall and the run ends at 0.1 s: below 0.05 m/s it would
    // end before the contact is over; above 100 m/s no wave throws a block.
    if let Some(v) = velocities
        .iter()
        .find(|v| !(v.is_finite() && (0.05..=100.0).contains(*v)))
    {
        bail!("--velocities must be positive speeds of 0.05 to 100 m/s (got {v}; the block starts 1 mm from the wall, the run ends at 0.1 s)");
    }
    if particles == 0 {
        bail!("--particles must be at least 1 (particles per block)");
    }
    std::fs::create_dir_all(&out).with_context(|| format!("output folder {}", out.display()))?;
    use crate::validation::regression::mean_sd;
    use crate::validation::wall::{impact_on, power_law, Orientation, WallVariant};
    if orientations.is_empty() {
        bail!("--orientations needs at least one of tip, side");
    }
    // The scene is checked (its memory among the rest) before the first impact, not inside it.
    {
        let variant = WallVariant {
            contact_reference_diameter: reference,
            packing,
            seed: seeds[0],
            strain_rate_effect,
        };
        let s = crate::validation::wall::wall_scene(
            velocities[0],
            particles,
            bonds,
            orientations[0],
            &variant,
        );
        crate::setup::estimate::check_memory(
            &s,
            "--particles",
            crate::setup::estimate::available_memory(),
        )?;
    }
    println!(
        "{:>6} {:>8} {:>6} {:>14} {:>14} {:>10} {:>12}",
        "first", "v [m/s]", "seed", "F_DEM [N]", "F_Hertz [N]", "ratio", "contact [s]"
    );
    let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    let mut hertz = Vec::new();
    let mut csv = String::from(
        "orientation,velocity_m_s,seed,peak_force_N,hertz_tip_force_N,contact_duration_s,steps\n",
    );
    let mut fits = String::new();
    for &o in &orientations {
        let name = match o {
            Orientation::Tip => "tip",
            Orientation::Side => "side",
        };
        let mut rows = Vec::new();
        for &v in &velocities {
            let mut peaks = Vec::with_capacity(seeds.len());
            for &seed in &seeds {
                let variant = WallVariant {
                    contact_reference_diameter: reference,
                    packing,
                    seed,
                    strain_rate_effect,
                };
                let r = impact_on(backend, v, particles, bonds, o, &variant);
                println!(
                    "{:>6} {:>8.3} {:>6} {:>14.5e} {:>14.5e} {:>10.3} {:>12.4e}",
                    name,
                    r.velocity,
                    seed,
                    r.peak_force,
                    r.hertz_force,
                    r.peak_force / r.hertz_force,
                    r.duration
                );
                csv += &format!(
                    "{name},{},{seed},{:.9e},{:.9e},{:.9e},{}\n",
                    r.velocity, r.peak_force, r.hertz_force, r.duration, r.steps
                );
                peaks.push(r.peak_force);
                if hertz.len() < velocities.len() && peaks.len() == 1 {
                    hertz.push((v, r.hertz_force));
                }
            }
            let (mean, sd) = mean_sd(&peaks);
            if seeds.len() > 1 {
                println!(
                    "{:>6} {:>8.3} {:>6} {:>14.5e}   (sd {:.3e}, {:.1} %; standard error {:.1} %)",
                    name,
                    v,
                    "mean",
                    mean,
                    sd,
                    100.0 * sd / mean,
                    100.0 * sd / mean / (peaks.len() as f64).sqrt()
                );
                csv += &format!(
                    "# {name} {v} m/s: mean of {} seeds {mean:.9e} N, sd {sd:.9e} N\n",
                    peaks.len()
                );
            }
            rows.push((v, mean));
        }
        if rows.len() >= 2 {
            let (a, b) = power_law(&rows);
            println!("{name} first: power law fitted to the DEM points: F = {a:.4e} v^{b:.4} (Hertz: exponent 6/5 = 1.2)");
            fits += &format!("# {name} first: fit F = a v^b: a = {a:.6e}, b = {b:.6}\n");
        }
        series.push((format!("{name} first"), rows));
    }
    csv += &fits;
    if series[0].1.len() >= 2 {
        let fit = power_law(&series[0].1);
        let png = out.join("wall_sweep.png");
        crate::output::plot::force_velocity_png(
            &png,
            &series,
            &hertz,
            fit,
            "0.5t tetrapod against a rigid wall (Fig. 6)",
        )
        .map_err(|e| anyhow::anyhow!("{}: {e}", png.display()))?;
        println!("plot: {}", png.display());
    }
    let path = out.join("wall_sweep.csv");
    crate::output::csv::write_atomic(&path, csv.as_bytes())
        .with_context(|| path.display().to_string())?;
    println!("table: {}", path.display());

    Ok(())
}
