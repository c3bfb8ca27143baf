//! The `breakwater` command line: the sub-commands (clap), each with its options' one struct in
//! `breakwater::cli`, where the sub-command's work lives, and the dispatch.

use anyhow::Result;
use breakwater::cli;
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
    Run(cli::run::RunArgs),
    /// The damage curve of a breakwater scene: its realisations at several wave heights, the
    /// shares of blocks rocking, displaced, cracked and broken and the wall's damage against
    /// the stability number H / (Delta D_n); writes DIR/damage_curve.csv and .png.
    DamageCurve(cli::damage::DamageArgs),
    /// Settles a breakwater scene's blocks as rigid clumps (in the scene's water, if it has
    /// `[water]`) and writes the packed state (the blocks' poses) that `run` starts from with
    /// `breakwater.packed`.
    Pack(cli::pack::PackArgs),
    /// Checks a scene file and reports its bodies without running it.
    Check {
        /// Scene file (TOML).
        scene: PathBuf,
    },
    /// The paper's Fig. 6: a 0.5t tetrapod against a rigid wall at several velocities (tip
    /// first); prints and writes DIR/wall_sweep.csv with the Hertz estimate and a power-law fit.
    Sweep(cli::sweep::SweepArgs),
    /// Block against a concrete plate (the paper's Figs. 7-8): runs plate cases, classifies the
    /// plate's failure (bending / punching shear) and draws its faces.
    Plate(cli::plate::PlateArgs),
    /// Goda's wave pressure on a caisson breakwater's upright section: every intermediate,
    /// the pressures [Pa], the horizontal and uplift forces per metre [N/m].
    #[command(allow_negative_numbers = true)]
    Goda(cli::goda::GodaArgs),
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
    Inspect(cli::fmu::InspectArgs),
}

/// Benchmarks.
#[derive(Subcommand)]
enum Bench {
    /// Free fall of N 80t blocks onto a floor (the paper's Fig. 4 case).
    Freefall(cli::bench::FreefallArgs),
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
        Command::Run(args) => cli::run::execute(args),
        Command::Check { scene } => cli::check(&scene).map(|_| 0),
        Command::Pack(args) => cli::pack::execute(args),
        Command::DamageCurve(args) => cli::damage::execute(args),
        Command::Goda(args) => cli::goda::execute(args).map(|_| 0),
        Command::Fmu {
            which: Fmu::Inspect(args),
        } => cli::fmu::inspect(args).map(|_| 0),
        Command::Sweep(args) => cli::sweep::execute(args).map(|_| 0),
        Command::Plate(args) => cli::plate::execute(args).map(|_| 0),
        Command::Bench {
            which: Bench::Freefall(args),
        } => cli::bench::freefall(args).map(|_| 0),
    }
}
