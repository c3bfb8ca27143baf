//! `[cosim.openfoam]`: an OpenFOAM case as a partner, registered in `cosim::registry` by its
//! key; its schema, checks and build.
//!
//! ```toml
//! [cosim.openfoam]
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
//! armour = true                 # the DEM's armour as a porous zone, its field on the blocks
//! armour_x_origin = 270.0       # the case's x of the DEM's x = 0 [m]
//! van_gent_alpha = 1000.0       # the zone's Darcy-Forchheimer coefficients (van Gent 1995)
//! van_gent_beta = 1.1
//! gradient_step = 0.5           # the pressure gradient's half step at a particle [m]
//! ```
//!
//! With `armour`, the DEM takes the force per armour particle (`[cosim.dem] armour = true`,
//! connected from this partner's `armour_force`); see [`super::armour`].

use super::{OpenFoamPartner, OpenFoamSpec, PressureKind};
use crate::cosim::registry::{absolute, typed, BuildContext, CheckContext, PartnerModel};
use crate::cosim::Partner;
use crate::loads::model::{table_at, CheckError};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The table's key under `[cosim]`.
pub const KEY: &str = "openfoam";

/// `[cosim.openfoam]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpenFoamTable {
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
    /// The DEM's armour as a porous zone of the flume, and the fluid's field on its particles
    /// (default false).
    #[serde(default)]
    pub armour: bool,
    /// The case's x of the DEM's x = 0 \[m\] (needed with `armour`).
    #[serde(default)]
    pub armour_x_origin: Option<f64>,
    /// Van Gent's alpha for the zone (default 1000).
    #[serde(default = "van_gent_alpha")]
    pub van_gent_alpha: f64,
    /// Van Gent's beta for the zone (default 1.1).
    #[serde(default = "van_gent_beta")]
    pub van_gent_beta: f64,
    /// The half step of the pressure gradient's samples at a particle \[m\] (default 0.5).
    #[serde(default = "half_metre")]
    pub gradient_step: f64,
}

fn van_gent_alpha() -> f64 {
    1000.0
}
fn van_gent_beta() -> f64 {
    1.1
}
fn half_metre() -> f64 {
    0.5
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

impl OpenFoamTable {
    /// Checks the values; the error is (key under the table, message).
    pub fn check(&self, window: f64) -> Result<(), (String, String)> {
        let e = |k: &str, m: String| Err((k.to_string(), m));
        for (k, v) in [
            ("slice_width", self.slice_width),
            ("flume_depth", self.flume_depth),
            ("timeout", self.timeout),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return e(k, format!("must be a positive number (got {v})"));
            }
        }
        if !matches!(self.pressure.as_str(), "wave" | "total") {
            return e(
                "pressure",
                format!("must be \"wave\" or \"total\" (got \"{}\")", self.pressure),
            );
        }
        if !(self.water_density.is_finite() && self.water_density > 0.0) {
            return e(
                "water_density",
                format!(
                    "must be a positive density in kg/m^3 (got {})",
                    self.water_density
                ),
            );
        }
        if !(self.spin_up.is_finite() && self.spin_up >= 0.0) {
            return e(
                "spin_up",
                format!("must be a time of zero or more in s (got {})", self.spin_up),
            );
        }
        if !self.still_water_level.is_finite() {
            return e(
                "still_water_level",
                "must be a finite height in the case's z [m]".into(),
            );
        }
        if self.ranks == 0 {
            return e("ranks", "must be at least 1".into());
        }
        for (k, v) in [
            ("van_gent_alpha", self.van_gent_alpha),
            ("van_gent_beta", self.van_gent_beta),
            ("gradient_step", self.gradient_step),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return e(k, format!("must be a positive number (got {v})"));
            }
        }
        match self.armour_x_origin {
            Some(x) if !x.is_finite() => {
                return e(
                    "armour_x_origin",
                    format!("must be a finite x in the case [m] (got {x})"),
                )
            }
            None if self.armour => {
                return e(
                    "armour_x_origin",
                    "is needed with armour = true: the case's x of the DEM's x = 0 [m]".into(),
                )
            }
            _ => {}
        }
        if let Some(w) = self.write_interval {
            if !crate::cosim::is_multiple(w, window) {
                return e(
                    "write_interval",
                    format!("must be a multiple of the window ({window} s), got {w}"),
                );
            }
        }
        Ok(())
    }
}

/// The OpenFOAM partner's model (see the module's documentation).
pub struct OpenFoamModel;

impl PartnerModel for OpenFoamModel {
    fn key(&self) -> &'static str {
        KEY
    }

    fn check(&self, text: &str, ctx: &CheckContext) -> Result<Vec<String>, CheckError> {
        let Some(t) =
            table_at::<OpenFoamTable>(text, &["cosim", KEY]).map_err(CheckError::Parse)?
        else {
            return Ok(Vec::new());
        };
        t.check(ctx.window)
            .map_err(|(k, m)| CheckError::Check((format!("{KEY}.{k}"), m)))?;
        Ok(vec![t.name])
    }

    fn build(
        &self,
        table: &toml::Value,
        ctx: &BuildContext,
    ) -> Result<Vec<Box<dyn Partner>>, String> {
        let o: OpenFoamTable = typed(table, KEY)?;
        let out = ctx
            .out
            .ok_or("an OpenFOAM partner needs the run's folder (--out) for its working copy")?;
        let p = OpenFoamPartner::new(&OpenFoamSpec {
            name: o.name.clone(),
            case: ctx.folder.join(&o.case),
            work: out.join("openfoam"),
            patch: o.patch.clone(),
            still_water_level: o.still_water_level,
            flume_depth: o.flume_depth,
            slice_width: o.slice_width,
            window: ctx.window,
            start_time: ctx.start_time,
            end_time: ctx.end_time,
            spin_up: o.spin_up,
            // Fields at every checkpoint's time, for a restart.
            write_interval: ctx
                .checkpoint_every
                .or(o.write_interval)
                .unwrap_or(ctx.end_time),
            resume: ctx.resumed,
            armour: match (o.armour, ctx.armour) {
                (false, _) => None,
                (true, Some(particles)) => Some(super::armour::ArmourSpec {
                    x_origin: o.armour_x_origin.unwrap_or(0.0),
                    alpha: o.van_gent_alpha,
                    beta: o.van_gent_beta,
                    gradient_step: o.gradient_step,
                    particles: particles.to_vec(),
                }),
                (true, None) => {
                    return Err("armour = true needs the DEM to take the armour's force ([cosim.dem] armour = true)".into())
                }
            },
            ranks: o.ranks,
            timeout: o.timeout,
            pressure: match o.pressure.as_str() {
                "total" => PressureKind::Total,
                _ => PressureKind::Wave {
                    rho: o.water_density,
                },
            },
        })?;
        Ok(vec![Box::new(p)])
    }

    fn rebase(&self, table: &mut toml::Value, folder: &Path) {
        if let Some(toml::Value::String(case)) = table.get_mut("case") {
            *case = absolute(folder, case);
        }
    }
}
