//! An OpenFOAM case (interFoam, v1912 from Debian) as a co-simulation partner, coupled through
//! files with time-step synchronisation ([`protocol`]).
//!
//! [`OpenFoamPartner::new`] prepares a working copy of the case (the case's files, `0.orig`
//! as `0` for a fresh start), sets its controlDict's times, writes the coupling's function
//! objects (`system/breakwaterCoupling`, which the case's controlDict includes in `functions`),
//! meshes it (blockMesh, setFields) where it has no mesh, decomposes it for several ranks,
//! samples the wall patch's pressure at the start, and starts the solver in its own process
//! group. Every window:
//! - OpenFOAM's adjustable time step lands on the window's end (its function objects write
//!   with `adjustableRunTime` at the window's interval); there the `surfaces` function object
//!   writes the wall patch's face pressures, `forces` its pressure force, and `systemCall`
//!   runs the handshake script, which hands the pressures over and blocks;
//! - the master reads them, gives them as a profile over height (`wave_elevation`,
//!   `wave_pressure`: the DEM's wave inputs, the same load mapping as the Goda load; with
//!   [`PressureKind::Wave`] the still water's share taken off) and
//!   `patch_force` (OpenFOAM's own pressure force on the patch, scaled from the flume's depth
//!   to the DEM's slice), and releases OpenFOAM into the next window.
//!
//! 2D flume to 3D slice: the flume's pressures are per face height; the DEM applies them to
//! the exposed particles of its slice (any width) by their heights, so a slice `slice_width`
//! wide receives the flume's force per metre times `slice_width` (the flume is `flume_depth`
//! deep in its empty direction).
//!
//! Restart: with `resume`, the partner takes up an earlier run's working copy at
//! `start_time` (a checkpoint's, where the fluid wrote its fields: the driver sets
//! `write_interval` to the checkpoint interval), drops its later times and exchanges, and
//! goes on from there.
//!
//! OpenFOAM skips `systemCall` when run as root, so as root the solver runs as `nobody`
//! (uid/gid 65534) on a working copy it owns, through `setpriv`; the child gets SIGKILL if the
//! master dies (`--pdeathsig`), and is stopped with its process group when the partner is
//! dropped (end of run, error, Ctrl-C).

pub mod armour;
mod case;
mod process;
pub mod protocol;
pub mod table;

pub use case::coupling_dict;
use case::{
    case_gravity, check_water_density, copy_case, decompose, initial_dict, time_name,
    write_control_dict,
};
pub use process::log_tail;
use process::{chown_tree, is_root, mkfifo, run_tool, wm_project_dir};
pub use table::{OpenFoamModel, OpenFoamTable};

use super::{Partner, SignalSpec, WindowInput};
use std::io::{BufRead, Write};
use std::os::unix::fs::OpenOptionsExt;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

/// What the scene asks of an OpenFOAM partner.
#[derive(Clone, Debug)]
pub struct OpenFoamSpec {
    /// The partner's name.
    pub name: String,
    /// The case folder (left untouched).
    pub case: PathBuf,
    /// The working copy (made here; must not exist yet unless it is a restart's).
    pub work: PathBuf,
    /// The wall patch that is the structure's face.
    pub patch: String,
    /// The still water level in the case's z \[m\].
    pub still_water_level: f64,
    /// The flume's depth in its empty (2D) direction \[m\].
    pub flume_depth: f64,
    /// The DEM slice's width the patch force is scaled to \[m\].
    pub slice_width: f64,
    /// The coupling window \[s\].
    pub window: f64,
    /// The run's start \[s\] (the master's clock).
    pub start_time: f64,
    /// The run's end \[s\] (the master's clock).
    pub end_time: f64,
    /// Seconds the fluid runs alone first (the waves reach the structure), from the case's
    /// time 0: the fluid's clock is the master's plus this.
    pub spin_up: f64,
    /// How often OpenFOAM writes its fields \[s\] (a multiple of the window; restarts start
    /// from these).
    pub write_interval: f64,
    /// MPI ranks (1: serial).
    pub ranks: usize,
    /// Longest wait for one window \[s\].
    pub timeout: f64,
    /// Which pressure the partner gives.
    pub pressure: PressureKind,
    /// Take up the working copy of an earlier run at `start_time` (a restart from a
    /// checkpoint) instead of making it.
    pub resume: bool,
    /// The DEM's armour as a porous zone of the flume, and the fluid's field on it
    /// ([`armour`]).
    pub armour: Option<armour::ArmourSpec>,
}

/// The pressure the OpenFOAM partner gives the DEM.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PressureKind {
    /// OpenFOAM's `p` as it is (gauge: the still water's hydrostatic pressure included).
    Total,
    /// `p` less the still water's `rho g (swl - z)` below the still water level: the wave's
    /// pressure, what Goda's profile gives (the still water's own push is balanced on the
    /// blocks and by the water behind the caisson, which the DEM does not model). `rho` is
    /// the case's water density (checked against constant/transportProperties) and `g` its
    /// gravity (constant/g).
    Wave {
        /// The water's density \[kg/m^3\].
        rho: f64,
    },
}

/// What the solver side sends the master.
enum Event {
    /// A line from the `ready` pipe.
    Ready(String),
    /// The solver's process ended.
    Exited(String),
}

