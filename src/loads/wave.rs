//! The paper's periodic wave load: Goda's pressure profile (physics::goda) on the particles the
//! wave meets first, switched on and off by a pulse that repeats every loading + unloading
//! seconds (the paper: 1.0 s loading, 4.0 s unloading, H = 10 m, h = 15 m).
//!
//! Exposure rule: the plane perpendicular to the wave direction is divided into square cells
//! ([`super::shadow_areas`]); each cell's area goes to the particle of a loaded body whose
//! surface the cell's ray meets first coming from the sea. Every particle of the armour
//! shields the armour, loaded or not. The driver recomputes the areas from the current positions at every
//! output record, so the load follows blocks as they rock, slide and break; between records a
//! particle keeps its area and its pressure p(z) is read at its current height every step.
//!
//! The caisson behind the armour: the armour is porous to the wall's load. Goda's profile is
//! the pressure on the wall with the blocks in front of it (the water reaches the wall through
//! the voids of the layer), so the wall's particles take the profile over the wall's own
//! silhouette, and the blocks in front do not screen it; what the blocks change in that
//! pressure is what Goda's covered-wall factors say (`covered = true`: lambda1 = lambda3 = 0.8
//! at H/h > 0.6, lambda2 = 0; Takahashi, *Design of vertical breakwaters*). The blocks take
//! the profile over what they see of the wave among themselves, times `armour_factor`, and
//! push on the wall through their contacts besides. `armour_shields_wall = true` restores the
//! solid screen of the blocks (the behaviour before 2026-12-23).

use super::model::{
    check_body_names, complete_as, spec_of, table_from_text, ActiveLoad, CheckError, LoadContext,
    LoadModel, LoadTable, TableError,
};
use super::{shadow_areas_in_groups, Schedule, SurfaceLoad, Table};
use crate::physics::goda::{covered_lambdas, goda, GodaInput, GodaPressure};

/// The time shape of one load pulse.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Pulse {
    /// sin(pi t / loading) over the loading time, then zero (tabulated at 65 points: the
    /// piecewise-linear form is within 0.03 % of the sine).
    #[default]
    HalfSine,
    /// A linear rise over `rise` seconds, full load, a linear fall over `rise`, then zero.
    Trapezoid,
}

/// Points of the half-sine table.
pub const HALF_SINE_POINTS: usize = 65;

/// The scene's `[wave]` table.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaveSpec {
    /// Goda's inputs (`[wave.goda]`); heights relative to the still water level.
    #[serde(default = "GodaInput::paper")]
    pub goda: GodaInput,
    /// Use the factors for a caisson covered by wave-dissipating blocks (lambda1..3 from H/h;
    /// overrides `goda.lambda`). Default false: the plain profile.
    #[serde(default)]
    pub covered: bool,
    /// Height of the still water level in scene coordinates \[m\]. Default 0.
    #[serde(default)]
    pub swl: f64,
    /// The horizontal direction the wave pushes (normalised). Default +x.
    #[serde(default = "plus_x")]
    pub direction: [f64; 3],
    /// Pulse shape. Default "half-sine".
    #[serde(default)]
    pub pulse: Pulse,
    /// Loading time per cycle \[s\]. Default 1.0 (the paper).
    #[serde(default = "one")]
    pub loading: f64,
    /// Unloading time per cycle \[s\]. Default 4.0 (the paper).
    #[serde(default = "four")]
    pub unloading: f64,
    /// Rise (and fall) time of the trapezoid \[s\]. Default 0.2 loading.
    #[serde(default)]
    pub rise: Option<f64>,
    /// Names of the bodies the pressure acts on. Default: every body.
    #[serde(default)]
    pub bodies: Option<Vec<String>>,
    /// Side of the exposure grid's cells \[m\]. Default: a quarter of the smallest particle
    /// radius of the loaded bodies (the silhouette to about 2 %, see the tests).
    #[serde(default)]
    pub cell: Option<f64>,
    /// A factor on the pressure the armour takes: every loaded body except a `[breakwater]`'s
    /// caisson wall. Default 1: the paper's text as we read it (Goda's wall pressure on each
    /// block's seen silhouette). A block in the water has water on its lee side too, so the
    /// net force on it is less than the wall pressure times its silhouette; how much less the
    /// paper does not say (VALIDATION.md records what 1 does).
    #[serde(default = "one")]
    pub armour_factor: f64,
    /// Whether the blocks screen the caisson wall from the pressure, as solid bodies would
    /// (each cell of the silhouette goes to the first particle met, block or wall). Default
    /// false: the armour is porous, the pressure reaches the wall through its voids and the
    /// wall takes Goda's profile on its whole face (with `covered`'s factors where the blocks
    /// cover it). True was the behaviour before 2026-12-23: the 80t default's wall then took
    /// 8.86 MN of Goda's 13.68 MN (VALIDATION.md).
    #[serde(default)]
    pub armour_shields_wall: bool,
    /// When the pulse begins \[s\]: no pressure before it, the pulse's cycles counted from
    /// it. Default 0. (A breakwater's blocks settle before the wave comes.)
    #[serde(default)]
    pub start: f64,
}

