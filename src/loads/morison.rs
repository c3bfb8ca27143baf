//! The `[morison]` table: the wave's flow on the blocks, from wave kinematics (a load model
//! next to Goda's wall pressure; Goda stays for the caisson's face).
//!
//! A wave of height H and period T in depth h runs along `direction` to the caisson's wall at
//! `wall_x` and is reflected with coefficient R (1: a standing wave): by linear theory
//! (`physics::waves::LinearWave`, with Miche's breaking limit refused; `theory = "linear"`, the
//! table's default) or by stream function theory (`physics::stream_function`, refused above the
//! highest wave of its length; `theory = "stream_function"`, the built-in default scene's). Each particle of the
//! loaded bodies below the water's surface eta takes the Morison force of the water's velocity
//! and acceleration where it stands ([`super::FlowTerms`]): drag 0.5 rho C_D A_i |u_r| u_r on
//! the velocity relative to the particle and inertia rho C_M V_i a. The engine evaluates it in
//! every step, at the particle's position and velocity, on both backends.
//!
//! Assumptions, stated:
//! - A_i is the particle's share of its block's silhouette seen along `direction` (the
//!   exposure of `shadow_areas`, refreshed at every record), used for the flow in any
//!   direction (the silhouette seen from landward or from below is not computed); V_i its share
//!   of the block's volume.
//! - C_D = 1.0 and C_M = 2.0 by default: values in the range the Morison literature gives for
//!   bluff bodies at high Reynolds numbers (a sphere's ideal-flow C_M is 1.5; circular
//!   cylinders in waves C_D 0.6-1.2 and C_M 1.5-2.0, Sarpkaya & Isaacson 1981). No measured
//!   coefficients for tetrapods are at hand here: they are assumptions, adjustable.
//! - `attenuation` multiplies the water's velocity and acceleration at every loaded particle:
//!   the flow inside the armour layer is slower than the free stream (a porous layer's
//!   Darcy-Forchheimer resistance); 1 (the default) is the free stream, an upper bound.
//! - The added mass on the block's own acceleration, (C_M - 1) rho V dv/dt, is left out; the
//!   hydrostatic buoyancy is `[water]`'s; linear theory's kinematics above the still water
//!   level are those at it (the stream function's reach its surface); the wave starts from still water through a linear ramp of its kinematics over
//!   `ramp` seconds (default one period).

use super::model::{
    check_body_names, complete_as, spec_of, table_from_text, ActiveLoad, CheckError, LoadContext,
    LoadModel, TableError,
};
use super::{shadow_areas, FlowTerms, Schedule, SurfaceLoad, Table};
use crate::physics::waves::LinearWave;

/// The scene table of the Morison load.
pub const TABLE: &str = "morison";