/// The OpenFOAM case as a partner (see the module's documentation).
pub struct OpenFoamPartner {
    spec: OpenFoamSpec,
    pgid: Option<u32>,
    events: Receiver<Event>,
    /// The window the solver is paused at the end of (None: running toward the next).
    paused: Option<(u64, String)>,
    /// The windows exchanged.
    window: u64,
    elevation: Vec<f64>,
    pressure: Vec<f64>,
    patch_force: f64,
    /// The still water's pressure per face and force per metre, taken off in
    /// [`PressureKind::Wave`] (zero otherwise).
    still: (Vec<f64>, f64),
    exchange_log: std::fs::File,
    /// The unread end of the patch's forces file.
    force_tail: FileTail,
    /// Wall time spent waiting on the solver, in all \[s\].
    waited: f64,
    /// Wall time of the master's own side of the exchanges (reading, parsing, releasing) \[s\].
    exchange_seconds: f64,
    /// The armour zone's coupling, if the scene has one.
    armour: Option<ArmourCoupling>,
}

/// The armour zone's state in the partner: its medium, the fluid's phases, and the forces of
/// the last window.
struct ArmourCoupling {
    porous: armour::Porous,
    phases: armour::Phases,
    gravity: f64,
    /// Per particle (x, y, z) \[N\], in the armour's order.
    forces: Vec<f64>,
    /// The sums of the resistance and the Froude-Krylov force over the particles (x, z) \[N\].
    resistance: [f64; 2],
    froude_krylov: [f64; 2],
    /// OpenFOAM's own: the porous force (x, z) and -(1 - n) times the zone's integral of
    /// dp/dx, scaled to the slice \[N\].
    porous_force: [f64; 2],
    zone_froude_krylov: f64,
    /// The fluid's velocity at the particles' centres, their volumes' mean (x, z) \[m/s\].
    velocity: [f64; 2],
    tails: [FileTail; 5],
}

/// The unread end of a growing output file (the function objects append a row per window).
#[derive(Default)]
struct FileTail {
    offset: u64,
    text: String,
}

impl FileTail {
    /// What `find` reads at time `t` in the rows written to `path` since the last call
    /// (the error names the file when it finds nothing); only the unfinished last line is
    /// kept for the next call.
    fn find<R>(
        &mut self,
        path: &Path,
        t: f64,
        find: impl FnOnce(&str, f64, f64) -> Option<R>,
    ) -> Result<R, String> {
        use std::io::{Read, Seek, SeekFrom};
        let mut f = std::fs::File::open(path)
            .map_err(|err| format!("cannot read {}: {err}", path.display()))?;
        f.seek(SeekFrom::Start(self.offset))
            .map_err(|err| err.to_string())?;
        let mut new = String::new();
        f.read_to_string(&mut new).map_err(|err| err.to_string())?;
        self.offset += new.len() as u64;
        self.text.push_str(&new);
        let tol = 1e-9 * t.abs().max(1.0);
        let found = find(&self.text, t, tol)
            .ok_or_else(|| format!("{} has no row for t = {t} s", path.display()));
        if let Some(cut) = self.text.rfind('\n') {
            self.text.drain(..=cut);
        }
        found
    }

    /// The values of the row for time `t` among the rows written since the last call.
    fn row(&mut self, path: &Path, t: f64) -> Result<Vec<f64>, String> {
        self.find(path, t, armour::probe_row)
    }
}

