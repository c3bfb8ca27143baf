//! Co-simulation partners registered by their key under the scene's `[cosim]` table: a partner
//! model is one module that holds its table's schema, its checks and its build, and registers
//! itself with one line in [`PARTNERS`](super::PARTNERS). The `[cosim]` table keeps every registered key's
//! TOML as it comes (`CosimSpec::partners`); `scene::parse` has the model check it (at the
//! line of a bad value, as the load models' tables), the run has it build its partners, and the
//! master steps them in the order of [`PARTNERS`](super::PARTNERS), the DEM partner last.
//!
//! Like the load models (`loads::model`), this module knows no scene: a model sees the scene
//! text and plain data, and reports an error as the key under `[cosim]` and a message.

use super::{Connection, Partner};
use crate::loads::model::CheckError;
use crate::loads::wave::WaveLoad;
use std::path::{Path, PathBuf};

/// What a partner model's check sees besides its table.
#[derive(Clone, Copy, Debug)]
pub struct CheckContext {
    /// The coupling window \[s\].
    pub window: f64,
    /// Whether the scene has the built-in wave's table (`[wave]`).
    pub has_wave: bool,
}

/// What a partner model builds its partners against.
pub struct BuildContext<'a> {
    /// The folder of the scene file (a relative path in a table is relative to it).
    pub folder: &'a Path,
    /// The run's output folder, if it has one.
    pub out: Option<&'a Path>,
    /// The coupling window \[s\].
    pub window: f64,
    /// The run's start (a restart's checkpoint time) and end \[s\].
    pub start_time: f64,
    /// The run's end \[s\].
    pub end_time: f64,
    /// The run's checkpoint period, if it writes checkpoints \[s\].
    pub checkpoint_every: Option<f64>,
    /// Whether the run resumes from a checkpoint.
    pub resumed: bool,
    /// Every connection of the scene (an FMU partner exposes what they name of it).
    pub connections: &'a [Connection],
    /// The scene's built-in wave load, if it has one.
    pub wave: Option<&'a WaveLoad>,
    /// The DEM partner's armour particles, where it takes a force per particle
    /// (`[cosim.dem] armour`): their z against the DEM's still water level.
    pub armour: Option<&'a [crate::cosim::ArmourParticle]>,
}

/// A partner model: its key under `[cosim]`, its checks and its build.
pub trait PartnerModel: Sync {
    /// The key under `[cosim]` (`[cosim.openfoam]`: `"openfoam"`).
    fn key(&self) -> &'static str;
    /// Reads its table from the scene text (so that an error has its line), checks its
    /// values, and returns the names of the partners it makes.
    fn check(&self, text: &str, ctx: &CheckContext) -> Result<Vec<String>, CheckError>;
    /// Makes its partners from its (checked) table.
    fn build(
        &self,
        table: &toml::Value,
        ctx: &BuildContext,
    ) -> Result<Vec<Box<dyn Partner>>, String>;
    /// Why its partners cannot continue from a checkpoint, if they cannot: what they are
    /// ("FMUs") and where their state is not ("the FMUs' states are not in it").
    fn not_restartable(&self) -> Option<(&'static str, &'static str)> {
        None
    }
    /// The table with its file paths made absolute against `folder` (for a copy of the scene
    /// written elsewhere, such as a realisation's).
    fn rebase(&self, _table: &mut toml::Value, _folder: &Path) {}
}

/// `p` made absolute against `folder` (canonical where it exists).
pub fn absolute(folder: &Path, p: &str) -> String {
    let joined: PathBuf = folder.join(p);
    std::fs::canonicalize(&joined)
        .unwrap_or(joined)
        .display()
        .to_string()
}

/// A checked table read back as its model's type (the check read it from the text).
pub fn typed<T: serde::de::DeserializeOwned>(table: &toml::Value, key: &str) -> Result<T, String> {
    table
        .clone()
        .try_into()
        .map_err(|e| format!("cosim.{key}: {e}"))
}
