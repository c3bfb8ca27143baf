//! The `[water]` table: the water the structure stands in, and its buoyancy.
//!
//! Every particle below the still water level is lifted by rho_w g V_i, where V_i is its share
//! of its body's displaced volume (the body's geometric volume shared as its mass is, so that
//! a body's buoyancy is rho_w g times its shape's volume, not the spheres' smaller volume, and
//! a body lighter than water floats). A particle cut by the surface takes the share of a
//! sphere below the level ([`submerged_fraction`]), so the force rises smoothly as it goes in
//! and the buoyancy does no spurious work on a body bobbing at the surface.
//!
//! Assumptions, stated: the level is the still one (z = `level`): a wave's elevation does not
//! move it (with Goda's wall pressure there is no elevation field); the partial immersion is
//! that of a sphere of the loaded particles' mean radius (exact for a lattice of equal
//! spheres; a particle of another radius is fully wet or dry within that radius of the level);
//! the breakwater's caisson wall takes none by default (its slab is backed by the caisson's
//! fill, not by water, and the caisson's own buoyancy acts on its base, outside the model).
//!
//! The buoyancy is one [`SurfaceLoad`] (direction against gravity, the profile rho_w g phi(z),
//! each particle's "area" its volume), so both backends evaluate it inside every step as they
//! do any load.

use super::model::{
    check_body_names, complete_as, spec_of, table_from_text, ActiveLoad, CheckError, LoadContext,
    LoadModel, TableError,
};
use super::{Schedule, SurfaceLoad, Table};

/// The scene table of the water.
pub const TABLE: &str = "water";

/// Points of the partial-immersion table (the chord is within 8e-4 of phi, see the tests).
pub const FRACTION_POINTS: usize = 33;

/// The scene's `[water]` table.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaterSpec {
    /// Density of the water \[kg/m^3\]. Default 1025 (sea water).
    #[serde(default = "sea_water")]
    pub density: f64,
    /// Height of the still water level in scene coordinates \[m\]. Default 0 (a breakwater's
    /// SWL).
    #[serde(default)]
    pub level: f64,
    /// Names of the bodies the water lifts. Default: every body but a breakwater's caisson
    /// wall.
    #[serde(default)]
    pub bodies: Option<Vec<String>>,
}

/// The scene's `[water]` table, if it has one.
pub fn spec(tables: &[super::model::LoadTable]) -> Result<Option<WaterSpec>, String> {
    super::model::table_spec(tables, TABLE)
}

fn sea_water() -> f64 {
    1025.0
}

impl Default for WaterSpec {
    fn default() -> Self {
        WaterSpec {
            density: sea_water(),
            level: 0.0,
            bodies: None,
        }
    }
}

impl WaterSpec {
    /// Checks the table; errors are (key under `water`, message).
    pub fn check(&self) -> Result<(), TableError> {
        if !(self.density.is_finite() && (500.0..=2000.0).contains(&self.density)) {
            return Err((
                "density".into(),
                format!(
                    "must be a liquid's density within 500..=2000 kg/m^3 (fresh water 1000, sea \
                     water 1025; got {})",
                    self.density
                ),
            ));
        }
        if !self.level.is_finite() {
            return Err(("level".into(), "must be finite".into()));
        }
        Ok(())
    }
}

/// The share of a sphere's volume below a level at depth `zeta` radii above its centre
/// (zeta = (level - z) / r): (1 + zeta)^2 (2 - zeta) / 4 within -1..1, 0 below, 1 above (the
/// spherical cap's volume pi h^2 (3 r - h) / 3 with h = r (1 + zeta), over 4 pi r^3 / 3).
pub fn submerged_fraction(zeta: f64) -> f64 {
    let z = zeta.clamp(-1.0, 1.0);
    (1.0 + z) * (1.0 + z) * (2.0 - z) / 4.0
}

/// The buoyancy built for a scene.
#[derive(Clone, Debug)]
pub struct Buoyancy {
    /// The engine's load (constant: a volume does not change with the position).
    pub load: SurfaceLoad,
}