impl OpenFoamPartner {
    /// Prepares the working copy and starts OpenFOAM (see the module's documentation); every
    /// error names the file or the tool.
    pub fn new(spec: &OpenFoamSpec) -> Result<Self, String> {
        let name = &spec.name;
        let e = |m: String| format!("OpenFOAM partner \"{name}\": {m}");
        let s = spec;
        if !(s.window > 0.0 && s.window.is_finite()) {
            return Err(e(format!("the window must be positive (got {})", s.window)));
        }
        for (what, v) in [
            ("flume_depth", s.flume_depth),
            ("slice_width", s.slice_width),
            ("timeout", s.timeout),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(e(format!("{what} must be positive (got {v})")));
            }
        }
        let k = (s.write_interval / s.window).round();
        if k < 1.0 || (k * s.window - s.write_interval).abs() > 1e-9 * s.write_interval {
            return Err(e(format!(
                "write_interval ({} s) must be a multiple of the window ({} s)",
                s.write_interval, s.window
            )));
        }
        if s.ranks == 0 {
            return Err(e("ranks must be at least 1".into()));
        }
        let control = s.case.join("system/controlDict");
        let text = std::fs::read_to_string(&control)
            .map_err(|err| e(format!("cannot read {}: {err}", control.display())))?;
        let includes = text.lines().any(|l| {
            let l = l.trim_start();
            l.starts_with("#include") && l.contains("breakwaterCoupling")
        });
        if !includes {
            return Err(e(format!(
                "{}: its functions dictionary must include the coupling's function objects: add #includeIfPresent \"breakwaterCoupling\" inside functions {{ }}",
                control.display()
            )));
        }
        let work = s.work.clone();
        // The fluid's clock: the master's plus the spin-up.
        let t_fluid = s.start_time + s.spin_up;
        if s.resume {
            return Self::resume(s, &text, t_fluid);
        }
        if s.work.exists() {
            return Err(e(format!(
                "the working copy {} exists already (a run's folder is not reused)",
                s.work.display()
            )));
        }
        copy_case(&s.case, &work).map_err(e)?;
        if s.start_time == 0.0 && !work.join("0").exists() && work.join("0.orig").is_dir() {
            copy_case(&work.join("0.orig"), &work.join("0")).map_err(e)?;
        }
        let t0 = time_name(t_fluid);
        let first = if s.spin_up > 0.0 {
            "0".to_string()
        } else {
            t0.clone()
        };
        if !work.join(&first).exists() {
            return Err(e(format!(
                "{} has no start time folder {first} (nor 0.orig)",
                s.case.display()
            )));
        }
        if !work.join("constant/polyMesh/boundary").exists() {
            run_tool(&work, "blockMesh", &[], "log.blockMesh").map_err(e)?;
            if first == "0" && work.join("system/setFieldsDict").exists() {
                run_tool(&work, "setFields", &[], "log.setFields").map_err(e)?;
            }
        }
        if let Some(a) = &s.armour {
            prepare_armour(s, a, &first).map_err(e)?;
        }
        let write_control = |start: &str, end: f64, interval: f64| {
            write_control_dict(&work, &text, start, end, interval).map_err(e)
        };
        if s.spin_up > 0.0 {
            // The fluid alone until the waves have reached the structure, writing its fields
            // at the spin-up's end, where the coupling starts.
            write_control("0", s.spin_up, s.spin_up)?;
            std::fs::write(work.join("system/breakwaterCoupling"), "// (spin-up)\n")
                .map_err(|err| e(err.to_string()))?;
            run_tool(&work, "interFoam", &[], "log.spinUp").map_err(e)?;
            if !work.join(&t0).exists() {
                return Err(e(format!(
                    "the spin-up wrote no time folder {t0} (log.spinUp)"
                )));
            }
        }
        if s.ranks > 1 {
            decompose(&work, s.ranks).map_err(e)?;
        }
        Self::start(s, &text, t_fluid, false)
    }

    /// Takes up a working copy at a restart's time: the fluid's fields there are its start,
    /// its later times and the exchanges after it go.
    fn resume(s: &OpenFoamSpec, text: &str, t_fluid: f64) -> Result<Self, String> {
        let e = |m: String| format!("OpenFOAM partner \"{}\": {m}", s.name);
        let work = &s.work;
        let t0 = time_name(t_fluid);
        let times_in = if s.ranks > 1 {
            work.join("processor0")
        } else {
            work.to_path_buf()
        };
        if !times_in.join(&t0).is_dir() {
            return Err(e(format!(
                "cannot restart: {} has no fields at t = {t0} s (the fluid writes them at every checkpoint's time)",
                times_in.display()
            )));
        }
        let mut folders = vec![work.to_path_buf()];
        for k in 0..s.ranks.max(1) {
            folders.push(work.join(format!("processor{k}")));
        }
        for f in folders {
            for entry in std::fs::read_dir(&f).into_iter().flatten().flatten() {
                let name = entry.file_name().to_string_lossy().to_string();
                if name
                    .parse::<f64>()
                    .is_ok_and(|t| t > t_fluid + 1e-9 * t_fluid.max(1.0))
                {
                    std::fs::remove_dir_all(entry.path()).map_err(|err| e(err.to_string()))?;
                }
            }
        }
        for old in [
            "postProcessing/breakwaterPressure",
            "postProcessing/breakwaterInitial",
            "postProcessing/breakwaterArmour",
            "postProcessing/breakwaterPorous",
            "postProcessing/breakwaterZoneGradP",
        ] {
            let _ = std::fs::remove_dir_all(work.join(old));
        }
        let ex = work.join(protocol::FOLDER);
        for entry in std::fs::read_dir(&ex).into_iter().flatten().flatten() {
            let name = entry.file_name().to_string_lossy().to_string();
            if name.starts_with("fluid") {
                let _ = std::fs::remove_file(entry.path());
            }
        }
        let k0 = (s.start_time / s.window).round() as u64;
        std::fs::write(ex.join("window"), format!("{k0}\n")).map_err(|err| e(err.to_string()))?;
        Self::start(s, text, t_fluid, true)
    }

    /// Writes the coupling's dictionaries, samples the pressure at `t_fluid`, and starts the
    /// solver (`resumed`: on a copy taken up at a restart).
    fn start(s: &OpenFoamSpec, text: &str, t_fluid: f64, resumed: bool) -> Result<Self, String> {
        let e = |m: String| format!("OpenFOAM partner \"{}\": {m}", s.name);
        let work = s.work.clone();
        let t0 = time_name(t_fluid);
        write_control_dict(&work, text, &t0, s.end_time + s.spin_up, s.write_interval)
            .map_err(e)?;
        let mut dict = coupling_dict(&s.patch, s.window);
        let armour = match &s.armour {
            Some(a) => {
                // The armour's function objects before the handshake, which reads their rows.
                let points = armour::probe_points(a, s.still_water_level, 0.5 * s.flume_depth);
                let at = dict.find("breakwaterSync").unwrap_or(dict.len());
                dict.insert_str(at, &armour::function_objects(&points, &s.patch, s.window));
                Some(armour_coupling(s, a).map_err(e)?)
            }
            None => None,
        };
        std::fs::write(work.join("system/breakwaterCoupling"), dict)
            .map_err(|err| e(err.to_string()))?;
        std::fs::write(
            work.join("system/breakwaterInitial"),
            initial_dict(&s.patch),
        )
        .map_err(|err| e(err.to_string()))?;
        let boundary = std::fs::read_to_string(work.join("constant/polyMesh/boundary"))
            .map_err(|err| e(err.to_string()))?;
        if !boundary.split_whitespace().any(|w| w == s.patch.as_str()) {
            return Err(e(format!(
                "the mesh of {} has no patch \"{}\"",
                s.case.display(),
                s.patch
            )));
        }
        // The pressure at the start, and with it the faces (a restarted parallel case has its
        // fields in the processor folders only).
        let sample = [
            "-postProcess",
            "-dict",
            "system/breakwaterInitial",
            "-time",
            &t0,
        ];
        if resumed && s.ranks > 1 {
            let n = s.ranks.to_string();
            let mut args = vec!["-np", &n, "--oversubscribe", "interFoam", "-parallel"];
            args.extend(sample);
            run_tool(&work, "mpirun", &args, "log.initial").map_err(e)?;
        } else {
            run_tool(&work, "interFoam", &sample, "log.initial").map_err(e)?;
        }
        let initial = std::fs::read_dir(work.join("postProcessing/breakwaterInitial"))
            .ok()
            .and_then(|mut d| d.next())
            .and_then(|d| d.ok())
            .map(|d| d.path())
            .ok_or_else(|| e("the initial pressure sample wrote nothing (log.initial)".into()))?;
        let raw = std::fs::read_dir(&initial)
            .map_err(|err| e(err.to_string()))?
            .filter_map(|d| d.ok())
            .map(|d| d.path())
            .find(|p| p.extension().is_some_and(|x| x == "raw"))
            .ok_or_else(|| e(format!("no .raw file in {}", initial.display())))?;
        let body = std::fs::read_to_string(&raw).map_err(|err| e(err.to_string()))?;
        let first = protocol::parse_exchange(&format!(
            "# breakwater exchange: window 0 time {}\n{body}",
            t_fluid
        ))
        .map_err(|m| e(format!("{}: {m}", raw.display())))?;
        let (elevation, mut pressure) = protocol::profile(&first, s.still_water_level);
        let still = match s.pressure {
            PressureKind::Total => (vec![0.0; elevation.len()], 0.0),
            PressureKind::Wave { rho } => {
                let g = case_gravity(&work).map_err(e)?;
                check_water_density(&work, rho).map_err(e)?;
                (
                    elevation
                        .iter()
                        .map(|z| protocol::still_water_pressure(*z, rho, g))
                        .collect(),
                    protocol::still_water_force(&elevation, rho, g),
                )
            }
        };
        for (p, q) in pressure.iter_mut().zip(&still.0) {
            *p -= q;
        }
        let ex = work.join(protocol::FOLDER);
        std::fs::create_dir_all(&ex).map_err(|err| e(err.to_string()))?;
        std::fs::write(ex.join("sync.sh"), protocol::SYNC_SCRIPT)
            .map_err(|err| e(err.to_string()))?;
        let ready = ex.join(protocol::READY);
        for pipe in [ready.clone(), ex.join(protocol::RELEASE)] {
            if !pipe.exists() {
                mkfifo(&pipe).map_err(e)?;
            }
        }
        let mut exchange_log = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(ex.join("exchange.csv"))
            .map_err(|err| e(err.to_string()))?;
        if !resumed {
            writeln!(
                exchange_log,
                "window,master_time_s,fluid_time_s,faces,patch_force_N,wait_s"
            )
            .map_err(|err| e(err.to_string()))?;
        }
        let root = is_root();
        if root {
            chown_tree(&work, 65534, 65534).map_err(e)?;
            // The solver runs as nobody: every folder above the copy must let it through.
            let abs = std::fs::canonicalize(&work).map_err(|err| e(err.to_string()))?;
            for dir in abs.ancestors().skip(1) {
                use std::os::unix::fs::PermissionsExt;
                let mode = std::fs::metadata(dir)
                    .map_err(|err| e(err.to_string()))?
                    .permissions()
                    .mode();
                if mode & 0o001 == 0 {
                    return Err(e(format!(
                        "OpenFOAM runs as nobody (OpenFOAM skips systemCall as root), and nobody cannot pass through {} (mode {:o}): choose an output folder others can enter",
                        dir.display(),
                        mode & 0o777
                    )));
                }
            }
        }

        // The pipe the solver announces windows in, held open for reading and writing so that
        // its writer never waits for a reader and the reader never sees an end of file.
        let pipe = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(&ready)
            .map_err(|err| e(format!("cannot open {}: {err}", ready.display())))?;
        let (tx, events) = mpsc::channel();
        let lines = tx.clone();
        std::thread::spawn(move || {
            for line in std::io::BufReader::new(pipe).lines() {
                let Ok(line) = line else { break };
                if line == "quit" || lines.send(Event::Ready(line)).is_err() {
                    break;
                }
            }
        });

        let log =
            std::fs::File::create(work.join("log.interFoam")).map_err(|err| e(err.to_string()))?;
        let log2 = log.try_clone().map_err(|err| e(err.to_string()))?;
        let mut cmd = Command::new("setpriv");
        if root {
            cmd.args(["--reuid=65534", "--regid=65534", "--clear-groups"]);
        }
        cmd.arg("--pdeathsig=KILL").arg("--");
        if s.ranks > 1 {
            // Ranks that wait (on rank 0's handshake) yield the core instead of spinning on it:
            // the DEM needs it meanwhile.
            cmd.args(["mpirun", "-np", &s.ranks.to_string(), "--oversubscribe"]);
            cmd.args(["--mca", "mpi_yield_when_idle", "1"]);
            cmd.args(["interFoam", "-parallel"]);
        } else {
            cmd.arg("interFoam");
        }
        cmd.current_dir(&work)
            .env("WM_PROJECT_DIR", wm_project_dir())
            .env("HOME", &work)
            .stdin(Stdio::null())
            .stdout(log)
            .stderr(log2)
            .process_group(0);
        let child: Child = cmd.spawn().map_err(|err| {
            e(format!(
                "cannot start interFoam through setpriv ({err}); setpriv is in util-linux"
            ))
        })?;
        let pgid = child.id();
        std::thread::spawn(move || {
            let mut child = child;
            let status = child
                .wait()
                .map(|s| s.to_string())
                .unwrap_or_else(|err| err.to_string());
            let _ = tx.send(Event::Exited(status));
        });
        Ok(OpenFoamPartner {
            spec: s.clone(),
            pgid: Some(pgid),
            events,
            paused: None,
            window: (s.start_time / s.window).round() as u64,
            elevation,
            pressure,
            patch_force: 0.0,
            still,
            exchange_log,
            force_tail: FileTail::default(),
            waited: 0.0,
            exchange_seconds: 0.0,
            armour,
        })
    }

    /// The working copy.
    pub fn work(&self) -> &Path {
        &self.spec.work
    }

    /// The number of faces in the profile.
    pub fn faces(&self) -> usize {
        self.elevation.len()
    }

    /// Wall time waiting on OpenFOAM and of the master's side of the exchanges \[s\].
    pub fn exchange_cost(&self) -> (f64, f64) {
        (self.waited, self.exchange_seconds)
    }

    fn log_excerpt(&self) -> String {
        log_tail(&self.spec.work.join("log.interFoam"), 20)
    }

    /// Releases the solver from the window it is paused at.
    fn release(&mut self) -> Result<(), String> {
        if let Some((k, t)) = self.paused.take() {
            let path = self
                .spec
                .work
                .join(protocol::FOLDER)
                .join(protocol::RELEASE);
            // The solver opened the pipe before it announced the window: no wait here.
            let mut pipe = std::fs::OpenOptions::new()
                .write(true)
                .custom_flags(libc::O_NONBLOCK)
                .open(&path)
                .map_err(|err| {
                    format!(
                        "OpenFOAM is not waiting on {} ({err}); the end of log.interFoam:\n{}",
                        path.display(),
                        self.log_excerpt()
                    )
                })?;
            writeln!(pipe, "{k} {t}").map_err(|err| err.to_string())?;
        }
        Ok(())
    }

    /// Waits for window `k`'s end, at `t`.
    fn wait_for(&mut self, k: u64, t: f64) -> Result<protocol::FluidExchange, String> {
        let start = Instant::now();
        let timeout = Duration::from_secs_f64(self.spec.timeout);
        let line = match self.events.recv_timeout(timeout) {
            Ok(Event::Ready(line)) => line,
            Ok(Event::Exited(status)) => {
                self.pgid = None;
                return Err(format!(
                    "OpenFOAM stopped ({status}) before the end of window {k} (t = {t} s); the end of {}:\n{}",
                    self.spec.work.join("log.interFoam").display(),
                    self.log_excerpt()
                ));
            }
            Err(RecvTimeoutError::Timeout) => {
                self.stop();
                return Err(format!(
                    "OpenFOAM did not reach the end of window {k} (t = {t} s) within the timeout of {} s (stopped); the end of {}:\n{}",
                    self.spec.timeout,
                    self.spec.work.join("log.interFoam").display(),
                    self.log_excerpt()
                ));
            }
            Err(RecvTimeoutError::Disconnected) => {
                return Err("the pipe from OpenFOAM closed".into());
            }
        };
        self.waited += start.elapsed().as_secs_f64();
        let mine = Instant::now();
        let mut words = line.split_whitespace();
        let (ks, ts) = (words.next().unwrap_or(""), words.next().unwrap_or(""));
        if ts == "error" {
            return Err(format!(
                "OpenFOAM's handshake failed at window {ks}; the end of log.interFoam:\n{}",
                self.log_excerpt()
            ));
        }
        let (fk, ft): (u64, f64) = match (ks.parse(), ts.parse()) {
            (Ok(a), Ok(b)) => (a, b),
            _ => return Err(format!("OpenFOAM announced \"{line}\", not \"K T\"")),
        };
        let tol = 1e-9 * t.abs().max(1.0);
        if fk != k || (ft - t).abs() > tol {
            return Err(format!(
                "OpenFOAM is at window {fk}, t = {ft} s, where the master is at window {k}, t = {t} s: both sides must reach the same time (does the case's time step adjust, adjustTimeStep yes?)"
            ));
        }
        let file = self
            .spec
            .work
            .join(protocol::FOLDER)
            .join(format!("fluid_{k}.dat"));
        let ex = protocol::read_exchange(&file)?;
        if ex.window != k {
            return Err(format!(
                "{} is for window {}, not {k}",
                file.display(),
                ex.window
            ));
        }
        let _ = std::fs::remove_file(&file);
        self.paused = Some((fk, ts.to_string()));
        self.exchange_seconds += mine.elapsed().as_secs_f64();
        Ok(ex)
    }

    /// OpenFOAM's pressure force on the patch at `t`, read from its forces file \[N, per
    /// flume depth\].
    fn force_at(&mut self, t: f64) -> Result<[f64; 3], String> {
        // The forces function object writes into a folder named by the start time.
        let path = self.output_folder("breakwaterForce")?.join("force.dat");
        self.force_tail.find(&path, t, protocol::pressure_force_at)
    }

    /// Stops the solver's process group (TERM, then KILL).
    fn stop(&mut self) {
        if let Some(pgid) = self.pgid.take() {
            let g = -(pgid as i32);
            // SAFETY: signals to the process group the partner started.
            unsafe { libc::kill(g, libc::SIGTERM) };
            let deadline = Instant::now() + Duration::from_secs(3);
            loop {
                match self.events.recv_timeout(Duration::from_millis(200)) {
                    Ok(Event::Exited(_)) => break,
                    _ if Instant::now() > deadline => break,
                    _ => {}
                }
            }
            // SAFETY: as above; whatever is left of the group.
            unsafe { libc::kill(g, libc::SIGKILL) };
        }
    }
}

