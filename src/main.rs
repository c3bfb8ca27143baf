//! The `breakwater` command line: parses the arguments (clap) and dispatches to `breakwater::cli`,
//! where the sub-commands' work lives.

use anyhow::Result;
use breakwater::cli;
use breakwater::engine::{Backend, BondMode};
use clap::{Parser, Subcommand};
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
        /// Run the built-in default scene (a small breakwater slice under one Goda wave cycle).
        #[arg(long)]
        default: bool,
        /// Floating-point precision (default f64; a restart takes its checkpoint's).
        #[arg(long, value_enum)]
        precision: Option<PrecisionArg>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Output folder for run.nc, timeseries.csv and summary.json (default "out"; a restart
        /// continues in its checkpoint's folder).
        #[arg(long)]
        out: Option<PathBuf>,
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
        /// A [breakwater] scene: how many realisations (each packed from its own seed).
        #[arg(long, default_value_t = 1)]
        realisations: usize,
        /// A [breakwater] scene: the first realisation's seed (default the scene's); the
        /// others take the next seeds.
        #[arg(long)]
        seed: Option<u64>,
        /// A [breakwater] scene: realisations run at once, each on threads / jobs worker
        /// threads (default: as many as there are realisations and threads).
        #[arg(long)]
        jobs: Option<usize>,
        /// Replace an earlier run's outputs in --out (without it such a folder is refused).
        #[arg(long)]
        overwrite: bool,
    },
    /// Settles a breakwater scene's blocks as rigid clumps and writes the packed state (the
    /// blocks' poses) that `run` starts from with `breakwater.packed`.
    Pack {
        /// Scene file with a [breakwater] table.
        scene: PathBuf,
        /// Output file (default: packed_seed<S>.json beside the scene).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Seed, overriding the scene's (each seed is one realisation's packing).
        #[arg(long)]
        seed: Option<u64>,
        /// Largest simulated packing time [s].
        #[arg(long, default_value_t = 8.0)]
        max_time: f64,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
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
        /// Backend (the peak force is sampled every step: on the GPU a read-back per step).
        #[arg(long, value_enum, default_value = "cpu")]
        backend: BackendArg,
        /// Area-scaled contact (materials' `contact_reference_diameter`): eq 1 holds as printed
        /// at the block's 700-particle diameter (0.077 m), where the paper calibrated
        /// E = 90 GPa, and a flat face's stiffness no longer grows with the resolution.
        #[arg(long)]
        area_contact: bool,
        /// Fill the block with a random packing (`resolution.packing = "random"`) instead of
        /// the FCC lattice.
        #[arg(long)]
        random_packing: bool,
        /// Seeds of the random packing, comma separated: each is one realisation, run at every
        /// velocity; the table gives each and their mean.
        #[arg(long, value_delimiter = ',', default_value = "0")]
        seeds: Vec<u64>,
        /// The bonds' dynamic increase factor of strength (materials' `strain_rate_effect`).
        #[arg(long)]
        strain_rate: bool,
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
        /// Backend (the run reads the state every step: on the GPU a read-back per step).
        #[arg(long, value_enum, default_value = "cpu")]
        backend: BackendArg,
    },
    /// Goda's wave pressure on a caisson breakwater's upright section: every intermediate,
    /// the pressures [Pa], the horizontal and uplift forces per metre [N/m].
    #[command(allow_negative_numbers = true)]
    Goda {
        /// Design wave height H_D = H_max [m] (or give --h13 to derive it).
        #[arg(long)]
        hd: Option<f64>,
        /// Wave period [s] (Goda's T_max ~ T_1/3).
        #[arg(long)]
        t: f64,
        /// Water depth at the structure [m].
        #[arg(long)]
        h: f64,
        /// Depth of the caisson's base below the still water level, h' [m].
        #[arg(long = "h-prime")]
        h_prime: f64,
        /// Depth above the armour of the mound's berm, d [m].
        #[arg(long)]
        d: f64,
        /// Crest freeboard above the still water level, h_c [m].
        #[arg(long)]
        hc: f64,
        /// Wave angle to the breakwater's normal [deg].
        #[arg(long, default_value_t = 0.0)]
        beta: f64,
        /// Significant wave height H_1/3 [m]: gives h_b = h + 5 H_1/3 tan(theta) and, without
        /// --hd, H_max = min(1.8 H_1/3, the breaking height at h_b).
        #[arg(long)]
        h13: Option<f64>,
        /// Sea bed slope tan(theta) in front of the breakwater.
        #[arg(long, default_value_t = 0.0)]
        slope: f64,
        /// Berm width B_M [m] (for --takahashi).
        #[arg(long)]
        bm: Option<f64>,
        /// Takahashi's impulsive pressure coefficient: alpha2 becomes max(alpha2, alpha_I).
        #[arg(long)]
        takahashi: bool,
        /// Modification factors lambda1, lambda2, lambda3 (hydrostatic, dynamic, uplift).
        #[arg(long, value_delimiter = ',', num_args = 3, default_value = "1,1,1")]
        lambda: Vec<f64>,
        /// The factors for a caisson covered by wave-dissipating blocks (overrides --lambda).
        #[arg(long)]
        covered: bool,
        /// Water density [kg/m^3].
        #[arg(long, default_value_t = breakwater::physics::goda::SEA_WATER_DENSITY)]
        rho: f64,
        /// Caisson width B [m] (for the uplift force).
        #[arg(long, default_value_t = breakwater::physics::goda::DEFAULT_CAISSON_WIDTH)]
        b: f64,
        /// Print JSON (keys l, eta_star, alpha1, alpha2, alpha3, alpha_i, p1..p4, pu, fh, fu).
        #[arg(long)]
        json: bool,
    },
    /// Benchmarks.
    Bench {
        #[command(subcommand)]
        which: Bench,
    },
    /// FMUs (Functional Mock-up Units) for co-simulation.
    Fmu {
        #[command(subcommand)]
        which: Fmu,
    },
}

