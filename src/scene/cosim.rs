//! The scene's `[cosim]` table: the run as a co-simulation master (see `cosim`).
//!
//! ```toml
//! [cosim]
//! window = 0.01                 # s; divides time.output_interval and time.end
//! ordering = "gauss-seidel"     # or "jacobi"
//! extrapolation = "linear"      # or "constant"
//! goda = "goda"                 # the built-in Goda wave (the scene's [wave]) as a partner
//!
//! [cosim.dem]                   # what the DEM partner ("dem") takes and gives
//! wave = true                   # wave_elevation, wave_pressure (exposure from [wave])
//! wave_points = 3
//! wave_factor = false           # wave_factor, a time factor on the profile
//! wall = "caisson_body"         # a plane a partner moves: wall_displacement in,
//! wall_direction = [1, 0, 0]    # wall_force and wall_position out (default: -normal)
//!
//! [[cosim.fmu]]
//! name = "caisson"
//! file = "target/fmu/caisson.fmu"   # relative to the scene file
//! parameters = { mass = 2e6 }
//! units = {}                    # for variables whose model description gives none
//!
//! [[cosim.connect]]
//! from = "dem.wall_force"
//! to = "caisson.force"
//!
//! [cosim.openfoam]              # an OpenFOAM case as a partner (see cosim::openfoam)
//! name = "flume"                # default "openfoam"
//! case = "openfoam_flume"       # the case folder, relative to the scene file
//! patch = "caisson"             # the wall patch that is the structure's face
//! still_water_level = 15.0      # in the case's z [m]
//! flume_depth = 1.0             # the 2D case's depth in its empty direction [m]
//! slice_width = 20.0            # the DEM slice's width the patch force is scaled to [m]
//! ranks = 1                     # MPI ranks (decomposePar, mpirun)
//! timeout = 120                 # longest wait for one window [s]
//! write_interval = 1.0          # OpenFOAM writes its fields [s] (default: time.end)
//! spin_up = 48.0                # the fluid alone first [s]: its clock = the run's + this
//! pressure = "wave"             # p less the still water's rho g (swl - z); or "total"
//! water_density = 1030.0        # for "wave" [kg/m^3]: the case's water rho
//! ```

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The `[cosim]` table.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CosimSpec {
    /// The coupling window \[s\].
    pub window: f64,
    /// "gauss-seidel" (default) or "jacobi".
    #[serde(default = "default_ordering")]
    pub ordering: String,
    /// "linear" (default) or "constant".
    #[serde(default = "default_extrapolation")]
    pub extrapolation: String,
    /// Iterated coupling (absent: explicit).
    #[serde(default)]
    pub iterate: Option<IterateSpec>,
    /// The name of a built-in Goda partner made from the scene's `[wave]` (absent: none).
    #[serde(default)]
    pub goda: Option<String>,
    /// The DEM partner's signals.
    #[serde(default)]
    pub dem: DemSpec,
    /// FMU partners.
    #[serde(default)]
    pub fmu: Vec<FmuPartnerSpec>,
    /// Connections `from = "partner.output"`, `to = "partner.input"`.
    #[serde(default)]
    pub connect: Vec<ConnectSpec>,
    /// An OpenFOAM case as a partner.
    #[serde(default)]
    pub openfoam: Option<OpenFoamPartnerSpec>,
}

/// `[cosim.openfoam]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpenFoamPartnerSpec {
    /// The partner's name (default "openfoam").
    #[serde(default = "openfoam_name")]
    pub name: String,
    /// The case folder, relative to the scene file.
    pub case: String,
    /// The wall patch that is the structure's face.
    pub patch: String,
    /// The still water level in the case's z \[m\].
    pub still_water_level: f64,
    /// The 2D case's depth in its empty direction \[m\] (default 1).
    #[serde(default = "one")]
    pub flume_depth: f64,
    /// The DEM slice's width \[m\].
    pub slice_width: f64,
    /// MPI ranks (default 1).
    #[serde(default = "one_rank")]
    pub ranks: usize,
    /// Longest wait for one window \[s\] (default 120).
    #[serde(default = "two_minutes")]
    pub timeout: f64,
    /// How often OpenFOAM writes its fields \[s\] (default: the run's end).
    #[serde(default)]
    pub write_interval: Option<f64>,
    /// "wave" (default): OpenFOAM's p less the still water's rho g (swl - z); "total": p as
    /// it is.
    #[serde(default = "wave_pressure")]
    pub pressure: String,
    /// The water's density for "wave" \[kg/m^3\] (default 1030; must be the case's).
    #[serde(default = "sea_water")]
    pub water_density: f64,
    /// Seconds the fluid runs alone before the coupling starts (the waves travel to the
    /// structure); its clock is the run's plus this (default 0).
    #[serde(default)]
    pub spin_up: f64,
}

