//! Scene file types with their defaults.

use super::bodies::{BodySpec, PlaneSpec, Resolution};
use crate::engine::BondMode;
use crate::physics::concrete::Material;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A scene. Its top-level keys are these fields and the load models' tables (`[wave]`, see
/// `loads::MODELS`); `scene::parse` refuses any other.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Scene {
    /// A title for reports.
    #[serde(default)]
    pub title: String,
    /// Seed for anything random (initial perturbations). Default 0.
    #[serde(default)]
    pub seed: u64,
    /// Backend: "cpu" (default) or "gpu"; the command line's --backend overrides it.
    #[serde(default = "default_backend")]
    pub backend: crate::engine::Backend,
    /// Time control.
    #[serde(default)]
    pub time: TimeControl,
    /// Effects the scene uses.
    #[serde(default)]
    pub effects: EffectsSpec,
    /// Particle resolution.
    #[serde(default)]
    pub resolution: Resolution,
    /// Materials by name; "concrete" (all defaults) exists unless redefined.
    #[serde(default)]
    pub materials: BTreeMap<String, Material>,
    /// Bodies.
    #[serde(default)]
    pub bodies: Vec<BodySpec>,
    /// Infinite planes (floor, rigid walls).
    #[serde(default)]
    pub planes: Vec<PlaneSpec>,
    /// A breakwater slice, expanded into bodies and planes on load (see `scene::breakwater`).
    #[serde(default)]
    pub breakwater: Option<super::breakwater::BreakwaterSpec>,
    /// The packed state the breakwater's blocks start from: its own input file
    /// (`breakwater.packed`, resolved against the scene file's folder and checked on load;
    /// `setup::build` reads its poses).
    #[serde(skip)]
    pub packed_file: Option<std::path::PathBuf>,
    /// The load models' tables the scene has (e.g. `[wave]`, the periodic Goda wave), each
    /// with its model; read by `scene::parse`, built by `setup::build`.
    #[serde(skip)]
    pub loads: Vec<crate::loads::model::LoadTable>,
    /// The run as a co-simulation master (absent: a plain run).
    #[serde(default)]
    pub cosim: Option<super::cosim::CosimSpec>,
    /// Output options.
    #[serde(default)]
    pub output: OutputSpec,
    /// Keys whose values are meant although outside their plausible range (see
    /// [`super::plausible`]), e.g. `["materials.concrete.density"]`. Default empty.
    #[serde(default)]
    pub allow_implausible: Vec<String>,
}

/// Output options (intervals are in `[time]`).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSpec {
    /// Store the NetCDF particle frames in single precision. Default false.
    pub frames_f32: bool,
}

/// Time control.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TimeControl {
    /// End time \[s\]. Default 0.1.
    pub end: f64,
    /// A fixed time step \[s\]; absent: adaptive. Must be below the elastic stability limit.
    pub fixed_dt: Option<f64>,
    /// Check `fixed_dt` against the laws' stability limits before the run (the start-up
    /// refusal). Default true. False runs a step the check would refuse, and leaves it to the
    /// run-time detector (`engine::guard`) to stop the run if it diverges: for probing where a
    /// scene's real limit lies (the check is conservative by up to sqrt(2)).
    pub check_fixed_dt: bool,
    /// Safety factor on sqrt(m/k) for the adaptive step. Default 0.5 (leapfrog is stable below
    /// about 1.4, see `engine::cpu::timestep`).
    pub elastic_safety: f64,
    /// Largest fraction of the tensile peak displacement q_t that a bond may move in one step
    /// (the seed's accuracy condition; it gives no value). Default 0.05.
    pub tensile_fraction: f64,
    /// Largest fraction of the Hertz contact duration at the current largest speed. Default
    /// 0.02: at least 50 steps per impact (LIGGGHTS warns above 0.1).
    pub contact_fraction: f64,
    /// Largest time step \[s\]. Default 1e-3.
    pub dt_max: f64,
    /// Interval of the time-series output \[s\]. Default 1e-3.
    pub output_interval: f64,
    /// Interval of the particle frames in the NetCDF file \[s\], rounded to a multiple of
    /// `output_interval`. Default: 10 output intervals.
    pub frame_interval: Option<f64>,
}

impl Default for TimeControl {
    fn default() -> Self {
        TimeControl {
            end: 0.1,
            fixed_dt: None,
            check_fixed_dt: true,
            elastic_safety: 0.5,
            tensile_fraction: 0.05,
            contact_fraction: 0.02,
            dt_max: 1e-3,
            output_interval: 1e-3,
            frame_interval: None,
        }
    }
}

/// The effects a scene declares; the step is assembled from them.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EffectsSpec {
    /// Gravity acts. Default true.
    pub gravity: bool,
    /// Gravitational acceleration [m/s^2], acting along -z. Default 9.81.
    pub g: f64,
    /// Unbonded contacts between particles and with planes. Default true.
    pub contacts: bool,
    /// Bonds: "none", "elastic" (linear, unbreakable) or "fracture" (eqs 5-13). Default
    /// "fracture".
    pub bonds: BondMode,
}

impl Default for EffectsSpec {
    fn default() -> Self {
        EffectsSpec {
            gravity: true,
            g: 9.81,
            contacts: true,
            bonds: BondMode::Fracture,
        }
    }
}

fn default_backend() -> crate::engine::Backend {
    crate::engine::Backend::Cpu
}