/// The scene's `[morison]` table.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MorisonSpec {
    /// Incident wave height H \[m\]. Default 10 (the paper's).
    #[serde(default = "ten")]
    pub height: f64,
    /// Period T \[s\]. Default 12 (the Goda default's).
    #[serde(default = "twelve")]
    pub period: f64,
    /// Still water depth h at the structure \[m\]. Default 15 (the paper's).
    #[serde(default = "fifteen")]
    pub depth: f64,
    /// Reflection coefficient R at the wall (0..=1). Default 1: a caisson's standing wave.
    #[serde(default = "one")]
    pub reflection: f64,
    /// The reflecting wall's coordinate along `direction` \[m\]. Default 0 (a breakwater's
    /// caisson face).
    #[serde(default)]
    pub wall_x: f64,
    /// The still water level's z \[m\]. Default 0.
    #[serde(default)]
    pub level: f64,
    /// Water density \[kg/m^3\]. Default 1030 (Goda's rho).
    #[serde(default = "goda_rho")]
    pub density: f64,
    /// Drag coefficient C_D. Default 1.0 (an assumption, see the module's doc).
    #[serde(default = "one")]
    pub c_d: f64,
    /// Inertia coefficient C_M. Default 2.0 (an assumption).
    #[serde(default = "two")]
    pub c_m: f64,
    /// Factor on the water's velocity and acceleration at the blocks (0..=1). Default 1: the
    /// free stream.
    #[serde(default = "one")]
    pub attenuation: f64,
    /// The horizontal direction the wave runs along. Default +x.
    #[serde(default = "plus_x")]
    pub direction: [f64; 3],
    /// The time over which the kinematics ramp up from zero \[s\]. Default one period.
    #[serde(default)]
    pub ramp: Option<f64>,
    /// When the wave begins \[s\]: no force before it, the wave's kinematics and its ramp
    /// read on the load's own clock t - `start` from then. Default 0. (A breakwater's blocks
    /// settle before the wave comes; the default's crest then reaches the wall at
    /// `start` + T/4.)
    #[serde(default)]
    pub start: f64,
    /// The wave theory of the kinematics: "linear" (Airy; the default) or "stream_function"
    /// (Fenton's Fourier approximation, `physics::stream_function`: the nonlinear wave that
    /// fits the depth and the height, for waves beyond linear theory's range, Ursell number
    /// above about 26).
    #[serde(default)]
    pub theory: Theory,
    /// Fourier terms of the stream function solution (4..=40). Default 24 (the surface a
    /// streamline between its points to 0.4 % of c for the default's wave).
    #[serde(default = "terms")]
    pub terms: usize,
    /// The stream function wave's mean current: "mass_transport" (no mean volume flux: the
    /// basin is closed by the wall, the default) or "eulerian" (no mean current at a point).
    #[serde(default = "mass_transport")]
    pub current: crate::physics::stream_function::Current,
    /// Names of the bodies the water acts on. Default: every body but a breakwater's caisson
    /// wall (which takes Goda's pressure).
    #[serde(default)]
    pub bodies: Option<Vec<String>>,
    /// Side of the exposure grid's cells \[m\]. Default a quarter of the smallest loaded radius.
    #[serde(default)]
    pub cell: Option<f64>,
}

/// The wave theory of the Morison load's kinematics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Theory {
    /// Linear (Airy) theory, `physics::waves::LinearWave`.
    #[default]
    Linear,
    /// Stream function theory, `physics::stream_function::StreamFunctionWave`.
    StreamFunction,
}

fn terms() -> usize {
    24
}
fn mass_transport() -> crate::physics::stream_function::Current {
    crate::physics::stream_function::Current::MassTransport
}
fn ten() -> f64 {
    10.0
}
fn twelve() -> f64 {
    12.0
}
fn fifteen() -> f64 {
    15.0
}
fn one() -> f64 {
    1.0
}
fn two() -> f64 {
    2.0
}
fn goda_rho() -> f64 {
    1030.0
}
fn plus_x() -> [f64; 3] {
    [1.0, 0.0, 0.0]
}

