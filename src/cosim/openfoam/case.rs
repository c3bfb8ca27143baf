//! The working copy of an OpenFOAM case and its files: copied without earlier results, the
//! case's gravity and water density read, controlDict's times, the coupling's function
//! objects, the decomposition, OpenFOAM's time names.

use super::process::{run_tool, wm_project_dir};
use super::protocol;
use std::path::Path;
use std::process::Command;

/// Copies the case into the working copy: everything but earlier results (postProcessing,
/// processor folders, logs, the exchange folder).
pub(super) fn copy_case(from: &Path, to: &Path) -> Result<(), String> {
    std::fs::create_dir_all(to).map_err(|e| format!("cannot make {}: {e}", to.display()))?;
    let entries =
        std::fs::read_dir(from).map_err(|e| format!("cannot read {}: {e}", from.display()))?;
    for entry in entries {
        let entry = entry.map_err(|e| e.to_string())?;
        let name = entry.file_name().to_string_lossy().to_string();
        if name == "postProcessing"
            || name.starts_with("processor")
            || name.starts_with("log.")
            || name == protocol::FOLDER
        {
            continue;
        }
        let (src, dst) = (entry.path(), to.join(&name));
        let kind = entry.file_type().map_err(|e| e.to_string())?;
        if kind.is_dir() {
            copy_case(&src, &dst)?;
        } else {
            std::fs::copy(&src, &dst)
                .map_err(|e| format!("cannot copy {} to {}: {e}", src.display(), dst.display()))?;
        }
    }
    Ok(())
}

/// The case's gravity's magnitude, from `constant/g` \[m/s^2\].
pub(super) fn case_gravity(work: &Path) -> Result<f64, String> {
    let path = work.join("constant/g");
    let text = std::fs::read_to_string(&path)
        .map_err(|err| format!("cannot read {}: {err}", path.display()))?;
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("value"))
        .ok_or_else(|| format!("{}: no value entry", path.display()))?;
    let v: Vec<f64> = line
        .replace(['(', ')', ';'], " ")
        .split_whitespace()
        .skip(1)
        .map(|w| w.parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("{}: value is not a vector: \"{line}\"", path.display()))?;
    if v.len() != 3 {
        return Err(format!(
            "{}: value is not a vector: \"{line}\"",
            path.display()
        ));
    }
    Ok((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
}

/// Checks the scene's water density against the case's (`water { rho ...; }` in
/// `constant/transportProperties`, where it is written so).
pub(super) fn check_water_density(work: &Path, rho: f64) -> Result<(), String> {
    let path = work.join("constant/transportProperties");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(());
    };
    let Some(start) = text.find("\nwater") else {
        return Ok(());
    };
    let block = &text[start..];
    let block = &block[..block.find('}').unwrap_or(block.len())];
    let case_rho = block.lines().find_map(|l| {
        let mut w = l.split_whitespace();
        (w.next() == Some("rho"))
            .then(|| {
                w.last()
                    .and_then(|v| v.trim_end_matches(';').parse::<f64>().ok())
            })
            .flatten()
    });
    match case_rho {
        Some(c) if (c - rho).abs() > 1e-9 * rho => Err(format!(
            "water_density is {rho} kg/m^3 but {} gives the water rho {c}",
            path.display()
        )),
        _ => Ok(()),
    }
}

/// The coupling's function objects for `system/breakwaterCoupling`: the patch's pressures
/// (`surfaces`), its force (`forces`) and the handshake (`systemCall`), each at every window's
/// end. (Public for the overhead benchmark, which runs the first two without the third.)
pub fn coupling_dict(patch: &str, window: f64) -> String {
    format!(
        r#"// Written by breakwater's OpenFOAM partner: the wall patch's pressures and force at every
// coupling window's end ({window} s), then the handshake (src/cosim/openfoam/protocol.rs).
breakwaterPressure
{{
    type            surfaces;
    libs            (sampling);
    writeControl    adjustableRunTime;
    writeInterval   {window:e};
    surfaceFormat   raw;
    fields          (p);
    surfaces
    (
        {patch} {{ type patch; patches ({patch}); interpolate false; }}
    );
}}
breakwaterForce
{{
    type            forces;
    libs            (forces);
    writeControl    adjustableRunTime;
    writeInterval   {window:e};
    patches         ({patch});
    rho             rho;
    CofR            (0 0 0);
    log             false;
}}
breakwaterSync
{{
    type            systemCall;
    libs            (utilityFunctionObjects);
    writeControl    adjustableRunTime;
    writeInterval   {window:e};
    executeCalls    ();
    writeCalls      ("sh breakwater/sync.sh breakwaterPressure");
}}
"#
    )
}