/// The file the armour's porosity is kept in, in the exchange folder (a restart reads it).
const POROSITY_FILE: &str = "armour_porosity";

/// Makes the armour's zone in the working copy (`topoSet`), measures its volume, and writes
/// its Darcy-Forchheimer source with the porosity of the DEM's particles in it (see
/// [`armour`]). `first` is the time folder the fluid starts from.
fn prepare_armour(s: &OpenFoamSpec, a: &armour::ArmourSpec, first: &str) -> Result<(), String> {
    let work = &s.work;
    if a.particles.is_empty() {
        return Err("the armour zone has no particles (which bodies does the DEM take the armour force on?)".into());
    }
    for f in [
        "constant/fvOptions",
        "system/fvOptions",
        "system/topoSetDict",
    ] {
        if work.join(f).exists() {
            return Err(format!(
                "{} has {f}: with an armour zone the partner writes it (remove it from the case)",
                s.case.display()
            ));
        }
    }
    let write = |f: &str, text: &str| {
        std::fs::write(work.join(f), text).map_err(|err| format!("cannot write {f}: {err}"))
    };
    write(
        "system/topoSetDict",
        &armour::topo_set_dict(a, s.still_water_level, s.flume_depth),
    )?;
    run_tool(work, "topoSet", &[], "log.topoSet")?;
    write("system/breakwaterZone", armour::zone_volume_dict())?;
    run_tool(
        work,
        "interFoam",
        &[
            "-postProcess",
            "-dict",
            "system/breakwaterZone",
            "-time",
            first,
        ],
        "log.zone",
    )?;
    let dir = work.join("postProcessing/breakwaterZone");
    let file = std::fs::read_dir(&dir)
        .ok()
        .and_then(|mut d| d.next())
        .and_then(|d| d.ok())
        .map(|d| d.path().join("volFieldValue.dat"))
        .ok_or_else(|| {
            format!(
                "the zone's volume sample wrote nothing in {} (log.zone)",
                dir.display()
            )
        })?;
    let text = std::fs::read_to_string(&file)
        .map_err(|err| format!("cannot read {}: {err}", file.display()))?;
    let v_zone = armour::zone_volume(&text)
        .ok_or_else(|| format!("{}: no \"# Volume\" line", file.display()))?;
    let solid: f64 = a.particles.iter().map(|p| p.volume).sum();
    let bulk = v_zone * s.slice_width / s.flume_depth;
    let n = 1.0 - solid / bulk;
    if !(0.05..=0.95).contains(&n) {
        return Err(format!(
            "the armour zone's porosity would be {n:.3} (the particles' {solid:.4e} m^3 in a zone of {v_zone:.4e} m^3 x {} m / {} m): the zone does not fit the particles (are the flume's x_origin and still water level those of the DEM?)",
            s.slice_width, s.flume_depth
        ));
    }
    let d_n = a
        .particles
        .iter()
        .map(|p| p.volume * p.nominal_diameter)
        .sum::<f64>()
        / solid;
    let porous = armour::van_gent(n, d_n, a.alpha, a.beta);
    write("constant/fvOptions", &armour::fv_options(&porous))?;
    let ex = work.join(protocol::FOLDER);
    std::fs::create_dir_all(&ex).map_err(|err| err.to_string())?;
    std::fs::write(
        ex.join(POROSITY_FILE),
        format!("{n:e} {d_n:e} {v_zone:e}\n"),
    )
    .map_err(|err| err.to_string())
}

