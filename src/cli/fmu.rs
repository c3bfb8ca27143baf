//! `breakwater fmu inspect`: what an FMU archive says about itself.

use crate::cosim::fmu;
use anyhow::{anyhow, Result};

/// What `fmu inspect` is asked to do.
#[derive(clap::Args)]
pub struct InspectArgs {
    /// The .fmu archive.
    pub file: std::path::PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Prints the FMU's description as a table, or as JSON with `json`.
pub fn inspect(args: InspectArgs) -> Result<()> {
    let InspectArgs { file, json } = args;
    let info = fmu::inspect(&file).map_err(|e| anyhow!(e))?;
    let text = if json {
        format!(
            "{}\n",
            serde_json::to_string_pretty(&info).expect("the description serialises")
        )
    } else {
        info.table()
    };
    super::print_or_pipe_closed(&text)
}
