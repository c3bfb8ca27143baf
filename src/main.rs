//! The `breakwater` command line.

use anyhow::{bail, Context, Result};
use breakwater::bench::freefall::{run_freefall, FreefallResult};
use breakwater::driver::{run, RunOptions};
use breakwater::engine::Backend;
use breakwater::scene;
use clap::{Parser, Subcommand};
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "breakwater",
    version,
    about = "DEM of concrete wave-dissipating blocks and caisson walls"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Runs a scene file (or the built-in default scene with `--default`, or a checkpoint with
    /// `--restart`).
    Run {
        /// Scene file (TOML).
        scene: Option<PathBuf>,
        /// Run the built-in default scene (one 80t block dropped 0.5 m).
        #[arg(long)]
        default: bool,
        /// Floating-point precision.
        #[arg(long, value_enum, default_value = "f64")]
        precision: PrecisionArg,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Output folder for timeseries.csv and summary.json.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Backend (overrides the scene's `backend`).
        #[arg(long, value_enum)]
        backend: Option<BackendArg>,
        /// Write DIR/checkpoint.json every this many simulated seconds.
        #[arg(long)]
        checkpoint_every: Option<f64>,
        /// Continue from a checkpoint (its folder is the output folder).
        #[arg(long)]
        restart: Option<PathBuf>,
        /// End time (s), overriding the scene's (e.g. to extend a restarted run).
        #[arg(long)]
        end: Option<f64>,
    },
    /// Checks a scene file and reports its bodies without running it.
    Check {
        /// Scene file (TOML).
        scene: PathBuf,
    },
    /// The paper's Fig. 6: a 0.5t tetrapod against a rigid wall at several velocities (tip
    /// first); prints and writes DIR/wall_sweep.csv with the Hertz estimate and a power-law fit.
    Sweep {
        /// Collision velocities [m/s], comma separated.
        #[arg(long, value_delimiter = ',', default_value = "0.5,1,2,3,4")]
        velocities: Vec<f64>,
        /// Particles per block.
        #[arg(long, default_value_t = 700)]
        particles: usize,
        /// Bond law: fracture (eqs 5-13) or elastic (to separate contact stiffness from damage).
        #[arg(long, value_enum, default_value = "fracture")]
        bonds: BondModeArg,
        /// Impact orientations, comma separated: tip (a leg's tip face first; the Hertz
        /// comparison and the fit) and side (the block's flank first). The first is fitted.
        #[arg(long, value_enum, value_delimiter = ',', default_value = "tip,side")]
        orientations: Vec<OrientationArg>,
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// Block against a concrete plate (the paper's Figs. 7-8): runs plate cases, classifies the
    /// plate's failure (bending / punching shear) and draws its faces.
    Plate {
        /// Plate case files (e.g. cases/plate_impact_1.2.toml).
        #[arg(required = true)]
        cases: Vec<PathBuf>,
        /// Plate particle diameter (m) instead of the case's (a coarse run).
        #[arg(long)]
        plate_diameter: Option<f64>,
        /// Block particles instead of the case's.
        #[arg(long)]
        block_particles: Option<usize>,
        /// Plate thickness (m) instead of the case's (a sensitivity study).
        #[arg(long)]
        plate_thickness: Option<f64>,
        /// Reinforcement in two layers, this depth (m) below each face, instead of the case's
        /// (a sensitivity study; the paper's is one layer at mid-thickness).
        #[arg(long)]
        rebar_cover: Option<f64>,
        /// Turn of the plate's lattice about its normal (degrees) instead of the case's (0: the
        /// in-plane bonds along the plate's diagonals; 45: along its edges).
        #[arg(long)]
        lattice_angle: Option<f64>,
        /// A mode map: one run per impact speed [m/s] (comma-separated) in the case's direction;
        /// outputs <case>_v<speed>.* and the table <case>_modes.csv.
        #[arg(long, value_delimiter = ',')]
        velocities: Vec<f64>,
        /// End time (s) instead of the case's.
        #[arg(long)]
        end: Option<f64>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Output folder (per case: <name>.json and <name>_faces.png).
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// Benchmarks.
    Bench {
        #[command(subcommand)]
        which: Bench,
    },
}

/// Backend choices on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum BackendArg {
    /// rayon on the CPU cores.
    Cpu,
    /// wgpu compute kernels (Vulkan).
    Gpu,
}

impl From<BackendArg> for Backend {
    fn from(b: BackendArg) -> Self {
        match b {
            BackendArg::Cpu => Backend::Cpu,
            BackendArg::Gpu => Backend::Gpu,
        }
    }
}

/// Precision choices on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum PrecisionArg {
    /// Double precision (the paper's choice).
    F64,
    /// Single precision.
    F32,
}

impl From<PrecisionArg> for breakwater::driver::Precision {
    fn from(p: PrecisionArg) -> Self {
        match p {
            PrecisionArg::F64 => Self::F64,
            PrecisionArg::F32 => Self::F32,
        }
    }
}

/// Which part of the block meets the wall (`sweep`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum OrientationArg {
    /// One leg pointing at the wall: its flat tip face hits.
    Tip,
    /// The standing block meets the wall with its flank.
    Side,
}