fn plus_x() -> [f64; 3] {
    [1.0, 0.0, 0.0]
}
fn one() -> f64 {
    1.0
}
fn four() -> f64 {
    4.0
}

impl Default for WaveSpec {
    fn default() -> Self {
        WaveSpec {
            goda: GodaInput::paper(),
            covered: false,
            swl: 0.0,
            direction: plus_x(),
            pulse: Pulse::HalfSine,
            loading: 1.0,
            unloading: 4.0,
            rise: None,
            bodies: None,
            cell: None,
            armour_factor: 1.0,
            start: 0.0,
            armour_shields_wall: false,
        }
    }
}

impl WaveSpec {
    /// Checks the table; errors are (key under `wave`, message).
    pub fn check(&self) -> Result<(), (String, String)> {
        self.goda.check().map_err(|m| ("goda".to_string(), m))?;
        let pos = |k: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err((k.to_string(), format!("must be a positive number, got {v}")))
            }
        };
        pos("loading", self.loading)?;
        if !(self.start.is_finite() && self.start >= 0.0) {
            return Err((
                "start".into(),
                format!("must be zero or a positive time, got {}", self.start),
            ));
        }
        if !(self.unloading.is_finite() && self.unloading >= 0.0) {
            return Err((
                "unloading".into(),
                format!("must be zero or positive, got {}", self.unloading),
            ));
        }
        if let Some(r) = self.rise {
            pos("rise", r)?;
            if 2.0 * r > self.loading {
                return Err((
                    "rise".into(),
                    format!(
                        "the rise and the fall ({r} s each) must fit in the loading time {} s",
                        self.loading
                    ),
                ));
            }
            if self.pulse != Pulse::Trapezoid {
                return Err((
                    "rise".into(),
                    "only a \"trapezoid\" pulse has a rise time".into(),
                ));
            }
        }
        if let Some(c) = self.cell {
            pos("cell", c)?;
        }
        if !(self.armour_factor.is_finite() && (0.0..=1.0).contains(&self.armour_factor)) {
            return Err((
                "armour_factor".into(),
                format!("must lie in [0, 1], got {}", self.armour_factor),
            ));
        }
        if !self.swl.is_finite() {
            return Err(("swl".into(), "must be finite".into()));
        }
        let d = self.direction;
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if !(len.is_finite() && len > 0.0) || d[2].abs() > 1e-9 * len {
            return Err((
                "direction".into(),
                format!("must be a horizontal vector (z = 0) of positive length, got {d:?}"),
            ));
        }
        Ok(())
    }

    /// Goda's pressures for this table (the block-covered factors applied if asked).
    pub fn pressure(&self) -> Result<GodaPressure, String> {
        let mut inp = self.goda.clone();
        if self.covered {
            inp.lambda = covered_lambdas(goda(&inp)?.h_d, inp.h);
        }
        goda(&inp)
    }

    /// The pulse as a periodic schedule.
    pub fn schedule(&self) -> Schedule {
        Schedule {
            start: self.start,
            ..pulse_schedule(self.pulse, self.loading, self.unloading, self.rise)
        }
    }
}

