//! Packs the FMUs of `fmus/` into `.fmu` archives: `fmu-bundle OUT_DIR`, run after
//! `cargo build --release -p goda_wave -p caisson -p fmu-bundle` (`scripts/build-fmus.sh` does
//! both). The shared libraries are taken from beside this program (target/release).
//!
//! - `goda_wave.fmu` (FMI 3.0): the model description is made from the model's own metadata
//!   (`fmi-export`'s `Model::build_toplevel_metadata`, called here directly since this program
//!   links the model), the way `cargo fmi bundle` makes it, without installing cargo-fmi and
//!   without its requirement that the same rustc build both.
//! - `caisson.fmu` (FMI 2.0): its hand-written `modelDescription.xml`.
//!
//! No generation date is written: the same sources give the same archives.

use fmi::fmi3::schema;
use fmi_export::fmi3::Model;
use std::io::Write;
use std::path::{Path, PathBuf};

fn main() {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "target/fmu".into());
    if let Err(e) = run(Path::new(&out)) {
        eprintln!("fmu-bundle: {e}");
        std::process::exit(1);
    }
}

fn run(out: &Path) -> Result<(), String> {
    let exe = std::env::current_exe().map_err(|e| format!("cannot find this program: {e}"))?;
    let dir = exe
        .parent()
        .ok_or("this program has no folder")?
        .to_path_buf();
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let lib = |name: &str| -> Result<PathBuf, String> {
        let p = dir.join(format!("lib{name}.so"));
        if p.is_file() {
            Ok(p)
        } else {
            Err(format!(
                "{} is missing: build it first (cargo build --release -p {name})",
                p.display()
            ))
        }
    };
    let goda = goda_description()?;
    pack(
        &out.join("goda_wave.fmu"),
        &goda,
        "binaries/x86_64-linux/goda_wave.so",
        &lib("goda_wave")?,
    )?;
    let caisson_xml = include_str!("../../caisson/modelDescription.xml");
    pack(
        &out.join("caisson.fmu"),
        caisson_xml,
        "binaries/linux64/caisson.so",
        &lib("caisson")?,
    )?;
    println!("{}", out.join("goda_wave.fmu").display());
    println!("{}", out.join("caisson.fmu").display());
    Ok(())
}

/// goda_wave's FMI 3.0 model description.
fn goda_description() -> Result<String, String> {
    let meta = goda_wave::GodaWave::build_toplevel_metadata();
    let id = "goda_wave";
    let md = schema::Fmi3ModelDescription {
        fmi_version: "3.0".into(),
        model_name: id.into(),
        instantiation_token: goda_wave::GodaWave::INSTANTIATION_TOKEN.into(),
        description: Some(
            "Goda's wave pressure profile on a caisson under a periodic half-sine pulse".into(),
        ),
        version: Some(env!("CARGO_PKG_VERSION").into()),
        license: Some("MIT OR Apache-2.0".into()),
        generation_tool: Some("breakwater fmus/goda_wave (fmi-export 0.3)".into()),
        model_variables: meta.model_variables,
        model_structure: meta.model_structure,
        default_experiment: Some(schema::DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(5.0),
            step_size: Some(0.01),
            ..Default::default()
        }),
        co_simulation: Some(schema::Fmi3CoSimulation {
            model_identifier: id.into(),
            can_handle_variable_communication_step_size: Some(true),
            has_event_mode: Some(false),
            ..Default::default()
        }),
        ..Default::default()
    };
    fmi::schema::serialize(&md, false).map_err(|e| format!("goda_wave's model description: {e}"))
}

/// Writes an FMU archive: the model description and one shared library.
fn pack(path: &Path, xml: &str, lib_entry: &str, lib: &Path) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let tmp = path.with_extension("fmu.part");
    let file = std::fs::File::create(&tmp).map_err(|e| err(&e))?;
    let mut z = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip::DateTime::default());
    z.start_file("modelDescription.xml", opts)
        .map_err(|e| err(&e))?;
    z.write_all(xml.as_bytes()).map_err(|e| err(&e))?;
    z.start_file(lib_entry, opts).map_err(|e| err(&e))?;
    let bytes = std::fs::read(lib).map_err(|e| err(&e))?;
    z.write_all(&bytes).map_err(|e| err(&e))?;
    z.finish().map_err(|e| err(&e))?;
    std::fs::rename(&tmp, path).map_err(|e| err(&e))
}