/// The armour's coupling state at the start: its medium (from the porosity the working copy
/// was made with), the case's phases and gravity.
fn armour_coupling(s: &OpenFoamSpec, a: &armour::ArmourSpec) -> Result<ArmourCoupling, String> {
    let path = s.work.join(protocol::FOLDER).join(POROSITY_FILE);
    let text = std::fs::read_to_string(&path)
        .map_err(|err| format!("cannot read {}: {err}", path.display()))?;
    let v: Vec<f64> = text
        .split_whitespace()
        .map(|w| w.parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("{}: not \"n D_n V_zone\"", path.display()))?;
    if v.len() != 3 {
        return Err(format!("{}: not \"n D_n V_zone\"", path.display()));
    }
    let phases = case_phases(&s.work)?;
    Ok(ArmourCoupling {
        porous: armour::van_gent(v[0], v[1], a.alpha, a.beta),
        phases,
        gravity: case_gravity(&s.work)?,
        forces: vec![0.0; 3 * a.particles.len()],
        resistance: [0.0; 2],
        froude_krylov: [0.0; 2],
        porous_force: [0.0; 2],
        zone_froude_krylov: 0.0,
        velocity: [0.0; 2],
        tails: Default::default(),
    })
}

impl OpenFoamPartner {
    /// The output folder of the function object `name` for this run's start.
    fn output_folder(&self, name: &str) -> Result<PathBuf, String> {
        let dir = self.spec.work.join("postProcessing").join(name);
        let start = self.spec.start_time + self.spec.spin_up;
        std::fs::read_dir(&dir)
            .ok()
            .and_then(|d| {
                d.filter_map(|x| x.ok()).find(|x| {
                    x.file_name()
                        .to_string_lossy()
                        .parse::<f64>()
                        .is_ok_and(|t| (t - start).abs() <= 1e-9 * start.abs().max(1.0))
                })
            })
            .map(|d| d.path())
            .ok_or_else(|| format!("no output for the start in {}", dir.display()))
    }

