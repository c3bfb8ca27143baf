//! `[[cosim.fmu]]`: FMUs as partners, registered in `cosim::registry` by their key; the
//! table's schema, checks and build.
//!
//! ```toml
//! [[cosim.fmu]]
//! name = "caisson"
//! file = "target/fmu/caisson.fmu"   # relative to the scene file
//! parameters = { mass = 2e6 }
//! start = {}                        # start values by variable name
//! units = {}                        # for variables whose model description gives none
//! logging = false                   # the FMU's debug log
//! ```

use super::{FmuPartner, FmuSpec};
use crate::cosim::registry::{absolute, typed, BuildContext, CheckContext, PartnerModel};
use crate::cosim::Partner;
use crate::loads::model::{table_at, CheckError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The table's key under `[cosim]`.
pub const KEY: &str = "fmu";

/// One `[[cosim.fmu]]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FmuTable {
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

/// The FMU partners' model (see the module's documentation).
pub struct FmuModel;

impl PartnerModel for FmuModel {
    fn key(&self) -> &'static str {
        KEY
    }

    fn check(&self, text: &str, _: &CheckContext) -> Result<Vec<String>, CheckError> {
        let fmus = table_at::<Vec<FmuTable>>(text, &["cosim", KEY]).map_err(CheckError::Parse)?;
        Ok(fmus
            .unwrap_or_default()
            .into_iter()
            .map(|f| f.name)
            .collect())
    }

    fn build(
        &self,
        table: &toml::Value,
        ctx: &BuildContext,
    ) -> Result<Vec<Box<dyn Partner>>, String> {
        let fmus: Vec<FmuTable> = typed(table, KEY)?;
        let mut partners: Vec<Box<dyn Partner>> = Vec::new();
        for f in &fmus {
            let fs = FmuSpec {
                name: f.name.clone(),
                file: ctx.folder.join(&f.file),
                parameters: f.parameters.clone(),
                start: f.start.clone(),
                units: f.units.clone(),
                inputs: ctx
                    .connections
                    .iter()
                    .filter(|c| c.to == f.name)
                    .map(|c| c.input.clone())
                    .collect(),
                outputs: ctx
                    .connections
                    .iter()
                    .filter(|c| c.from == f.name)
                    .map(|c| c.output.clone())
                    .collect::<std::collections::BTreeSet<_>>()
                    .into_iter()
                    .collect(),
                logging: f.logging,
                start_time: 0.0,
                stop_time: ctx.end_time,
            };
            let p = FmuPartner::new(&fs)?;
            if let Some(hi) = p.capabilities().fixed_internal_step_size {
                if !crate::cosim::is_multiple(ctx.window, hi) {
                    return Err(format!(
                        "FMU \"{}\" steps internally by {hi} s (fixedInternalStepSize): the window ({} s) must be a multiple of it",
                        f.name, ctx.window
                    ));
                }
            }
            partners.push(Box::new(p));
        }
        Ok(partners)
    }

    fn not_restartable(&self) -> Option<(&'static str, &'static str)> {
        Some(("FMUs", "the FMUs' states are not in it"))
    }

    fn rebase(&self, table: &mut toml::Value, folder: &Path) {
        if let toml::Value::Array(fmus) = table {
            for f in fmus {
                if let Some(toml::Value::String(file)) = f.get_mut("file") {
                    *file = absolute(folder, file);
                }
            }
        }
    }
}
