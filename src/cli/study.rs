//! `breakwater run` of a `[breakwater]` scene: realisations packed and run, `jobs` at once on
//! threads / jobs worker threads each (the results do not depend on the thread count), a folder
//! per realisation and a table over all of them.

use crate::driver::{Precision, RunOptions};
use crate::engine::Backend;
use crate::studies::breakwater::{realisation, Realisation};
use anyhow::{bail, Context, Result};
use std::io::IsTerminal;
use std::path::PathBuf;

/// What the study is asked to do.
pub struct StudyArgs {
    /// The parsed scene.
    pub scene: crate::scene::Scene,
    /// Its text.
    pub text: String,
    /// Its file.
    pub file: String,
    /// Realisations.
    pub realisations: usize,
    /// First seed (default the scene's).
    pub seed: Option<u64>,
    /// Precision (f64 only).
    pub precision: Precision,
    /// Worker threads.
    pub threads: usize,
    /// Realisations run at once (default: min(realisations, threads)).
    pub jobs: Option<usize>,
    /// Replace an earlier study's outputs in `out`.
    pub overwrite: bool,
    /// Output folder.
    pub out: PathBuf,
    /// Backend.
    pub backend: Backend,
    /// Checkpoint interval.
    pub checkpoint_every: Option<f64>,
}

/// The columns of `summary.csv`, one row per realisation and one over all (means).
pub const SUMMARY_HEADER: &str = "seed,blocks,damaged_blocks,failed_bonds_blocks,broken_bonds_blocks,wall_failed_bonds,wall_broken_bonds,failed_dropping,failed_rocking,failed_hit,failed_wave,split_blocks,max_displacement_m,max_rocking_deg,impacts_block_block,impacts_block_caisson,peak_impact_force_N,peak_wave_force_N,peak_wall_force_N,peak_caisson_reaction_N,peak_wall_moment_Nm,deformable_blocks,steps,energy_dissipated_J,packing_s,run_wall_s,failed_settling,wall_failed_impact,wall_failed_settling,max_settling_displacement_m,wave_start_s";

fn summary_row(r: &Realisation) -> Vec<f64> {
    let sum = |f: &dyn Fn(&crate::studies::breakwater::BlockRecord) -> f64| -> f64 {
        r.blocks.iter().map(f).sum()
    };
    let max = |f: &dyn Fn(&crate::studies::breakwater::BlockRecord) -> f64| -> f64 {
        r.blocks.iter().map(f).fold(0.0, f64::max)
    };
    let bb = r.impacts.iter().filter(|i| !i.against_caisson).count();
    vec![
        r.blocks.len() as f64,
        r.blocks.iter().filter(|b| b.failed > 0).count() as f64,
        sum(&|b| b.failed as f64),
        sum(&|b| b.broken as f64),
        r.wall_failed as f64,
        r.wall_broken as f64,
        sum(&|b| b.failures_by_cause[0] as f64),
        sum(&|b| b.failures_by_cause[1] as f64),
        sum(&|b| b.failures_by_cause[2] as f64),
        sum(&|b| b.failures_by_cause[3] as f64),
        r.split_blocks.len() as f64,
        max(&|b| b.max_displacement),
        max(&|b| b.rocking_deg),
        bb as f64,
        (r.impacts.len() - bb) as f64,
        r.impacts.iter().map(|i| i.peak_force).fold(0.0, f64::max),
        r.peak_wave_force,
        r.peak_wall_force,
        r.peak_caisson_reaction,
        r.peak_wall_moment,
        r.blocks
            .iter()
            .filter(|b| b.deformable_from.is_some())
            .count() as f64,
        r.stats.steps as f64,
        r.energy_dissipated,
        r.seconds.0,
        r.seconds.1,
        sum(&|b| b.failures_by_cause[4] as f64),
        r.wall_failed_impact as f64,
        r.wall_failed_settling as f64,
        max(&|b| b.settling_displacement),
        r.wave_start,
    ]
}

