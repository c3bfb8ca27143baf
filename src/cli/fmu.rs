//! `breakwater fmu inspect`: what an FMU archive says about itself.

use crate::cosim::fmu;
use anyhow::{anyhow, Result};

/// Prints the FMU's description as a table, or as JSON with `json`.
pub fn inspect(file: &std::path::Path, json: bool) -> Result<()> {
    let info = fmu::inspect(file).map_err(|e| anyhow!(e))?;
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