    /// Reads the armour's samples at the fluid's time `t` and makes the particles' forces and
    /// OpenFOAM's own totals.
    fn armour_exchange(&mut self, t: f64) -> Result<(), String> {
        let Some(a) = &self.spec.armour else {
            return Ok(());
        };
        let probes = self.output_folder("breakwaterArmour")?;
        let porous = self.output_folder("breakwaterPorous")?.join("force.dat");
        let zone = self
            .output_folder("breakwaterZoneGradP")?
            .join("volFieldValue.dat");
        let c = self
            .armour
            .as_mut()
            .expect("an armour spec has its coupling");
        let [tp, tu, ta, tf, tz] = &mut c.tails;
        let p = tp.row(&probes.join("p"), t)?;
        let u = tu.row(&probes.join("U"), t)?;
        let alpha = ta.row(&probes.join("alpha.water"), t)?;
        let m = 5 * a.particles.len();
        if p.len() != m || u.len() != 3 * m || alpha.len() != m {
            return Err(format!(
                "the armour's probes gave {} pressures, {} velocity components and {} phase fractions for {m} points",
                p.len(),
                u.len(),
                alpha.len()
            ));
        }
        let u: Vec<[f64; 3]> = u.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
        let samples = armour::samples(&p, &u, &alpha, a.gradient_step);
        c.resistance = [0.0; 2];
        c.froude_krylov = [0.0; 2];
        c.velocity = [0.0; 2];
        let solid: f64 = a.particles.iter().map(|q| q.volume).sum();
        for (i, (q, s)) in a.particles.iter().zip(&samples).enumerate() {
            let (drag, fk) =
                armour::particle_force(s, q.volume, &c.porous, &c.phases, q.x[2], c.gravity);
            for k in 0..3 {
                c.forces[3 * i + k] = drag[k] + fk[k];
            }
            c.resistance[0] += drag[0];
            c.resistance[1] += drag[2];
            c.froude_krylov[0] += fk[0];
            c.froude_krylov[1] += fk[2];
            c.velocity[0] += q.volume * s.u[0] / solid;
            c.velocity[1] += q.volume * s.u[2] / solid;
        }
        let scale = self.spec.slice_width / self.spec.flume_depth;
        // forces: (total) (pressure) (viscous) (porous).
        let f = tf.row(&porous, t)?;
        if f.len() < 12 {
            return Err(format!(
                "{}: a row of {} values, not 12",
                porous.display(),
                f.len()
            ));
        }
        c.porous_force = [f[9] * scale, f[11] * scale];
        let g = tz.row(&zone, t)?;
        if g.len() < 3 {
            return Err(format!("{}: no vector in the row", zone.display()));
        }
        c.zone_froude_krylov = -(1.0 - c.porous.porosity) * g[0] * scale;
        Ok(())
    }
}