/// Runs the realisations; returns the exit code.
pub fn execute(a: StudyArgs) -> Result<i32> {
    if a.precision != Precision::F64 {
        bail!("a breakwater study runs in f64 (leave out --precision f32)");
    }
    if a.realisations == 0 || a.realisations > 100 {
        bail!("--realisations must be 1 to 100, got {}", a.realisations);
    }
    // The folder first: a bad or busy --out is an error before minutes of packing.
    let mode = if a.overwrite {
        crate::output::folder::Mode::Overwrite
    } else {
        crate::output::folder::Mode::New
    };
    let _claim = crate::output::folder::Claim::take(&a.out, mode)?;
    let first = a.seed.unwrap_or(a.scene.seed);
    let stop = super::stop_on_signals()?;
    println!("{}", a.scene.title);
    println!(
        "{} realisation(s) from seed {first}: each packs its blocks (rigid, dropped to rest), then runs {:.2} s under the wave load",
        a.realisations, a.scene.time.end
    );
    // The run phase's cost, from the scene as laid out (before packing).
    let laid_out = crate::setup::build(&a.scene, &a.file)?;
    super::report_estimate(
        &laid_out,
        &a.scene.time,
        a.scene.time.end,
        a.threads,
        a.backend,
        Some(&a.out),
        a.realisations,
    )?;
    drop(laid_out);
    let opts = RunOptions {
        precision: a.precision,
        threads: a.threads,
        out: None,
        progress: std::io::stderr().is_terminal(),
        backend: a.backend,
        checkpoint_every: a.checkpoint_every,
        stop: Some(stop),
        scene_text: a.text.clone(),
        scene_file: a.file.clone(),
        // The study's folder was cleared above; each realisation's folder is new.
        overwrite: false,
    };
    let jobs = a
        .jobs
        .unwrap_or(a.realisations.min(a.threads))
        .clamp(1, a.realisations);
    if jobs > a.threads {
        bail!(
            "--jobs {jobs} is more than the {} worker threads",
            a.threads
        );
    }
    let opts = RunOptions {
        threads: a.threads / jobs,
        progress: opts.progress && jobs == 1,
        ..opts
    };
    if jobs > 1 {
        println!(
            "{jobs} realisations at a time, {} worker thread(s) each",
            opts.threads
        );
    }
    // Realisations taken from a shared counter by `jobs` workers; results by index.
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<std::sync::Mutex<Option<Result<Realisation, crate::driver::RunError>>>> = (0
        ..a.realisations)
        .map(|_| std::sync::Mutex::new(None))
        .collect();
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                if k >= a.realisations {
                    break;
                }
                let seed = first + k as u64;
                let dir = a.out.join(format!("realisation_seed{seed}"));
                // The packing too runs on this job's share of the threads.
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(opts.threads)
                    .build()
                    .expect("thread pool");
                let r = pool.install(|| realisation(&a.scene, &a.file, seed, &dir, &opts));
                let failed = r.is_err();
                *results[k].lock().expect("no poisoning") = Some(r);
                if failed {
                    // Stop the others at their next step (an error or an interrupt).
                    if let Some(s) = &opts.stop {
                        s.store(true, std::sync::atomic::Ordering::SeqCst);
                    }
                    break;
                }
            });
        }
    });
    let mut rows = Vec::new();
    let mut interrupted = false;
    for (k, slot) in results.into_iter().enumerate() {
        let seed = first + k as u64;
        let dir = a.out.join(format!("realisation_seed{seed}"));
        let r = match slot.into_inner().expect("no poisoning") {
            None => continue,
            Some(Ok(r)) => r,
            Some(Err(e @ crate::driver::RunError::Interrupted { .. })) => {
                eprintln!("{e}");
                interrupted = true;
                continue;
            }
            Some(Err(e)) => {
                return Err(anyhow::Error::new(e).context(format!("realisation seed {seed}")))
            }
        };
        println!(
            "seed {seed}: packed in {:.2} s simulated ({}), run {:.1} s wall; {} of {} blocks damaged, wall {} failed bonds, {} impacts; {}",
            r.packing_time,
            if r.packed_at_rest { "at rest" } else { "NOT at rest" },
            r.seconds.1,
            r.blocks.iter().filter(|b| b.failed > 0).count(),
            r.blocks.len(),
            r.wall_failed,
            r.impacts.len(),
            dir.display()
        );
        if r.wave_start > 0.0 {
            println!(
                "    settling before the wave (to {:.2} s): blocks moved up to {:.4} m and turned up to {:.3} deg, {} failed bonds in the blocks, {} in the wall; the wave's response below is measured from there",
                r.wave_start,
                r.blocks.iter().map(|b| b.settling_displacement).fold(0.0, f64::max),
                r.blocks.iter().map(|b| b.settling_rotation_deg).fold(0.0, f64::max),
                r.blocks.iter().map(|b| b.failures_by_cause[4]).sum::<u32>(),
                r.wall_failed_settling
            );
        }
        if r.wall_failed_impact > 0 {
            println!(
                "    the caisson wall: {} of its {} failed bonds failed while a block was striking it",
                r.wall_failed_impact, r.wall_failed
            );
        }
        println!(
            "    the caisson wall's load: peak {:.3} MN along x, peak overturning moment about the heel {:.2} MN m",
            r.peak_wall_force / 1e6,
            r.peak_wall_moment / 1e6
        );
        for b in r.blocks.iter().filter(|b| b.failed > 0) {
            println!(
                "    {}: {} failed, {} broken bonds, moved {:.3} m, rocked {:.2} deg: {}",
                b.name, b.failed, b.broken, b.max_displacement, b.rocking_deg, b.how
            );
        }
        if !r.split_blocks.is_empty() {
            println!("    split: {}", r.split_blocks.join(", "));
        }
        rows.push((seed, summary_row(&r)));
    }
    if interrupted || rows.len() < a.realisations {
        // The finished realisations keep their folders; no table over an incomplete set.
        return Ok(130);
    }
    let n = rows.len() as f64;
    let cols = rows[0].1.len();
    let mean: Vec<f64> = (0..cols)
        .map(|c| rows.iter().map(|r| r.1[c]).sum::<f64>() / n)
        .collect();
    let mut csv = format!("{SUMMARY_HEADER}\n");
    let fmt = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.6}"))
            .collect::<Vec<_>>()
            .join(",")
    };
    for (seed, r) in &rows {
        csv.push_str(&format!("{seed},{}\n", fmt(r)));
    }
    csv.push_str(&format!("mean,{}\n", fmt(&mean)));
    let path = a.out.join("summary.csv");
    crate::output::csv::write_atomic(&path, csv.as_bytes())
        .with_context(|| format!("writing {}", path.display()))?;
    println!(
        "\n{:>6} {:>7} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8} {:>10}",
        "seed",
        "damaged",
        "failed",
        "wall",
        "dropping",
        "rocking",
        "impacts",
        "rock deg",
        "peak F MN"
    );
    for (seed, r) in rows
        .iter()
        .map(|(s, r)| (s.to_string(), r))
        .chain([("mean".to_string(), &mean)])
    {
        println!(
            "{seed:>6} {:>7.1} {:>9.1} {:>9.1} {:>9.1} {:>9.1} {:>8.1} {:>8.2} {:>10.3}",
            r[1],
            r[2],
            r[4],
            r[6],
            r[7],
            r[13] + r[14],
            r[12],
            r[15] / 1e6
        );
    }
    println!("outputs: {} (summary.csv; per realisation: scene.toml, packed.json, run.nc, forces.csv, blocks.csv, impacts.csv, forces.png, block_damage.png, cross_section.png)", a.out.display());
    Ok(0)
}