/// The periodic time factor of a pulse: zero at t = 0, the pulse over `loading`, zero for
/// `unloading`, repeated with period loading + unloading.
pub fn pulse_schedule(pulse: Pulse, loading: f64, unloading: f64, rise: Option<f64>) -> Schedule {
    let period = loading + unloading;
    let (mut x, mut y): (Vec<f64>, Vec<f64>) = match pulse {
        Pulse::HalfSine => (0..HALF_SINE_POINTS)
            .map(|k| {
                let s = k as f64 / (HALF_SINE_POINTS - 1) as f64;
                (s * loading, (std::f64::consts::PI * s).sin().max(0.0))
            })
            .unzip(),
        Pulse::Trapezoid => {
            let r = rise.unwrap_or(0.2 * loading);
            (vec![0.0, r, loading - r, loading], vec![0.0, 1.0, 1.0, 0.0])
        }
    };
    // sin(pi) is 1e-16, not 0.
    *y.last_mut().expect("points") = 0.0;
    if unloading > 0.0 {
        x.push(period);
        y.push(0.0);
    }
    // A trapezoid with 2 rise = loading has a repeated abscissa; drop it.
    let mut k = 1;
    while k < x.len() {
        if x[k] <= x[k - 1] {
            x.remove(k);
            y.remove(k);
        } else {
            k += 1;
        }
    }
    Schedule {
        table: Table { x, y },
        period: Some(period),
        start: 0.0,
    }
}

/// A wave load made ready for a model: the profile in scene heights, the schedule, the
/// direction, which particles it may load and the grid cell.
#[derive(Clone, Debug)]
pub struct WaveLoad {
    /// Goda's pressures.
    pub pressure: GodaPressure,
    /// p over absolute z (the profile shifted by the SWL).
    pub profile: Table,
    /// The pulse.
    pub schedule: Schedule,
    /// Unit direction.
    pub direction: [f64; 3],
    /// Per particle: whether its body is loaded.
    pub loaded: Vec<bool>,
    /// Per particle: the factor on its area (the armour factor, or 1).
    pub factor: Vec<f64>,
    /// Per particle: whether it is armour (every loaded body but a breakwater's caisson wall).
    pub armour: Vec<bool>,
    /// Whether the armour screens the wall from the pressure (`[wave] armour_shields_wall`).
    pub armour_shields_wall: bool,
    /// Exposure grid cell \[m\].
    pub cell: f64,
}

impl WaveLoad {
    /// Makes the load for particles of `radius` with `loaded` saying which take pressure and
    /// `armour` which of them take it times the armour factor.
    pub fn new(
        spec: &WaveSpec,
        radius: &[f64],
        loaded: Vec<bool>,
        armour: &[bool],
    ) -> Result<Self, String> {
        let pressure = spec.pressure()?;
        let mut profile = profile_table(&pressure);
        for z in &mut profile.x {
            *z += spec.swl;
        }
        let d = spec.direction;
        let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
        let r_min = radius
            .iter()
            .zip(&loaded)
            .filter(|(_, l)| **l)
            .map(|(r, _)| *r)
            .fold(f64::INFINITY, f64::min);
        if !r_min.is_finite() {
            return Err("no particle belongs to a loaded body".into());
        }
        Ok(WaveLoad {
            pressure,
            profile,
            schedule: spec.schedule(),
            direction: [d[0] / len, d[1] / len, 0.0],
            loaded,
            factor: armour
                .iter()
                .map(|&a| if a { spec.armour_factor } else { 1.0 })
                .collect(),
            armour: armour.to_vec(),
            armour_shields_wall: spec.armour_shields_wall,
            cell: spec.cell.unwrap_or(0.25 * r_min),
        })
    }

