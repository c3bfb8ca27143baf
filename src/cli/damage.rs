//! `breakwater damage-curve`: a `[breakwater]` scene's realisations at several wave heights
//! (`studies::damage`), each first without the wave (the control, H = 0), a folder per height
//! and seed, and the curve as CSV, a plot and a table.

use crate::driver::{Precision, RunOptions};
use crate::engine::Backend;
use crate::studies::breakwater::{
    realisation, realisation_settling_until, wave_start, Realisation, CAUSE_DROPPING,
};
use crate::studies::damage::{
    control_scene, csv, height_row, plot, scene_at_height, stability_number,
    stands_without_the_wave, Outcome, Thresholds,
};
use anyhow::{bail, Context, Result};
use std::path::PathBuf;

/// The heights `damage-curve` runs unless told \[m\]: up to the default scene's breaking
/// limit. Its wave (T = 12 s in h = 15 m, stream function kinematics) breaks above 10.62 m, the
/// highest wave of its length, so the curve cannot go higher at this depth and period (the
/// step narrows to 1 m below that limit).
pub const DEFAULT_HEIGHTS: [f64; 5] = [4.0, 6.0, 8.0, 9.0, 10.0];

/// What `damage-curve` is asked to do.
#[derive(clap::Args)]
pub struct DamageArgs {
    /// Scene file with a [breakwater] table (default: the built-in default scene).
    pub scene: Option<PathBuf>,
    /// Wave heights H [m], comma-separated (each sets [morison] height and [wave.goda] hd); a
    /// height above the breaking limit of the scene's period and depth is refused.
    #[arg(long, value_delimiter = ',', default_values_t = DEFAULT_HEIGHTS.to_vec())]
    pub heights: Vec<f64>,
    /// Realisations per height (seeds from the scene's, or --seed).
    #[arg(long, default_value_t = 1)]
    pub realisations: usize,
    /// The first realisation's seed (default the scene's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output folder.
    #[arg(long, default_value = "damage")]
    pub out: PathBuf,
    /// Replace an earlier study's outputs in --out.
    #[arg(long)]
    pub overwrite: bool,
    /// Half the range of the rotation about the axis that counts as rocking [deg].
    #[arg(long, default_value_t = 0.5)]
    pub rocking_deg: f64,
    /// The displacement that counts as displaced, in nominal diameters D_n.
    #[arg(long, default_value_t = 0.1)]
    pub displaced_dn: f64,
    /// Skip the control runs without the wave (H = 0): every realisation is then counted,
    /// also one whose slope slumps under its own weight, whose damage is not the wave's.
    #[arg(long)]
    pub no_control: bool,
}