/// The case's two phases from `constant/transportProperties` (`water` and `air`, their `rho`
/// and `nu`).
fn case_phases(work: &Path) -> Result<armour::Phases, String> {
    let path = work.join("constant/transportProperties");
    let text = std::fs::read_to_string(&path)
        .map_err(|err| format!("cannot read {}: {err}", path.display()))?;
    let value = |phase: &str, key: &str| -> Result<f64, String> {
        let start = text
            .find(&format!("\n{phase}"))
            .ok_or_else(|| format!("{}: no phase {phase}", path.display()))?;
        let block = &text[start..];
        let block = &block[..block.find('}').unwrap_or(block.len())];
        block
            .lines()
            .find_map(|l| {
                let mut w = l.split_whitespace();
                (w.next() == Some(key))
                    .then(|| {
                        w.last()
                            .and_then(|v| v.trim_end_matches(';').parse::<f64>().ok())
                    })
                    .flatten()
            })
            .ok_or_else(|| format!("{}: no {key} for {phase}", path.display()))
    };
    Ok(armour::Phases {
        rho_water: value("water", "rho")?,
        rho_air: value("air", "rho")?,
        nu_water: value("water", "nu")?,
        nu_air: value("air", "nu")?,
    })
}

impl Drop for OpenFoamPartner {
    fn drop(&mut self) {
        // After the last window OpenFOAM ends by itself once released; else it is stopped.
        let at_end =
            crate::engine::reached(self.window as f64 * self.spec.window, self.spec.end_time);
        if at_end && self.release().is_ok() {
            let deadline = Instant::now() + Duration::from_secs(10);
            while Instant::now() < deadline {
                match self.events.recv_timeout(Duration::from_millis(500)) {
                    Ok(Event::Exited(_)) => {
                        self.pgid = None;
                        break;
                    }
                    Err(RecvTimeoutError::Disconnected) => break,
                    _ => {}
                }
            }
        }
        self.stop();
        // Ends the reader thread.
        let ready = self.spec.work.join(protocol::FOLDER).join(protocol::READY);
        if let Ok(mut p) = std::fs::OpenOptions::new()
            .write(true)
            .custom_flags(libc::O_NONBLOCK)
            .open(ready)
        {
            let _ = writeln!(p, "quit");
        }
    }
}