    /// The engine's load for particles at `x` (the tributary areas of these positions).
    ///
    /// Unless `armour_shields_wall`, the armour is porous to the wall's load: the pressure
    /// reaches the caisson wall through the voids between the blocks (Goda's profile is the
    /// wall's load with or without the blocks in front; their effect on it is what the
    /// covered-wall factors of `covered` say), so the wall's areas are its own silhouette and
    /// the blocks' areas are what the blocks see of the wave among themselves.
    pub fn surface_load(&self, x: &[[f64; 3]], radius: &[f64]) -> SurfaceLoad {
        // One group for all, or the armour's and the wall's silhouettes apart.
        let group: Vec<usize> = self
            .armour
            .iter()
            .map(|&a| usize::from(!self.armour_shields_wall && !a))
            .collect();
        let areas =
            shadow_areas_in_groups(x, radius, &self.loaded, &group, self.direction, self.cell);
        SurfaceLoad {
            name: "wave".into(),
            direction: self.direction,
            profile: self.profile.clone(),
            schedule: self.schedule.clone(),
            area: areas.iter().zip(&self.factor).map(|(a, f)| a * f).collect(),
            flow: None,
        }
    }
}

/// The scene table of the Goda wave.
pub const TABLE: &str = "wave";

/// The Goda wave as a load model (registered in [`super::MODELS`]): the `[wave]` table
/// ([`WaveSpec`]), its checks, its build ([`WaveLoad`]) and its runtime (the exposure of the
/// current positions, [`WaveLoad::surface_load`]).
pub struct GodaWave;

impl LoadModel for GodaWave {
    fn table(&self) -> &'static str {
        TABLE
    }

    fn check(&self, text: &str, bodies: Option<&[String]>) -> Result<(), CheckError> {
        let Some(w) = table_from_text::<WaveSpec>(text, TABLE).map_err(CheckError::Parse)? else {
            return Ok(());
        };
        w.check().map_err(CheckError::Check)?;
        check_body_names(w.bodies.as_deref(), bodies)
    }

    fn complete(&self, table: toml::Value) -> Result<toml::Value, TableError> {
        complete_as::<WaveSpec>(table)
    }

    fn build(
        &self,
        table: &toml::Value,
        ctx: &LoadContext,
    ) -> Result<Box<dyn ActiveLoad>, TableError> {
        let spec: WaveSpec = spec_of(table)?;
        Ok(Box::new(WaveLoad::for_scene(&spec, ctx)?))
    }
}

impl ActiveLoad for WaveLoad {
    fn table(&self) -> &'static str {
        TABLE
    }

    fn loads(&self, x: &[[f64; 3]], radius: &[f64]) -> Vec<SurfaceLoad> {
        vec![self.surface_load(x, radius)]
    }
}

/// The scene's `[wave]` table among its load tables, if it has one: for what reads the Goda
/// wave beyond its load (a breakwater's default heights, the co-simulation's DEM partner).
pub fn spec(tables: &[LoadTable]) -> Result<Option<WaveSpec>, String> {
    super::model::table_spec(tables, TABLE)
}

/// The scene's wave load made for its particles, if it has a `[wave]` table (what the run
/// applies; the co-simulation's DEM partner takes its exposure).
pub fn wave_load(tables: &[LoadTable], ctx: &LoadContext) -> Result<Option<WaveLoad>, String> {
    match spec(tables)? {
        None => Ok(None),
        Some(w) => WaveLoad::for_scene(&w, ctx).map(Some).map_err(|(_, m)| m),
    }
}