/// Runs the curve; returns the exit code.
pub fn execute(a: DamageArgs) -> Result<i32> {
    let (text, file) = match &a.scene {
        Some(p) => (
            std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?,
            p.display().to_string(),
        ),
        None => (
            crate::scene::DEFAULT_SCENE.to_string(),
            "<built-in default>".to_string(),
        ),
    };
    let scene = crate::scene::parse(&text, &file)?;
    if scene.breakwater.is_none() {
        bail!("{file}: the damage curve needs a [breakwater] scene");
    }
    if a.heights.is_empty() || a.heights.iter().any(|h| !(h.is_finite() && *h > 0.0)) {
        bail!(
            "--heights must be positive numbers of metres (got {:?})",
            a.heights
        );
    }
    if a.realisations == 0 || a.realisations > 100 {
        bail!("--realisations must be 1 to 100, got {}", a.realisations);
    }
    let th = Thresholds {
        rocking_deg: a.rocking_deg,
        displaced_dn: a.displaced_dn,
    };
    if !(th.rocking_deg > 0.0 && th.displaced_dn > 0.0) {
        bail!("--rocking-deg and --displaced-dn must be positive");
    }
    // Every height's scene builds (Miche's limit, Goda's checks) before minutes of running.
    let mut scenes = Vec::new();
    for &h in &a.heights {
        let s = scene_at_height(&scene, h).map_err(|m| anyhow::anyhow!("{file}: {m}"))?;
        let built =
            crate::setup::build(&s, &file).with_context(|| format!("the scene at H = {h} m"))?;
        scenes.push((h, s, built));
    }
    // The blocks' nominal diameter and density, the water's density.
    let block = scenes[0]
        .2
        .bodies
        .iter()
        .find(|b| b.name.starts_with("block_"))
        .context("the scene has no blocks")?;
    let (dn, rho_c) = (block.volume.cbrt(), block.mass / block.volume);
    let rho_w = scene
        .loads
        .iter()
        .find(|t| t.model.table() == "water" || t.model.table() == "morison")
        .and_then(|t| t.value.get("density").and_then(|d| d.as_float()))
        .unwrap_or(1030.0);
    let mode = if a.overwrite {
        crate::output::folder::Mode::Overwrite
    } else {
        crate::output::folder::Mode::New
    };
    let _claim = crate::output::folder::Claim::take(&a.out, mode)?;
    let threads = super::worker_threads(a.threads)?;
    let stop = super::stop_on_signals()?;
    let first = a.seed.unwrap_or(scene.seed);
    println!("{}", scene.title);
    println!(
        "damage curve: H = {:?} m, {} realisation(s) each from seed {first}{}; D_n = {dn:.3} m, Delta = {:.3}; rocking from {} deg (half range), displaced from {} D_n",
        a.heights,
        a.realisations,
        if a.no_control {
            ", no control runs"
        } else {
            ", each first without the wave (the control, H = 0)"
        },
        rho_c / rho_w - 1.0,
        th.rocking_deg,
        th.displaced_dn
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("thread pool")?;
    let opts = RunOptions {
        precision: Precision::F64,
        threads,
        out: None,
        progress: false,
        backend: Backend::Cpu,
        checkpoint_every: None,
        stop: Some(stop.clone()),
        scene_text: text.clone(),
        scene_file: file.clone(),
        overwrite: false,
    };
    let report = |h: f64, seed: u64, r: &Realisation| {
        println!(
            "H = {h} m, seed {seed}: largest displacement {:.3} m, rocking {:.2} deg, {} of {} blocks cracked after the settling ({} dropping onto a block), wall {} failed bonds ({} while a block struck it, {} settling), {} impacts ({:.0} s)",
            r.blocks.iter().map(|b| b.max_displacement).fold(0.0, f64::max),
            r.blocks.iter().map(|b| b.rocking_deg).fold(0.0, f64::max),
            r.blocks.iter().filter(|b| b.failed_after_settling() > 0).count(),
            r.blocks.len(),
            r.blocks.iter().filter(|b| b.failures_by_cause[CAUSE_DROPPING] > 0).count(),
            r.wall_failed,
            r.wall_failed_impact,
            r.wall_failed_settling,
            r.impacts.len(),
            r.seconds.0 + r.seconds.1
        );
    };
    let seeds: Vec<u64> = (0..a.realisations as u64).map(|k| first + k).collect();
    let mut rows = Vec::new();
    // The controls first: a realisation whose slope does not stand without the wave is left
    // out (and its heights not run).
    let mut standing = seeds.clone();
    if !a.no_control {
        let control = control_scene(&scene);
        let settled_at = wave_start(&scene);
        let mut runs = Vec::new();
        standing.clear();
        for &seed in &seeds {
            let dir = a.out.join(format!("H0_seed{seed}"));
            let r = pool
                .install(|| {
                    realisation_settling_until(&control, &file, seed, &dir, &opts, settled_at)
                })
                .with_context(|| format!("the control (no wave), seed {seed}"))?;
            report(0.0, seed, &r);
            match stands_without_the_wave(&Outcome::from(&r), dn, th) {
                Ok(()) => {
                    standing.push(seed);
                    runs.push(r);
                }
                Err(why) => println!("seed {seed} is left out of the curve: {why}"),
            }
        }
        let excluded = seeds.len() - standing.len();
        if standing.is_empty() {
            bail!(
                "no realisation's slope stands without the wave (seeds {seeds:?}; the control runs are in {}/H0_seed*): the curve would show the slopes' own collapse, not the wave's damage; try more realisations, or --no-control to count them anyway",
                a.out.display()
            );
        }
        let outcomes: Vec<Outcome> = runs.iter().map(Outcome::from).collect();
        rows.push(height_row(0.0, 0.0, &outcomes, excluded, dn, th));
    }
    let excluded = seeds.len() - standing.len();
    for (h, s, _) in &scenes {
        let mut runs: Vec<Realisation> = Vec::new();
        for &seed in &standing {
            let dir = a.out.join(format!("H{h}_seed{seed}"));
            let r = pool
                .install(|| realisation(s, &file, seed, &dir, &opts))
                .with_context(|| format!("H = {h} m, seed {seed}"))?;
            report(*h, seed, &r);
            runs.push(r);
        }
        let outcomes: Vec<Outcome> = runs.iter().map(Outcome::from).collect();
        rows.push(height_row(
            *h,
            stability_number(*h, rho_c, rho_w, dn),
            &outcomes,
            excluded,
            dn,
            th,
        ));
    }
    let table = csv(&rows);
    let path = a.out.join("damage_curve.csv");
    crate::output::csv::write_atomic(&path, table.as_bytes())
        .with_context(|| format!("writing {}", path.display()))?;
    let png = a.out.join("damage_curve.png");
    plot(
        &png,
        &rows,
        // Short: the scene's long title would not fit the plot's width.
        "damage against the stability number H / (Delta D_n)",
    )
    .map_err(|e| anyhow::anyhow!("{}: {e}", png.display()))?;
    println!("\n{table}");
    println!("outputs: {} and {}", path.display(), png.display());
    Ok(0)
}
