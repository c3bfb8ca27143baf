//! `breakwater sweep`: the paper's Fig. 6, a 0.5t block against a rigid wall at several speeds.

use super::args::{BackendArg, BondModeArg, OrientationArg};
use crate::engine::{Backend, BondMode};
use anyhow::{bail, Context, Result};
use std::path::PathBuf;

/// What `sweep` is asked to do.
#[derive(clap::Args)]
pub struct SweepArgs {
    /// Collision velocities [m/s], comma separated.
    #[arg(long, value_delimiter = ',', default_value = "0.5,1,2,3,4")]
    pub velocities: Vec<f64>,
    /// Particles per block.
    #[arg(long, default_value_t = 700)]
    pub particles: usize,
    /// Bond law: fracture (eqs 5-13) or elastic (to separate contact stiffness from damage).
    #[arg(long, value_enum, default_value = "fracture")]
    pub bonds: BondModeArg,
    /// Impact orientations, comma separated: tip (a leg's tip face first; the Hertz
    /// comparison and the fit) and side (the block's flank first). The first is fitted.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "tip,side")]
    pub orientations: Vec<OrientationArg>,
    /// Output folder.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Backend (the peak force is sampled every step: on the GPU a read-back per step).
    #[arg(long, value_enum, default_value = "cpu")]
    pub backend: BackendArg,
    /// Area-scaled contact (materials' `contact_reference_diameter`): eq 1 holds as printed
    /// at the block's 700-particle diameter (0.077 m), where the paper calibrated
    /// E = 90 GPa, and a flat face's stiffness no longer grows with the resolution.
    #[arg(long)]
    pub area_contact: bool,
    /// Fill the block with a random packing (`resolution.packing = "random"`) instead of
    /// the FCC lattice.
    #[arg(long)]
    pub random_packing: bool,
    /// Seeds of the random packing, comma separated: each is one realisation, run at every
    /// velocity; the table gives each and their mean.
    #[arg(long, value_delimiter = ',', default_value = "0")]
    pub seeds: Vec<u64>,
    /// The bonds' dynamic increase factor of strength (materials' `strain_rate_effect`).
    #[arg(long)]
    pub strain_rate: bool,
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
        strain_rate: strain_rate_effect,
    } = args;
    let bonds: BondMode = bonds.into();
    let backend: Backend = backend.into();
    let orientations: Vec<crate::studies::wall::Orientation> =
        orientations.into_iter().map(Into::into).collect();
    let reference = area_contact.then(crate::studies::wall::paper_reference_diameter);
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
    use crate::studies::wall::{power_law, sweep, Orientation, Sweep, SweepEvent, WallVariant};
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
        let s = crate::studies::wall::wall_scene(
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
    let mut csv = String::from(
        "orientation,velocity_m_s,seed,peak_force_N,hertz_tip_force_N,contact_duration_s,steps\n",
    );
    let mut fits = String::new();
    let name = |o: Orientation| match o {
        Orientation::Tip => "tip",
        Orientation::Side => "side",
    };
    let plan = Sweep {
        velocities: &velocities,
        particles,
        bonds,
        orientations: &orientations,
        variant: WallVariant {
            contact_reference_diameter: reference,
            packing,
            seed: seeds[0],
            strain_rate_effect,
        },
        seeds: &seeds,
        backend,
    };
    let found = sweep(&plan, |event| match event {
        SweepEvent::Impact(seed, r) => {
            let name = name(r.orientation);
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
        }
        SweepEvent::Point(o, p) if p.seeds > 1 => {
            let (name, v, mean, sd) = (name(o), p.velocity, p.mean, p.sd);
            println!(
                "{:>6} {:>8.3} {:>6} {:>14.5e}   (sd {:.3e}, {:.1} %; standard error {:.1} %)",
                name,
                v,
                "mean",
                mean,
                sd,
                100.0 * sd / mean,
                100.0 * sd / mean / (p.seeds as f64).sqrt()
            );
            csv += &format!(
                "# {name} {v} m/s: mean of {} seeds {mean:.9e} N, sd {sd:.9e} N\n",
                p.seeds
            );
        }
        SweepEvent::Point(..) => {}
        SweepEvent::Series(series) => {
            if let Some((a, b)) = series.fit {
                let name = name(series.orientation);
                println!("{name} first: power law fitted to the DEM points: F = {a:.4e} v^{b:.4} (Hertz: exponent 6/5 = 1.2)");
                fits += &format!("# {name} first: fit F = a v^b: a = {a:.6e}, b = {b:.6}\n");
            }
        }
    });
    csv += &fits;
    let series: Vec<(String, Vec<(f64, f64)>)> = found
        .series
        .iter()
        .map(|s| {
            let points = s.points.iter().map(|p| (p.velocity, p.mean)).collect();
            (format!("{} first", name(s.orientation)), points)
        })
        .collect();
    let hertz = found.hertz;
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