fn wave_pressure() -> String {
    "wave".into()
}
fn sea_water() -> f64 {
    1030.0
}
fn openfoam_name() -> String {
    "openfoam".into()
}
fn one() -> f64 {
    1.0
}
fn one_rank() -> usize {
    1
}
fn two_minutes() -> f64 {
    120.0
}

fn default_ordering() -> String {
    "gauss-seidel".into()
}
fn default_extrapolation() -> String {
    "linear".into()
}

/// `[cosim.iterate]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IterateSpec {
    /// Most passes per window.
    pub max: usize,
    /// Tolerance on the exchanged values' change, relative.
    pub tol: f64,
    /// Aitken's relaxation (default true).
    #[serde(default = "yes")]
    pub aitken: bool,
    /// The first or fixed relaxation factor (default 0.5).
    #[serde(default = "half")]
    pub omega: f64,
}

fn yes() -> bool {
    true
}
fn half() -> f64 {
    0.5
}

/// `[cosim.dem]`.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DemSpec {
    /// Take the wave profile (needs `[wave]` for the exposure).
    pub wave: bool,
    /// The profile's points (default 3, Goda's corners).
    pub wave_points: Option<usize>,
    /// Take a time factor on the profile.
    pub wave_factor: bool,
    /// The name of the plane a partner moves.
    pub wall: Option<String>,
    /// The wall's displacement direction (default: against its normal, into the wall).
    pub wall_direction: Option<[f64; 3]>,
}

/// One `[[cosim.fmu]]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FmuPartnerSpec {
    /// The partner's name.
    pub name: String,
    /// The .fmu archive (relative to the scene file).
    pub file: String,
    /// Parameters by variable name.
    #[serde(default)]
    pub parameters: BTreeMap<String, f64>,
    /// Start values by variable name.
    #[serde(default)]
    pub start: BTreeMap<String, f64>,
    /// Units for variables without one in the model description.
    #[serde(default)]
    pub units: BTreeMap<String, String>,
    /// Ask for the FMU's debug log.
    #[serde(default)]
    pub logging: bool,
}

/// One `[[cosim.connect]]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConnectSpec {
    /// "partner.output".
    pub from: String,
    /// "partner.input".
    pub to: String,
}

/// A connection's end: (partner, signal).
pub type End = (String, String);

impl ConnectSpec {
    /// The (partner, signal) pairs of both ends; the message names the bad one.
    pub fn ends(&self) -> Result<(End, End), String> {
        let split = |s: &str, key: &str| -> Result<(String, String), String> {
            match s.split_once('.') {
                Some((p, v)) if !p.is_empty() && !v.is_empty() => Ok((p.into(), v.into())),
                _ => Err(format!("{key} must be \"partner.signal\" (got \"{s}\")")),
            }
        };
        Ok((split(&self.from, "from")?, split(&self.to, "to")?))
    }
}

/// The name of the DEM partner in connections.
pub const DEM: &str = "dem";