impl WaveLoad {
    /// The load for a scene's particles: every particle of the bodies `spec.bodies` names (all
    /// bodies by default) that is not fixed takes pressure, the armour (every body but the
    /// caisson wall) times the armour factor, the caisson wall over the slice's width.
    pub fn for_scene(spec: &WaveSpec, ctx: &LoadContext) -> Result<Self, TableError> {
        let name = |i: usize| ctx.body_names[ctx.body[i]].as_str();
        let n = ctx.radius.len();
        let loaded = ctx.acted_on(spec.bodies.as_deref(), true);
        let armour: Vec<bool> = (0..n)
            .map(|i| ctx.caisson_wall.as_deref() != Some(name(i)))
            .collect();
        let mut w =
            WaveLoad::new(spec, &ctx.radius, loaded, &armour).map_err(|m| (String::new(), m))?;
        // The wall's face is the slice's (see `LoadContext::caisson_face_scale`).
        for (f, a) in w.factor.iter_mut().zip(&armour) {
            if !a {
                *f = ctx.caisson_face_scale;
            }
        }
        Ok(w)
    }
}

/// Goda's profile as a load table over z relative to the SWL (exact: the profile is piecewise
/// linear between its corners, `GodaPressure::profile_points`).
fn profile_table(p: &crate::physics::goda::GodaPressure) -> super::Table {
    let (x, y) = p.profile_points();
    super::Table {
        x: x.to_vec(),
        y: y.to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_pulse_is_one_second_in_five() {
        let s = pulse_schedule(Pulse::HalfSine, 1.0, 4.0, None);
        assert_eq!(s.period, Some(5.0));
        assert_eq!(s.eval(0.0), 0.0);
        assert!((s.eval(0.5) - 1.0).abs() < 1e-12);
        // Between table points the chord is within 0.03 % of the sine.
        for t in [0.1, 0.27, 0.33, 0.71] {
            let e = (s.eval(t) - (std::f64::consts::PI * t).sin()).abs();
            assert!(e < 3e-4, "t = {t}: {e}");
        }
        for t in [1.0, 2.0, 4.99, 5.0, 6.0 + 1.0] {
            assert!(s.eval(t).abs() < 1e-12, "t = {t}");
        }
        assert!((s.eval(5.5) - 1.0).abs() < 1e-12);
        // The impulse per cycle: 2/pi of the loading time.
        let n = 100_000;
        let dt = 5.0 / n as f64;
        let impulse: f64 = (0..n).map(|k| s.eval((k as f64 + 0.5) * dt) * dt).sum();
        assert!(
            (impulse - 2.0 / std::f64::consts::PI).abs() < 1e-3,
            "{impulse}"
        );
    }

    #[test]
    fn trapezoid_rises_holds_and_falls() {
        let s = pulse_schedule(Pulse::Trapezoid, 1.0, 4.0, Some(0.25));
        assert!((s.eval(0.125) - 0.5).abs() < 1e-12);
        assert_eq!(s.eval(0.5), 1.0);
        assert!((s.eval(0.875) - 0.5).abs() < 1e-12);
        assert_eq!(s.eval(3.0), 0.0);
        // rise = loading / 2: a triangle.
        let tri = pulse_schedule(Pulse::Trapezoid, 1.0, 4.0, Some(0.5));
        assert!(tri.table.check("t").is_ok());
        assert_eq!(tri.eval(0.5), 1.0);
    }

    #[test]
    fn bad_tables_name_their_key() {
        let bad = |f: &dyn Fn(&mut WaveSpec)| {
            let mut w = WaveSpec::default();
            f(&mut w);
            w.check().unwrap_err().0
        };
        assert_eq!(bad(&|w| w.loading = 0.0), "loading");
        assert_eq!(bad(&|w| w.rise = Some(0.1)), "rise");
        assert_eq!(
            bad(&|w| {
                w.pulse = Pulse::Trapezoid;
                w.rise = Some(0.6)
            }),
            "rise"
        );
        assert_eq!(bad(&|w| w.direction = [1.0, 0.0, 0.5]), "direction");
        assert_eq!(bad(&|w| w.goda.d = 12.0), "goda");
        assert_eq!(bad(&|w| w.cell = Some(-1.0)), "cell");
    }
}