impl MorisonSpec {
    /// Checks the table under gravity `g`; errors are (key under `morison`, message).
    pub fn check(&self, g: f64) -> Result<(), TableError> {
        let within = |k: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err((
                    k.to_string(),
                    format!("must lie within {lo}..={hi} (got {v})"),
                ))
            }
        };
        within("reflection", self.reflection, 0.0, 1.0)?;
        within("attenuation", self.attenuation, 0.0, 1.0)?;
        within("c_d", self.c_d, 0.0, 5.0)?;
        within("c_m", self.c_m, 0.0, 5.0)?;
        within("density", self.density, 500.0, 2000.0)?;
        for (k, v) in [("wall_x", self.wall_x), ("level", self.level)] {
            if !v.is_finite() {
                return Err((k.into(), "must be finite".into()));
            }
        }
        let d = self.direction;
        let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
        if d[2] != 0.0 || !(len.is_finite() && len > 0.0) {
            return Err((
                "direction".into(),
                "must be a horizontal, non-zero vector ([x, y, 0])".into(),
            ));
        }
        if !(self.start.is_finite() && self.start >= 0.0) {
            return Err((
                "start".into(),
                format!("must be zero or a positive time (got {})", self.start),
            ));
        }
        if let Some(r) = self.ramp {
            if !(r.is_finite() && r > 0.0) {
                return Err(("ramp".into(), format!("must be a positive time (got {r})")));
            }
        }
        if let Some(c) = self.cell {
            if !(c.is_finite() && c > 0.0) {
                return Err((
                    "cell".into(),
                    format!("must be a positive length (got {c})"),
                ));
            }
        }
        self.wave(g)?;
        self.stream(g).map(|_| ())
    }

    /// The stream function wave where `theory` asks for it (its wall along the normalised
    /// direction). Errors name the key.
    pub fn stream(
        &self,
        g: f64,
    ) -> Result<Option<crate::physics::stream_function::StreamFunctionWave>, TableError> {
        if self.theory != Theory::StreamFunction {
            return Ok(None);
        }
        if !(4..=40).contains(&self.terms) {
            return Err((
                "terms".into(),
                format!("must lie within 4..=40 (got {})", self.terms),
            ));
        }
        crate::physics::stream_function::StreamFunctionWave::new(
            self.height,
            self.period,
            self.depth,
            self.reflection,
            self.wall_x,
            g,
            self.terms,
            self.current,
        )
        .map(Some)
        .map_err(|m| ("height".into(), m))
    }

    /// The wave (its wall along the normalised direction). Errors name the key.
    pub fn wave(&self, g: f64) -> Result<LinearWave, TableError> {
        for (k, v) in [
            ("height", self.height),
            ("period", self.period),
            ("depth", self.depth),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err((k.into(), format!("must be a positive number (got {v})")));
            }
        }
        LinearWave::new(
            self.height,
            self.period,
            self.depth,
            self.reflection,
            self.wall_x,
            g,
        )
        .map_err(|m| ("height".into(), m))
    }

    fn direction(&self) -> [f64; 3] {
        let d = self.direction;
        let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
        [d[0] / len, d[1] / len, 0.0]
    }
}

/// The scene's `[morison]` table among its load tables, if it has one.
pub fn spec(tables: &[super::model::LoadTable]) -> Result<Option<MorisonSpec>, String> {
    super::model::table_spec(tables, TABLE)
}

/// The Morison load built for a scene.
#[derive(Clone, Debug)]
pub struct MorisonLoad {
    /// The engine's terms (volumes and attenuations per particle).
    pub terms: FlowTerms,
    /// Per particle: whether the water acts on it.
    pub loaded: Vec<bool>,
    /// The wave's unit direction.
    pub direction: [f64; 3],
    /// The ramp-in.
    pub schedule: Schedule,
    /// Exposure grid cell \[m\].
    pub cell: f64,
}

impl MorisonLoad {
    /// The load of `spec` on the scene's particles.
    pub fn for_scene(spec: &MorisonSpec, ctx: &LoadContext) -> Result<Self, TableError> {
        let g = ctx.gravity;
        let g_mag = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        // Wave kinematics need gravity; a scene without it still gets the earth's for the
        // dispersion relation (the wave is the sea's, not the model's).
        let g_wave = if g_mag > 0.0 { g_mag } else { 9.81 };
        let wave = spec.wave(g_wave)?;
        let stream = spec.stream(g_wave)?;
        let n = ctx.radius.len();
        let loaded = ctx.acted_on(spec.bodies.as_deref(), false);
        let r_min = (0..n)
            .filter(|&i| loaded[i])
            .map(|i| ctx.radius[i])
            .fold(f64::INFINITY, f64::min);
        if !r_min.is_finite() {
            return Err((
                "bodies".into(),
                "no particle the water could act on (every one is fixed or in a body not named)"
                    .into(),
            ));
        }
        let ramp = spec.ramp.unwrap_or(spec.period);
        Ok(MorisonLoad {
            terms: FlowTerms {
                wave,
                stream,
                level: spec.level,
                rho: spec.density,
                c_d: spec.c_d,
                c_m: spec.c_m,
                volume: (0..n)
                    .map(|i| if loaded[i] { ctx.volume[i] } else { 0.0 })
                    .collect(),
                attenuation: (0..n)
                    .map(|i| if loaded[i] { spec.attenuation } else { 0.0 })
                    .collect(),
            },
            loaded,
            direction: spec.direction(),
            schedule: Schedule {
                table: Table {
                    x: vec![0.0, ramp],
                    y: vec![0.0, 1.0],
                },
                period: None,
                start: spec.start,
            },
            cell: spec.cell.unwrap_or(0.25 * r_min),
        })
    }