impl From<OrientationArg> for breakwater::validation::wall::Orientation {
    fn from(o: OrientationArg) -> Self {
        match o {
            OrientationArg::Tip => Self::Tip,
            OrientationArg::Side => Self::Side,
        }
    }
}

/// Bond law choices on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum BondModeArg {
    Fracture,
    Elastic,
}

#[derive(Subcommand)]
enum Bench {
    /// Free fall of N 80t blocks onto a floor (the paper's Fig. 4 case).
    Freefall {
        /// Block counts, comma separated.
        #[arg(long, value_delimiter = ',', default_value = "1,8")]
        blocks: Vec<usize>,
        /// Timed steps per measurement.
        #[arg(long, default_value_t = 200)]
        steps: u64,
        /// Thread counts, comma separated.
        #[arg(long, value_delimiter = ',', default_value = "1")]
        threads: Vec<usize>,
        /// Precisions, comma separated.
        #[arg(long, value_enum, value_delimiter = ',', default_value = "f64")]
        precision: Vec<PrecisionArg>,
        /// Particles per block.
        #[arg(long, default_value_t = 700)]
        particles: usize,
        /// Backends, comma separated; with both, the acceleration rate CPU / GPU is printed
        /// per stage and in total (the paper's Fig. 4).
        #[arg(long, value_enum, value_delimiter = ',', default_value = "cpu")]
        backend: Vec<BackendArg>,
        /// Repetitions per measurement; the median is reported with the smallest and largest.
        #[arg(long, default_value_t = 3)]
        repeat: usize,
        /// Evaluate a wave load (a pressure profile on the blocks' faces seen from upstream,
        /// periodic in time) in every step, to price the load mechanism.
        #[arg(long)]
        load: bool,
        /// Print JSON lines instead of a table.
        #[arg(long)]
        json: bool,
    },
}

fn main() {
    if let Err(e) = real_main() {
        eprintln!("error: {e:#}");
        std::process::exit(2);
    }
}