impl Buoyancy {
    /// The buoyancy of `spec` on the scene's particles (None without gravity: then water
    /// weighs nothing and lifts nothing).
    pub fn for_scene(spec: &WaterSpec, ctx: &LoadContext) -> Result<Option<Self>, TableError> {
        let g = ctx.gravity;
        let g_mag = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        if g_mag == 0.0 {
            return Ok(None);
        }
        let n = ctx.radius.len();
        let lifted = ctx.acted_on(spec.bodies.as_deref(), false);
        let count = lifted.iter().filter(|l| **l).count();
        if count == 0 {
            return Err((
                "bodies".into(),
                "no particle the water could lift (every one is fixed or in a body not named)"
                    .into(),
            ));
        }
        let r_mean = (0..n)
            .filter(|&i| lifted[i])
            .map(|i| ctx.radius[i])
            .sum::<f64>()
            / count as f64;
        let weight = spec.density * g_mag;
        let k = FRACTION_POINTS - 1;
        let (x, y): (Vec<f64>, Vec<f64>) = (0..=k)
            .map(|j| {
                // From one radius below the level (fully wet) to one above (dry).
                let zeta = 1.0 - 2.0 * j as f64 / k as f64;
                (
                    spec.level - zeta * r_mean,
                    weight * submerged_fraction(zeta),
                )
            })
            .unzip();
        Ok(Some(Buoyancy {
            load: SurfaceLoad {
                name: "buoyancy".into(),
                direction: g.map(|c| -c / g_mag),
                profile: Table { x, y },
                schedule: Schedule::steady(),
                area: (0..n)
                    .map(|i| if lifted[i] { ctx.volume[i] } else { 0.0 })
                    .collect(),
                flow: None,
            },
        }))
    }
}

/// The water as a load model (registered in [`super::MODELS`]).
pub struct Water;

impl LoadModel for Water {
    fn table(&self) -> &'static str {
        TABLE
    }

    fn check(&self, text: &str, bodies: Option<&[String]>) -> Result<(), CheckError> {
        let Some(w) = table_from_text::<WaterSpec>(text, TABLE).map_err(CheckError::Parse)? else {
            return Ok(());
        };
        w.check().map_err(CheckError::Check)?;
        check_body_names(w.bodies.as_deref(), bodies)
    }

    fn complete(&self, table: toml::Value) -> Result<toml::Value, TableError> {
        complete_as::<WaterSpec>(table)
    }

    fn build(
        &self,
        table: &toml::Value,
        ctx: &LoadContext,
    ) -> Result<Box<dyn ActiveLoad>, TableError> {
        let spec: WaterSpec = spec_of(table)?;
        Ok(Box::new(Buoyancy::for_scene(&spec, ctx)?))
    }
}

impl ActiveLoad for Option<Buoyancy> {
    fn table(&self) -> &'static str {
        TABLE
    }

    fn loads(&self, _x: &[[f64; 3]], _radius: &[f64]) -> Vec<SurfaceLoad> {
        self.iter().map(|b| b.load.clone()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctx(radius: Vec<f64>, volume: Vec<f64>) -> LoadContext {
        let n = radius.len();
        LoadContext {
            radius,
            volume,
            fixed: vec![false; n],
            body: vec![0; n],
            body_names: vec!["block".into()],
            caisson_wall: None,
            caisson_face_scale: 1.0,
            gravity: [0.0, 0.0, -9.81],
        }
    }

    #[test]
    fn a_sphere_is_half_wet_at_the_level_and_the_table_follows_the_cap() {
        assert_eq!(submerged_fraction(1.0), 1.0);
        assert_eq!(submerged_fraction(-1.0), 0.0);
        assert_eq!(submerged_fraction(0.0), 0.5);
        assert_eq!(submerged_fraction(3.0), 1.0);
        // The cap of height r/2 (zeta = -1/2): pi (r/2)^2 (3r - r/2) / 3 = 5 pi r^3 / 24.
        assert!((submerged_fraction(-0.5) - (5.0 / 24.0) / (4.0 / 3.0)).abs() < 1e-15);
        let b = Buoyancy::for_scene(&WaterSpec::default(), &ctx(vec![0.2], vec![1.0]))
            .unwrap()
            .unwrap();
        let w = 1025.0 * 9.81;
        assert_eq!(b.load.direction, [0.0, 0.0, 1.0]);
        let mut worst: f64 = 0.0;
        for k in 0..=1000 {
            let z = -0.3 + 0.6 * k as f64 / 1000.0;
            let exact = w * submerged_fraction(-z / 0.2);
            worst = worst.max((b.load.profile.eval(z) - exact).abs() / w);
        }
        // The chord of a cubic with phi'' <= 3/2 over steps of 1/16: 1.5 / (8 * 256) = 7.3e-4.
        assert!(worst < 7.4e-4 && worst > 1e-5, "{worst}");
    }

    #[test]
    fn no_gravity_no_buoyancy_and_bad_values_name_their_key() {
        let mut c = ctx(vec![0.2], vec![1.0]);
        c.gravity = [0.0; 3];
        assert!(Buoyancy::for_scene(&WaterSpec::default(), &c)
            .unwrap()
            .is_none());
        let bad = |f: &dyn Fn(&mut WaterSpec)| {
            let mut w = WaterSpec::default();
            f(&mut w);
            w.check().unwrap_err().0
        };
        assert_eq!(bad(&|w| w.density = -1.0), "density");
        assert_eq!(bad(&|w| w.density = f64::NAN), "density");
        assert_eq!(bad(&|w| w.level = f64::INFINITY), "level");
    }
}