    /// The engine's load for particles at `x` (the drag areas of these positions).
    pub fn flow_load(&self, x: &[[f64; 3]], radius: &[f64]) -> SurfaceLoad {
        SurfaceLoad {
            name: "morison".into(),
            direction: self.direction,
            profile: Table::constant(0.0),
            schedule: self.schedule.clone(),
            area: shadow_areas(x, radius, &self.loaded, self.direction, self.cell),
            flow: Some(self.terms.clone()),
        }
    }
}

/// The Morison load as a load model (registered in [`super::MODELS`]).
pub struct Morison;

impl LoadModel for Morison {
    fn table(&self) -> &'static str {
        TABLE
    }

    fn check(&self, text: &str, bodies: Option<&[String]>) -> Result<(), CheckError> {
        let Some(m) = table_from_text::<MorisonSpec>(text, TABLE).map_err(CheckError::Parse)?
        else {
            return Ok(());
        };
        // Miche's limit under the earth's gravity (the scene's own is checked at build).
        m.check(9.81).map_err(CheckError::Check)?;
        check_body_names(m.bodies.as_deref(), bodies)
    }

    fn complete(&self, table: toml::Value) -> Result<toml::Value, TableError> {
        complete_as::<MorisonSpec>(table)
    }

    fn build(
        &self,
        table: &toml::Value,
        ctx: &LoadContext,
    ) -> Result<Box<dyn ActiveLoad>, TableError> {
        let spec: MorisonSpec = spec_of(table)?;
        Ok(Box::new(MorisonLoad::for_scene(&spec, ctx)?))
    }
}

impl ActiveLoad for MorisonLoad {
    fn table(&self) -> &'static str {
        TABLE
    }

    fn loads(&self, x: &[[f64; 3]], radius: &[f64]) -> Vec<SurfaceLoad> {
        vec![self.flow_load(x, radius)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> MorisonSpec {
        spec_of(&toml::Value::Table(Default::default())).unwrap()
    }

    #[test]
    fn defaults_are_the_papers_wave_and_bad_values_name_their_key() {
        let s = spec();
        assert_eq!(
            (s.height, s.period, s.depth, s.reflection),
            (10.0, 12.0, 15.0, 1.0)
        );
        assert!(s.check(9.81).is_ok());
        let bad = |f: &dyn Fn(&mut MorisonSpec)| {
            let mut m = spec();
            f(&mut m);
            m.check(9.81).unwrap_err().0
        };
        assert_eq!(bad(&|m| m.reflection = 1.5), "reflection");
        assert_eq!(bad(&|m| m.c_d = -1.0), "c_d");
        assert_eq!(bad(&|m| m.attenuation = f64::NAN), "attenuation");
        assert_eq!(bad(&|m| m.direction = [1.0, 0.0, 0.5]), "direction");
        assert_eq!(bad(&|m| m.period = 0.0), "period");
        assert_eq!(bad(&|m| m.ramp = Some(-1.0)), "ramp");
        assert_eq!(bad(&|m| m.start = -0.5), "start");
        assert_eq!(bad(&|m| m.start = f64::NAN), "start");
        // Miche: 0.142 L tanh kh = 11.57 m for T = 12 s in 15 m.
        assert_eq!(bad(&|m| m.height = 12.0), "height");
        // The stream function's highest wave of the length is lower: 10.62 m.
        assert_eq!(
            bad(&|m| {
                m.theory = Theory::StreamFunction;
                m.height = 10.8;
            }),
            "height"
        );
        assert_eq!(
            bad(&|m| {
                m.theory = Theory::StreamFunction;
                m.terms = 2;
            }),
            "terms"
        );
        let mut m = spec();
        m.theory = Theory::StreamFunction;
        assert!(m.check(9.81).is_ok());
        assert!(m.stream(9.81).unwrap().is_some());
    }
}