/// The --threads value: all cores when absent; at least 1.
fn worker_threads(threads: Option<usize>) -> Result<usize> {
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

fn load(path: &std::path::Path) -> Result<(scene::Scene, scene::Built)> {
    let s = scene::load(path)?;
    let b = scene::build(&s, &path.display().to_string())?;
    Ok((s, b))
}

/// Prints a plate run: set-up, contact, failures, the verdict and its history.
fn print_plate_run(r: &breakwater::validation::plate::PlateRun) {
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
    println!(
        "  failure mode: {} (in the cone {:.1} %, back half outside it {:.1} %, of those on a line at {:.0} deg {:.1} %; in the back half {:.1} %)",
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
fn write_plate_run(
    r: &breakwater::validation::plate::PlateRun,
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
    breakwater::output::csv::write_atomic(&json, serde_json::to_string_pretty(r)?.as_bytes())
        .with_context(|| json.display().to_string())?;
    println!(
        "  images: {}, {}  result: {}",
        png.display(),
        png_broken.display(),
        json.display()
    );
    Ok(())
}

fn print_bodies(b: &scene::Built) {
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
        println!(
            "  {:<12} {:<16} particles {:>6}  bonds {:>7}  d {:.4} m  volume {:.3} m^3  mass {:.2} t{}{}",
            r.name, r.kind, r.particles, r.bonds, r.diameter, r.volume, r.mass / 1e3, nominal, extra
        );
    }
}

fn real_main() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            scene,
            default,
            precision,
            threads,
            out,
            backend,
            checkpoint_every,
            restart,
            end,
        } => {
            let precision = precision.into();
            let mut backend: Option<Backend> = backend.map(Into::into);
            let (mut s, text, file, precision) = match (scene, default, &restart) {
                (Some(p), false, None) => {
                    let (s, text) = scene::load_with_text(&p)?;
                    (s, text, p.display().to_string(), precision)
                }
                (None, true, None) => {
                    let s = scene::parse(scene::DEFAULT_SCENE, "<built-in default>")?;
                    (
                        s,
                        scene::DEFAULT_SCENE.to_string(),
                        "<built-in default>".to_string(),
                        precision,
                    )
                }
                (None, false, Some(ck)) => {
                    let h =
                        breakwater::driver::checkpoint_header(ck).map_err(anyhow::Error::msg)?;
                    if let Some(b) = backend {
                        if b != h.backend {
                            bail!(
                                "{}: the checkpoint is of the {} backend; a restart continues on it (leave out --backend)",
                                ck.display(),
                                h.backend.name()
                            );
                        }
                    }
                    backend = Some(h.backend);
                    (
                        scene::parse(&h.scene_text, &h.scene_file)?,
                        h.scene_text,
                        h.scene_file,
                        h.precision,
                    )
                }
                _ => bail!("give one of: a scene file, --default, or --restart CHECKPOINT"),
            };
            if let Some(t) = end {
                if !(t.is_finite() && t > 0.0) {
                    bail!("--end must be a positive time in seconds, got {t}");
                }
                s.time.end = t;
            }
            if let Some(c) = checkpoint_every {
                if !(c.is_finite() && c > 0.0) {
                    bail!("--checkpoint-every must be a positive time in seconds, got {c}");
                }
            }
            let b = scene::build(&s, &file)?;
            let threads = worker_threads(threads)?;
            // SIGINT / SIGTERM: finish the current step, write a checkpoint, flush, exit 130.
            let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
            for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
                signal_hook::flag::register(sig, stop.clone())
                    .context("installing the signal handler")?;
            }
            println!("{}", s.title);
            print_bodies(&b);
            let out = restart
                .as_ref()
                .and_then(|ck| ck.parent().map(|p| p.to_path_buf()))
                .unwrap_or(out);
            let opts = RunOptions {
                precision,
                threads,
                out: Some(out.clone()),
                progress: std::io::stderr().is_terminal(),
                backend: backend.unwrap_or(s.backend),
                checkpoint_every,
                stop: Some(stop),
                scene_text: text,
                scene_file: file,
            };
            let result = match &restart {
                Some(ck) => breakwater::driver::restart(&s, &b, &opts, ck),
                None => run(&s, &b, &opts),
            };
            match result {
                Ok(summary) => {
                    print!("{}", summary.text());
                    println!(
                        "outputs: {} (run.nc, timeseries.csv, summary.json)",
                        out.display()
                    );
                }
                Err(e @ breakwater::driver::RunError::Interrupted { .. }) => {
                    eprintln!("{e}");
                    std::process::exit(130);
                }
                Err(e) => return Err(anyhow::Error::new(e).context("run failed")),
            }
        }
        Command::Sweep {
            velocities,
            particles,
            bonds,
            orientations,
            out,
        } => {
            let bonds = match bonds {
                BondModeArg::Fracture => breakwater::engine::BondMode::Fracture,
                BondModeArg::Elastic => breakwater::engine::BondMode::Elastic,
            };
            if velocities.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                bail!("--velocities must be positive speeds in m/s");
            }
            std::fs::create_dir_all(&out)
                .with_context(|| format!("output folder {}", out.display()))?;
            use breakwater::validation::wall::{impact, power_law, Orientation};
            if orientations.is_empty() {
                bail!("--orientations needs at least one of tip, side");
            }
            println!(
                "{:>6} {:>8} {:>14} {:>14} {:>10} {:>12}",
                "first", "v [m/s]", "F_DEM [N]", "F_Hertz [N]", "ratio", "contact [s]"
            );
            let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
            let mut hertz = Vec::new();
            let mut csv = String::from(
                "orientation,velocity_m_s,peak_force_N,hertz_tip_force_N,contact_duration_s,steps\n",
            );
            let mut fits = String::new();
            for &o in &orientations {
                let o: Orientation = o.into();
                let name = match o {
                    Orientation::Tip => "tip",
                    Orientation::Side => "side",
                };
                let mut rows = Vec::new();
                for &v in &velocities {
                    let r = impact(v, particles, bonds, o);
                    println!(
                        "{:>6} {:>8.3} {:>14.5e} {:>14.5e} {:>10.3} {:>12.4e}",
                        name,
                        r.velocity,
                        r.peak_force,
                        r.hertz_force,
                        r.peak_force / r.hertz_force,
                        r.duration
                    );
                    csv += &format!(
                        "{name},{},{:.9e},{:.9e},{:.9e},{}\n",
                        r.velocity, r.peak_force, r.hertz_force, r.duration, r.steps
                    );
                    rows.push((v, r.peak_force));
                    if hertz.len() < velocities.len() {
                        hertz.push((v, r.hertz_force));
                    }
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
                breakwater::output::plot::force_velocity_png(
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
            breakwater::output::csv::write_atomic(&path, csv.as_bytes())
                .with_context(|| path.display().to_string())?;
            println!("table: {}", path.display());
        }
        Command::Plate {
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
        } => {
            use breakwater::validation::plate::{run_plate, PlateOptions};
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
            if end.is_some_and(|t| !(t.is_finite() && t > 0.0)) {
                bail!("--end must be a positive time in s");
            }
            let threads = worker_threads(threads)?;
            std::fs::create_dir_all(&out)
                .with_context(|| format!("output folder {}", out.display()))?;
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .context("thread pool")?;
            if velocities.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                bail!("--velocities must be positive speeds in m/s");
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
                    let first = r.history.iter().find(|(_, h)| {
                        h.mode != breakwater::validation::failure_mode::FailureMode::None
                    });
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
                        breakwater::output::csv::write_atomic(&path, table.as_bytes())
                            .with_context(|| path.display().to_string())?;
                        println!("mode map: {}", path.display());
                    }
                }
            }
        }
        Command::Check { scene } => {
            let (s, b) = load(&scene)?;
            println!("{}: ok ({})", scene.display(), s.title);
            print_bodies(&b);
        }
        Command::Bench { which } => {
            match which {
                Bench::Freefall {
                    blocks,
                    steps,
                    threads,
                    precision,
                    particles,
                    backend,
                    repeat,
                    json,
                    load,
                } => {
                    let backend: Vec<Backend> = backend.into_iter().map(Into::into).collect();
                    if !json {
                        println!(
                        "{:>4} {:>6} {:>8} {:>8} {:>4} {:>5} {:>10} {:>10} {:>10} {:>10} {:>10} {:>21} {:>12} {:>12} {:>12}",
                        "be", "blocks", "particle", "bonds", "thr", "prec", "Grid[s]", "Force[s]", "Move[s]", "Dt[s]", "wall[s]", "(min..max)", "p-steps/s", "b-steps/s", "b-st/s/thr"
                    );
                        println!("(b-steps count the intact bonds of each step; wall is the median total over the repeats)");
                    }
                    let mut all: Vec<FreefallResult> = Vec::new();
                    for &p in &precision {
                        let p = p.into();
                        for &n in &blocks {
                            for &be in &backend {
                                let thread_list: Vec<usize> = if be == Backend::Gpu {
                                    vec![1]
                                } else {
                                    threads.clone()
                                };
                                for &t in &thread_list {
                                    let r =
                                        run_freefall(be, n, particles, steps, t, p, repeat, load)?;
                                    if json {
                                        println!("{}", serde_json::to_string(&r)?);
                                    } else {
                                        println!(
                                        "{:>4} {:>6} {:>8} {:>8} {:>4} {:>5} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>21} {:>12.4e} {:>12.4e} {:>12.4e}",
                                        r.backend.name(),
                                        r.blocks,
                                        r.particles,
                                        r.bonds,
                                        r.threads,
                                        r.precision,
                                        r.stage_seconds[0].1,
                                        r.stage_seconds[1].1,
                                        r.stage_seconds[2].1,
                                        r.stage_seconds[3].1,
                                        r.total_seconds,
                                        format!("({:.4}..{:.4})", r.total_min_max.0, r.total_min_max.1),
                                        r.particle_steps_per_s,
                                        r.bond_steps_per_s,
                                        r.bond_steps_per_s_per_thread
                                    );
                                    }
                                    all.push(r);
                                }
                            }
                        }
                    }
                    if backend.contains(&Backend::Cpu) && backend.contains(&Backend::Gpu) && !json {
                        println!("\nacceleration rate (CPU time / GPU time, CPU with {} thread(s)); GPU: {}", threads[0], all.iter().find(|r| r.backend == Backend::Gpu).map(|r| r.device.clone()).unwrap_or_default());
                        println!(
                            "{:>6} {:>5} {:>11} {:>15} {:>14} {:>12} {:>8}",
                            "blocks",
                            "prec",
                            "UpdateGrid",
                            "ForceParticles",
                            "MoveParticles",
                            "DetermineDt",
                            "total"
                        );
                        for c in all
                            .iter()
                            .filter(|r| r.backend == Backend::Cpu && r.threads == threads[0])
                        {
                            if let Some(g) = all.iter().find(|r| {
                                r.backend == Backend::Gpu
                                    && r.blocks == c.blocks
                                    && r.precision == c.precision
                            }) {
                                let rate = |k: usize| {
                                    c.stage_seconds[k].1 / g.stage_seconds[k].1.max(1e-12)
                                };
                                println!(
                                    "{:>6} {:>5} {:>11.2} {:>15.2} {:>14.2} {:>12.2} {:>8.2}",
                                    c.blocks,
                                    c.precision,
                                    rate(0),
                                    rate(1),
                                    rate(2),
                                    rate(3),
                                    c.total_seconds / g.total_seconds
                                );
                            }
                        }
                    }
                }
            }
        }
    }
    Ok(())
}
