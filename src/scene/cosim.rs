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
//! armour = false                # armour_force in (a force per armour particle, held over
//!                               # the window), armour_received out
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
//! [cosim.openfoam]              # an OpenFOAM case as a partner
//! case = "openfoam_flume"       # (cosim::openfoam::table has its keys)
//! patch = "caisson"
//! still_water_level = 15.0
//! slice_width = 20.0
//! ```
//!
//! The partners' keys (`goda`, `[[cosim.fmu]]`, `[cosim.openfoam]`) are the registered
//! partner models' (`cosim::PARTNERS`): each model's module holds its table's schema
//! and checks; this table keeps them as they come ([`CosimSpec::partners`]).

use crate::cosim::registry::PartnerModel;
use crate::cosim::{partner_model, PARTNERS};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The `[cosim]` table.
#[derive(Clone, Debug, Serialize, Deserialize)]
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
    /// The DEM partner's signals.
    #[serde(default)]
    pub dem: DemSpec,
    /// Connections `from = "partner.output"`, `to = "partner.input"`.
    #[serde(default)]
    pub connect: Vec<ConnectSpec>,
    /// The partner models' tables by key (`goda`, `fmu`, `openfoam`: see
    /// `cosim::PARTNERS`), as the scene gives them; any other key is refused by
    /// [`CosimSpec::partner_tables`].
    #[serde(flatten)]
    pub partners: BTreeMap<String, toml::Value>,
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
    /// Take a force per armour particle (`armour_force`: every loose body's particles but the
    /// caisson wall's), held over each window, from a fluid partner's field.
    pub armour: bool,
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

/// A partner key's registered model and its table.
pub type PartnerTable<'a> = (&'static dyn PartnerModel, &'a toml::Value);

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

    /// Checks the table against the scene's times and tables, with `partners` the names of
    /// the partners its partner models make (in their order, as their checks return them);
    /// the error is (key, message).
    pub fn check(
        &self,
        end: f64,
        output_interval: f64,
        has_wave: bool,
        partners: &[String],
    ) -> Result<(), (String, String)> {
        let e = |k: &str, m: String| Err((format!("cosim.{k}"), m));
        if !(self.window.is_finite() && self.window > 0.0) {
            return e(
                "window",
                format!("must be a positive time in s (got {})", self.window),
            );
        }
        let divides = |t: f64| crate::cosim::is_multiple(t, self.window);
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
        if self.dem.wave && !has_wave {
            return e(
                "dem.wave",
                "needs the scene's [wave] table (which bodies the wave loads, its direction, the still water level)".into(),
            );
        }
        if self.dem.wave_factor && !self.dem.wave {
            return e("dem.wave_factor", "needs dem.wave = true".into());
        }
        let mut names = vec![DEM.to_string()];
        for p in partners {
            if names.contains(p) {
                return Err((
                    "cosim".into(),
                    format!("two partners are named \"{p}\" (\"dem\" is the DEM's)"),
                ));
            }
            names.push(p.clone());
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

    /// The registered partner models of the table's partner keys, with their tables, in the
    /// models' order (the order their partners step); an unknown key is refused, naming the
    /// keys there are.
    pub fn partner_tables(&self) -> Result<Vec<PartnerTable<'_>>, (String, String)> {
        for key in self.partners.keys() {
            if partner_model(key).is_none() {
                let expected = [
                    "window",
                    "ordering",
                    "extrapolation",
                    "iterate",
                    "dem",
                    "connect",
                ]
                .into_iter()
                .chain(PARTNERS.iter().map(|m| m.key()))
                .map(|k| format!("`{k}`"))
                .collect::<Vec<_>>()
                .join(", ");
                return Err((
                    "cosim".into(),
                    format!("unknown field `{key}`, expected one of {expected}"),
                ));
            }
        }
        Ok(PARTNERS
            .iter()
            .filter_map(|&m| self.partners.get(m.key()).map(|t| (m, t)))
            .collect())
    }
}