impl CosimSpec {
    /// The load models' tables whose load the DEM partner applies in the run's place
    /// (`dem.wave`: the wave's exposure with its partners' profile).
    pub fn tables_taken(&self) -> Vec<&'static str> {
        if self.dem.wave {
            vec![crate::loads::wave::TABLE]
        } else {
            Vec::new()
        }
    }

    /// Checks the table against the scene's times and tables; the error is (key, message).
    pub fn check(
        &self,
        end: f64,
        output_interval: f64,
        has_wave: bool,
    ) -> Result<(), (String, String)> {
        let e = |k: &str, m: String| Err((format!("cosim.{k}"), m));
        if !(self.window.is_finite() && self.window > 0.0) {
            return e(
                "window",
                format!("must be a positive time in s (got {})", self.window),
            );
        }
        let divides = |t: f64| {
            let n = (t / self.window).round();
            n >= 1.0 && (n * self.window - t).abs() <= 1e-9 * t
        };
        if !divides(output_interval) {
            return e(
                "window",
                format!(
                    "{} s must divide time.output_interval ({output_interval} s): the records fall on window ends",
                    self.window
                ),
            );
        }
        if !divides(end) {
            return e(
                "window",
                format!(
                    "{} s must divide time.end ({end} s): an FMU with a fixed communication step cannot take a shorter last window",
                    self.window
                ),
            );
        }
        if !matches!(self.ordering.as_str(), "gauss-seidel" | "jacobi") {
            return e(
                "ordering",
                format!(
                    "must be \"gauss-seidel\" or \"jacobi\" (got \"{}\")",
                    self.ordering
                ),
            );
        }
        if !matches!(self.extrapolation.as_str(), "linear" | "constant") {
            return e(
                "extrapolation",
                format!(
                    "must be \"linear\" or \"constant\" (got \"{}\")",
                    self.extrapolation
                ),
            );
        }
        if (self.dem.wave || self.goda.is_some()) && !has_wave {
            return e(
                if self.dem.wave { "dem.wave" } else { "goda" },
                "needs the scene's [wave] table (which bodies the wave loads, its direction, the still water level)".into(),
            );
        }
        if self.dem.wave_factor && !self.dem.wave {
            return e("dem.wave_factor", "needs dem.wave = true".into());
        }
        let mut names = vec![DEM.to_string()];
        names.extend(self.goda.iter().cloned());
        if let Some(o) = &self.openfoam {
            if names.contains(&o.name) {
                return e(
                    "openfoam.name",
                    format!("two partners are named \"{}\"", o.name),
                );
            }
            names.push(o.name.clone());
            for (k, v) in [
                ("slice_width", o.slice_width),
                ("flume_depth", o.flume_depth),
                ("timeout", o.timeout),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return e(
                        &format!("openfoam.{k}"),
                        format!("must be a positive number (got {v})"),
                    );
                }
            }
            if !matches!(o.pressure.as_str(), "wave" | "total") {
                return e(
                    "openfoam.pressure",
                    format!("must be \"wave\" or \"total\" (got \"{}\")", o.pressure),
                );
            }
            if !(o.water_density.is_finite() && o.water_density > 0.0) {
                return e(
                    "openfoam.water_density",
                    format!(
                        "must be a positive density in kg/m^3 (got {})",
                        o.water_density
                    ),
                );
            }
            if !(o.spin_up.is_finite() && o.spin_up >= 0.0) {
                return e(
                    "openfoam.spin_up",
                    format!("must be a time of zero or more in s (got {})", o.spin_up),
                );
            }
            if !o.still_water_level.is_finite() {
                return e(
                    "openfoam.still_water_level",
                    "must be a finite height in the case's z [m]".into(),
                );
            }
            if o.ranks == 0 {
                return e("openfoam.ranks", "must be at least 1".into());
            }
            if let Some(w) = o.write_interval {
                if !divides(w) {
                    return e(
                        "openfoam.write_interval",
                        format!(
                            "must be a multiple of the window ({} s), got {w}",
                            self.window
                        ),
                    );
                }
            }
        }
        for f in &self.fmu {
            if names.contains(&f.name) {
                return e(
                    "fmu",
                    format!(
                        "two partners are named \"{}\" (\"dem\" is the DEM's)",
                        f.name
                    ),
                );
            }
            names.push(f.name.clone());
        }
        for (k, c) in self.connect.iter().enumerate() {
            let ((a, _), (b, _)) = c.ends().map_err(|m| (format!("cosim.connect[{k}]"), m))?;
            for p in [a, b] {
                if !names.contains(&p) {
                    return e(
                        &format!("connect[{k}]"),
                        format!(
                            "no partner is named \"{p}\" (the partners are {})",
                            names.join(", ")
                        ),
                    );
                }
            }
        }
        Ok(())
    }
}