/// The pressure sample at the start (`interFoam -postProcess`).
pub(super) fn initial_dict(patch: &str) -> String {
    format!(
        r#"FoamFile
{{
    version     2.0;
    format      ascii;
    class       dictionary;
    object      breakwaterInitial;
}}
// Written by breakwater's OpenFOAM partner: the wall pressure at the start.
functions
{{
    breakwaterInitial
    {{
        type            surfaces;
        libs            (sampling);
        surfaceFormat   raw;
        fields          (p);
        surfaces ( {patch} {{ type patch; patches ({patch}); interpolate false; }} );
    }}
}}
"#
    )
}

/// Sets one entry of a case file with `foamDictionary`.
fn foam_set(work: &Path, file: &str, entry: &str, value: &str) -> Result<(), String> {
    let path = work.join(file);
    let out = Command::new("foamDictionary")
        .arg("-entry")
        .arg(entry)
        .arg("-set")
        .arg(value)
        .arg(&path)
        .env("WM_PROJECT_DIR", wm_project_dir())
        .output()
        .map_err(|e| format!("cannot run foamDictionary ({e}); is OpenFOAM installed?"))?;
    if !out.status.success() {
        return Err(format!(
            "foamDictionary cannot set {entry} in {}: {}",
            path.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    Ok(())
}

/// The controlDict's entries the partner sets: the times, adjustable steps, 12 digits.
fn control_entries(start: &str, end: f64, interval: f64) -> [(&'static str, String); 9] {
    [
        ("startFrom", "startTime".to_string()),
        ("startTime", start.to_string()),
        ("endTime", time_name(end)),
        ("stopAt", "endTime".into()),
        ("writeControl", "adjustable".into()),
        ("writeInterval", format!("{interval:e}")),
        ("timeFormat", "general".into()),
        ("timePrecision", "12".into()),
        ("adjustTimeStep", "yes".into()),
    ]
}

/// Writes the case's controlDict `text` into `work` with the partner's times set
/// ([`control_entries`]), by text: foamDictionary would drop the #includeIfPresent.
pub(super) fn write_control_dict(
    work: &Path,
    text: &str,
    start: &str,
    end: f64,
    interval: f64,
) -> Result<(), String> {
    let mut control = text.to_string();
    for (entry, value) in control_entries(start, end, interval) {
        control = set_top_level(&control, entry, &value);
    }
    let path = work.join("system/controlDict");
    std::fs::write(&path, control).map_err(|err| format!("cannot write {}: {err}", path.display()))
}

/// Sets `decomposeParDict` to `ranks` slices along x and decomposes the case.
pub(super) fn decompose(work: &Path, ranks: usize) -> Result<(), String> {
    let set = |entry: &str, value: String| foam_set(work, "system/decomposeParDict", entry, &value);
    set("numberOfSubdomains", ranks.to_string())?;
    set("method", "simple".into())?;
    set("coeffs", format!("{{ n ({ranks} 1 1); }}"))?;
    set(
        "simpleCoeffs",
        format!("{{ n ({ranks} 1 1); delta 0.001; }}"),
    )?;
    run_tool(work, "decomposePar", &["-force"], "log.decomposePar")
}

/// `text` (an OpenFOAM dictionary) with its top-level entry `key` set to `value`: the line
/// that starts with the key replaced, or the entry added at the end.
fn set_top_level(text: &str, key: &str, value: &str) -> String {
    let entry = format!("{key} {value};");
    let mut found = false;
    let mut out: Vec<String> = text
        .lines()
        .map(|line| {
            let first = line.split_whitespace().next();
            if !found && !line.starts_with(char::is_whitespace) && first == Some(key) {
                found = true;
                entry.clone()
            } else {
                line.to_string()
            }
        })
        .collect();
    if !found {
        out.push(entry);
    }
    out.join("\n") + "\n"
}

/// OpenFOAM's name for a time (general format, 12 digits, as the case is told to write).
pub(super) fn time_name(t: f64) -> String {
    let s = format!("{:.12}", t);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-" {
        "0".into()
    } else {
        s.into()
    }
}