/// FMU commands.
#[derive(Subcommand)]
enum Fmu {
    /// Prints an FMU's FMI version, model, generation tool, capabilities, default experiment
    /// and every variable (causality, variability, type, unit, start), without loading it.
    Inspect {
        /// The .fmu archive.
        file: std::path::PathBuf,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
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
        /// Fill the blocks with a random packing (`resolution.packing = "random"`) instead of
        /// the FCC lattice, to price it.
        #[arg(long)]
        random_packing: bool,
        /// Print JSON lines instead of a table.
        #[arg(long)]
        json: bool,
    },
}

fn main() {
    match real_main() {
        Ok(0) => std::process::exit(0),
        Ok(code) => exit_now(code),
        Err(e) => {
            eprintln!("error: {e:#}");
            exit_now(2);
        }
    }
}

/// Ends a run that failed or was interrupted without the C libraries' exit handlers: every
/// file of ours is closed (or its close failed) by now, and HDF5's handler, closing a file
/// whose write failed (a full disk), crashes in `H5F__close_cb` (exit 139 instead of the
/// error). Standard output is flushed first.
fn exit_now(code: i32) -> ! {
    use std::io::Write;
    let _ = std::io::stdout().flush();
    let _ = std::io::stderr().flush();
    // SAFETY: _exit ends the process; nothing runs after it.
    unsafe { libc::_exit(code) }
}

fn real_main() -> Result<i32> {
    let cli = Cli::parse();
    // Commands that only print (no files of their own) end quietly when their reader closes
    // the pipe (`| head`), as Unix tools do, instead of panicking in a print.
    if matches!(cli.command, Command::Check { .. } | Command::Bench { .. }) {
        // SAFETY: restores the default disposition of one signal before any thread starts.
        unsafe {
            libc::signal(libc::SIGPIPE, libc::SIG_DFL);
        }
    }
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
            realisations,
            seed,
            jobs,
            overwrite,
        } => cli::run::execute(cli::run::RunArgs {
            realisations,
            seed,
            jobs,
            overwrite,
            scene,
            default,
            precision: precision.map(Into::into),
            threads,
            out,
            backend: backend.map(Into::into),
            checkpoint_every,
            restart,
            end,
        }),
        Command::Check { scene } => cli::check(&scene).map(|_| 0),
        Command::Pack {
            scene,
            out,
            seed,
            max_time,
            threads,
        } => cli::pack::execute(&scene, out, seed, max_time, threads),
        Command::Goda {
            hd,
            t,
            h,
            h_prime,
            d,
            hc,
            beta,
            h13,
            slope,
            bm,
            takahashi,
            lambda,
            covered,
            rho,
            b,
            json,
        } => cli::goda::execute(
            breakwater::physics::goda::GodaInput {
                hd,
                t,
                h,
                h_prime,
                d,
                hc,
                beta,
                h13,
                slope,
                bm,
                takahashi,
                lambda: [lambda[0], lambda[1], lambda[2]],
                rho,
                b,
            },
            covered,
            json,
        )
        .map(|_| 0),
        Command::Fmu {
            which: Fmu::Inspect { file, json },
        } => cli::fmu::inspect(&file, json).map(|_| 0),
        Command::Sweep {
            velocities,
            particles,
            bonds,
            orientations,
            out,
            backend,
            area_contact,
            random_packing,
            seeds,
            strain_rate,
        } => cli::sweep::execute(cli::sweep::SweepArgs {
            area_contact,
            random_packing,
            seeds,
            strain_rate_effect: strain_rate,
            velocities,
            particles,
            bonds: match bonds {
                BondModeArg::Fracture => BondMode::Fracture,
                BondModeArg::Elastic => BondMode::Elastic,
            },
            orientations: orientations.into_iter().map(Into::into).collect(),
            out,
            backend: backend.into(),
        })
        .map(|_| 0),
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
            backend,
        } => cli::plate::execute(cli::plate::PlateArgs {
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
            backend: backend.into(),
        })
        .map(|_| 0),
        Command::Bench {
            which:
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
                    random_packing,
                },
        } => cli::bench::freefall(cli::bench::FreefallArgs {
            random_packing,
            blocks,
            steps,
            threads,
            precision: precision.into_iter().map(Into::into).collect(),
            particles,
            backend: backend.into_iter().map(Into::into).collect(),
            repeat,
            json,
            load,
        })
        .map(|_| 0),
    }
}