impl Partner for OpenFoamPartner {
    fn name(&self) -> &str {
        &self.spec.name
    }

    fn inputs(&self) -> Vec<SignalSpec> {
        Vec::new()
    }

    fn outputs(&self) -> Vec<SignalSpec> {
        let n = self.elevation.len();
        let mut v = vec![
            SignalSpec::new("wave_elevation", "m", n),
            SignalSpec::new("wave_pressure", "Pa", n),
            SignalSpec::new("patch_force", "N", 1),
        ];
        if let Some(c) = &self.armour {
            v.push(SignalSpec::new("armour_force", "N", c.forces.len()));
            v.push(SignalSpec::new("armour_resistance", "N", 2));
            v.push(SignalSpec::new("armour_froude_krylov", "N", 2));
            v.push(SignalSpec::new("porous_force", "N", 2));
            v.push(SignalSpec::new("zone_froude_krylov", "N", 1));
            v.push(SignalSpec::new("armour_velocity", "m/s", 2));
        }
        v
    }

    fn set_input(&mut self, _index: usize, _input: &WindowInput) -> Result<(), String> {
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        let k = self.window + 1;
        let expected = k as f64 * self.spec.window;
        if (t + h - expected).abs() > 1e-9 * expected.abs().max(1.0) {
            return Err(format!(
                "window {k} must end at {expected} s (OpenFOAM writes every {} s), not at {} s",
                self.spec.window,
                t + h
            ));
        }
        let mine = Instant::now();
        self.release()?;
        self.exchange_seconds += mine.elapsed().as_secs_f64();
        let ex = self.wait_for(k, expected + self.spec.spin_up)?;
        let mine = Instant::now();
        let (z, p) = protocol::profile(&ex, self.spec.still_water_level);
        if z.len() != self.elevation.len() {
            return Err(format!(
                "window {k}: {} face heights, where the patch had {}",
                z.len(),
                self.elevation.len()
            ));
        }
        self.elevation = z;
        self.pressure = p.iter().zip(&self.still.0).map(|(p, q)| p - q).collect();
        let f = self.force_at(expected + self.spec.spin_up)?;
        self.armour_exchange(expected + self.spec.spin_up)
            .map_err(|m| format!("window {k}, the armour: {m}"))?;
        self.patch_force = (f[0] - self.still.1 * self.spec.flume_depth) * self.spec.slice_width
            / self.spec.flume_depth;
        self.window = k;
        self.exchange_seconds += mine.elapsed().as_secs_f64();
        writeln!(
            self.exchange_log,
            "{k},{expected:.12},{},{},{:.9e},{:.6}",
            ex.time,
            ex.pressure.len(),
            self.patch_force,
            self.waited
        )
        .map_err(|err| err.to_string())?;
        Ok(())
    }

    fn output(&self, index: usize) -> Vec<f64> {
        match (index, &self.armour) {
            (0, _) => self.elevation.clone(),
            (1, _) => self.pressure.clone(),
            (2, _) => vec![self.patch_force],
            (3, Some(c)) => c.forces.clone(),
            (4, Some(c)) => c.resistance.to_vec(),
            (5, Some(c)) => c.froude_krylov.to_vec(),
            (6, Some(c)) => c.porous_force.to_vec(),
            (7, Some(c)) => vec![c.zone_froude_krylov],
            (8, Some(c)) => c.velocity.to_vec(),
            _ => unreachable!("outputs() lists only these"),
        }
    }
}
