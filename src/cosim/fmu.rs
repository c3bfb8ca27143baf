//! FMUs as co-simulation partners: FMI 2.0 and 3.0 co-simulation FMUs through the `fmi` crate.
//!
//! [`inspect`] reads an archive's model description (without loading its binary) into an
//! [`FmuInfo`]: the version, the model, its capabilities, the default experiment and every
//! variable. [`FmuPartner::new`] checks the FMU against what the scene asks of it (the
//! variables it connects, the parameters and start values it sets) before anything is
//! instantiated, each failure with its own message; then it instantiates, sets the parameters
//! and start values, initialises, and steps.
//!
//! Limits, from the FMI standard and from `fmi` 0.8:
//! - Inputs are held across a window at one value. `fmi` 0.8 does not wrap FMI 2's
//!   fmi2SetRealInputDerivatives and FMI 3 co-simulation has no input derivatives, so an
//!   input the master extrapolates linearly is given its extrapolated value at the window's
//!   middle (exact on average for an input that varies linearly, where the window's start
//!   value lags by half a window).
//! - State save and restore (iterated coupling) for FMI 2 FMUs that declare
//!   canGetAndSetFMUstate; `fmi` 0.8 compiles FMI 3's out.
//! - Units: `fmi` 0.8 parses no unit attribute, so they are read from the model description's
//!   text here (FMI 2: the Real element's unit or its declared type's; FMI 3: the Float
//!   element's unit or its declared type's). Its FMI 3 parser is strict and refuses a float
//!   variable's `unit`, `quantity`, `displayUnit`, `relativeQuantity`, `unbounded` and
//!   `nominal`: the description is handed to it without them ([`inspect`] and the import
//!   alike). A connected variable without a unit takes the one the scene gives in the
//!   partner's `units`; one the FMU declares must agree with it.
//! - An FMU instance holds raw pointers and is not `Send`: a partner stays on the thread that
//!   made it (the master's).
//!
//! FMU log messages go to the run's log (stderr) with the instance's name ([`fmu_log`] keeps
//! the last of them for tests).

use super::{Partner, SignalSpec, WindowInput};
use fmi::traits::FmiStatus;
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

/// The FMI version of an FMU.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum FmiVersion {
    /// FMI 2.0.
    #[serde(rename = "2.0")]
    V2,
    /// FMI 3.0.
    #[serde(rename = "3.0")]
    V3,
}

/// An FMU's co-simulation capabilities.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CoSimCaps {
    /// The binary's name without the platform's suffix.
    pub model_identifier: String,
    /// Whether every communication step may have its own size.
    pub can_handle_variable_communication_step_size: bool,
    /// A fixed internal step \[s\] every communication step must be a multiple of (FMI 3).
    pub fixed_internal_step_size: Option<f64>,
    /// Whether the state can be saved and restored.
    pub can_get_and_set_fmu_state: bool,
    /// Whether it takes input derivatives (FMI 2).
    pub can_interpolate_inputs: bool,
    /// The highest order of output derivatives it gives.
    pub max_output_derivative_order: u32,
}

/// The default experiment of a model description.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct DefaultExperiment {
    /// Start time \[s\].
    pub start_time: Option<f64>,
    /// Stop time \[s\].
    pub stop_time: Option<f64>,
    /// Tolerance.
    pub tolerance: Option<f64>,
    /// Step size \[s\].
    pub step_size: Option<f64>,
}

/// One variable of an FMU.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Variable {
    /// Its name.
    pub name: String,
    /// Its value reference.
    pub value_reference: u32,
    /// parameter, input, output, local, independent, ...
    pub causality: String,
    /// constant, fixed, tunable, discrete, continuous.
    pub variability: String,
    /// Real, Integer, Boolean, String (FMI 2); Float64, Int32, ... (FMI 3).
    pub type_name: String,
    /// Its unit, if the model description gives one.
    pub unit: Option<String>,
    /// Its start value as written, if any.
    pub start: Option<String>,
    /// Its number of values (1 for a scalar; an FMI 3 array's fixed size).
    pub len: usize,
    /// Its description.
    pub description: Option<String>,
}

/// What an FMU archive says about itself.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FmuInfo {
    /// The archive.
    pub file: String,
    /// The FMI version.
    pub fmi_version: FmiVersion,
    /// The model's name.
    pub model_name: String,
    /// The tool that made it.
    pub generation_tool: Option<String>,
    /// The model's description.
    pub description: Option<String>,
    /// Co-simulation capabilities (None: the FMU has no co-simulation interface).
    pub co_simulation: Option<CoSimCaps>,
    /// Whether it has a model-exchange interface.
    pub model_exchange: bool,
    /// The default experiment.
    pub default_experiment: Option<DefaultExperiment>,
    /// Every variable, in the model description's order.
    pub variables: Vec<Variable>,
    /// The shared libraries in the archive (paths under binaries/).
    pub binaries: Vec<String>,
}

impl FmuInfo {
    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The path of the binary this platform loads, for `model_identifier`.
    pub fn platform_binary(&self, model_identifier: &str) -> String {
        let folder = match self.fmi_version {
            FmiVersion::V2 => "linux64",
            FmiVersion::V3 => "x86_64-linux",
        };
        format!("binaries/{folder}/{model_identifier}.so")
    }

    /// The variables as a table (name, causality, variability, type, unit, start).
    pub fn table(&self) -> String {
        let mut s = String::new();
        let version = match self.fmi_version {
            FmiVersion::V2 => "2.0",
            FmiVersion::V3 => "3.0",
        };
        s += &format!("file             {}\n", self.file);
        s += &format!("FMI version      {version}\n");
        s += &format!("model            {}\n", self.model_name);
        if let Some(d) = &self.description {
            s += &format!("description      {d}\n");
        }
        s += &format!(
            "generation tool  {}\n",
            self.generation_tool.as_deref().unwrap_or("-")
        );
        s += &format!(
            "interfaces       {}{}\n",
            if self.co_simulation.is_some() {
                "co-simulation "
            } else {
                ""
            },
            if self.model_exchange {
                "model-exchange"
            } else {
                ""
            }
        );
        if let Some(c) = &self.co_simulation {
            s += &format!("model identifier {}\n", c.model_identifier);
            s += &format!(
                "capabilities     variable communication step: {}; fixed internal step: {}; get/set state: {}; interpolates inputs: {}; output derivatives up to order {}\n",
                yes(c.can_handle_variable_communication_step_size),
                c.fixed_internal_step_size.map_or("-".into(), |h| format!("{h} s")),
                yes(c.can_get_and_set_fmu_state),
                yes(c.can_interpolate_inputs),
                c.max_output_derivative_order
            );
        }
        if let Some(e) = &self.default_experiment {
            let f = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v}"));
            s += &format!(
                "default experiment start {} s, stop {} s, tolerance {}, step {} s\n",
                f(e.start_time),
                f(e.stop_time),
                f(e.tolerance),
                f(e.step_size)
            );
        }
        s += &format!("binaries         {}\n", self.binaries.join(", "));
        s += &format!(
            "\n{:<20} {:>4} {:<12} {:<11} {:<8} {:>4} {:<8} {}\n",
            "variable", "vr", "causality", "variability", "type", "size", "unit", "start"
        );
        for v in &self.variables {
            s += &format!(
                "{:<20} {:>4} {:<12} {:<11} {:<8} {:>4} {:<8} {}\n",
                v.name,
                v.value_reference,
                v.causality,
                v.variability,
                v.type_name,
                v.len,
                v.unit.as_deref().unwrap_or("-"),
                v.start.as_deref().unwrap_or("-")
            );
        }
        s
    }
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

/// Reads an FMU archive's model description and binary list (nothing is loaded or run).
pub fn inspect(path: &Path) -> Result<FmuInfo, String> {
    let file = path.display().to_string();
    let f = std::fs::File::open(path).map_err(|e| format!("{file}: cannot open the FMU: {e}"))?;
    let mut zip = zip::ZipArchive::new(f).map_err(|e| {
        format!("{file}: not an FMU: the archive cannot be read as a zip file ({e})")
    })?;
    let binaries: Vec<String> = zip
        .file_names()
        .filter(|n| n.starts_with("binaries/") && !n.ends_with('/'))
        .map(String::from)
        .collect();
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .map_err(|_| format!("{file}: not an FMU: the archive has no modelDescription.xml"))?
        .read_to_string(&mut xml)
        .map_err(|e| format!("{file}: modelDescription.xml cannot be read ({e})"))?;
    let root = start_tags(&xml, "fmiModelDescription");
    let version = root
        .first()
        .and_then(|t| attr(t, "fmiVersion"))
        .ok_or_else(|| format!("{file}: modelDescription.xml has no fmiModelDescription element with an fmiVersion"))?;
    let bad = |e: &dyn std::fmt::Display| format!("{file}: modelDescription.xml is not valid: {e}");
    let mut info = if version.starts_with("2.") {
        let md: fmi::schema::fmi2::Fmi2ModelDescription = xml.parse().map_err(|e| bad(&e))?;
        fmi2_info(&md, &xml)
    } else if version.starts_with("3.") {
        let md: fmi::schema::fmi3::Fmi3ModelDescription =
            fmi::schema::deserialize(&fmi3_for_schema(&xml)).map_err(|e| bad(&e))?;
        fmi3_info(&md, &xml)
    } else {
        return Err(format!(
            "{file}: FMI version {version} is not supported (2.0 and 3.0 are)"
        ));
    };
    info.file = file;
    info.binaries = binaries;
    Ok(info)
}

fn fmi2_info(md: &fmi::schema::fmi2::Fmi2ModelDescription, xml: &str) -> FmuInfo {
    use fmi::schema::fmi2::ScalarVariableElement as E;
    let units = fmi2_units(xml);
    let variables = md
        .model_variables
        .variables
        .iter()
        .map(|v| {
            let (type_name, start) = match &v.elem {
                E::Real(r) => ("Real", r.start.map(|s| s.to_string())),
                E::Integer(i) => ("Integer", i.start.map(|s| s.to_string())),
                E::Boolean(b) => ("Boolean", b.start.map(|s| s.to_string())),
                E::String => ("String", None),
                E::Enumeration => ("Enumeration", None),
            };
            Variable {
                name: v.name.clone(),
                value_reference: v.value_reference,
                causality: v.causality.to_string(),
                variability: v
                    .variability
                    .map_or("continuous".to_string(), |x| x.to_string()),
                type_name: type_name.into(),
                unit: units.get(&v.name).cloned(),
                start,
                len: 1,
                description: v.description.clone(),
            }
        })
        .collect();
    FmuInfo {
        file: String::new(),
        fmi_version: FmiVersion::V2,
        model_name: md.model_name.clone(),
        generation_tool: md.generation_tool.clone(),
        description: md.description.clone(),
        co_simulation: md.co_simulation.as_ref().map(|c| CoSimCaps {
            model_identifier: c.model_identifier.clone(),
            can_handle_variable_communication_step_size: c
                .can_handle_variable_communication_step_size
                .unwrap_or(false),
            fixed_internal_step_size: None,
            can_get_and_set_fmu_state: c.can_get_and_set_fmu_state.unwrap_or(false),
            can_interpolate_inputs: c.can_interpolate_inputs.unwrap_or(false),
            max_output_derivative_order: c.max_output_derivative_order.unwrap_or(0),
        }),
        model_exchange: md.model_exchange.is_some(),
        default_experiment: md.default_experiment.as_ref().map(|e| DefaultExperiment {
            start_time: e.start_time,
            stop_time: e.stop_time,
            tolerance: e.tolerance,
            step_size: e.step_size,
        }),
        variables,
        binaries: Vec::new(),
    }
}

fn fmi3_info(md: &fmi::schema::fmi3::Fmi3ModelDescription, xml: &str) -> FmuInfo {
    use fmi::schema::fmi3::{AbstractVariableTrait, ArrayableVariableTrait, Variable as V};
    let units = fmi3_units(xml);
    let variables = md
        .model_variables
        .variables
        .iter()
        .map(|var| {
            let (type_name, start, dims): (&str, Option<String>, usize) = {
                macro_rules! of {
                    ($x:expr, $t:literal) => {{
                        let start = $x.start.as_ref().map(|s| {
                            s.0.iter()
                                .map(|v| v.to_string())
                                .collect::<Vec<_>>()
                                .join(" ")
                        });
                        let len = $x
                            .dimensions()
                            .iter()
                            .map(|d| d.as_fixed().unwrap_or(0) as usize)
                            .product::<usize>();
                        ($t, start, len)
                    }};
                }
                match var {
                    V::Float64(x) => of!(x, "Float64"),
                    V::Float32(x) => of!(x, "Float32"),
                    V::Int8(x) => of!(x, "Int8"),
                    V::UInt8(x) => of!(x, "UInt8"),
                    V::Int16(x) => of!(x, "Int16"),
                    V::UInt16(x) => of!(x, "UInt16"),
                    V::Int32(x) => of!(x, "Int32"),
                    V::UInt32(x) => of!(x, "UInt32"),
                    V::Int64(x) => of!(x, "Int64"),
                    V::UInt64(x) => of!(x, "UInt64"),
                    V::Boolean(x) => of!(x, "Boolean"),
                    V::String(_) => ("String", None, 1),
                    V::Binary(_) => ("Binary", None, 1),
                    V::Clock(_) => ("Clock", None, 1),
                }
            };
            let a: &dyn AbstractVariableTrait = match var {
                V::Float64(x) => x,
                V::Float32(x) => x,
                V::Int8(x) => x,
                V::UInt8(x) => x,
                V::Int16(x) => x,
                V::UInt16(x) => x,
                V::Int32(x) => x,
                V::UInt32(x) => x,
                V::Int64(x) => x,
                V::UInt64(x) => x,
                V::Boolean(x) => x,
                V::String(x) => x,
                V::Binary(x) => x,
                V::Clock(x) => x,
            };
            Variable {
                name: a.name().to_string(),
                value_reference: a.value_reference(),
                causality: a.causality().to_string(),
                variability: a.variability().to_string(),
                type_name: type_name.into(),
                unit: units.get(a.name()).cloned(),
                start,
                len: dims,
                description: a.description().map(String::from),
            }
        })
        .collect();
    FmuInfo {
        file: String::new(),
        fmi_version: FmiVersion::V3,
        model_name: md.model_name.clone(),
        generation_tool: md.generation_tool.clone(),
        description: md.description.clone(),
        co_simulation: md.co_simulation.as_ref().map(|c| CoSimCaps {
            model_identifier: c.model_identifier.clone(),
            can_handle_variable_communication_step_size: c
                .can_handle_variable_communication_step_size
                .unwrap_or(false),
            fixed_internal_step_size: c.fixed_internal_step_size,
            can_get_and_set_fmu_state: c.can_get_and_set_fmu_state.unwrap_or(false),
            can_interpolate_inputs: false,
            max_output_derivative_order: c.max_output_derivative_order.unwrap_or(0),
        }),
        model_exchange: md.model_exchange.is_some(),
        default_experiment: md.default_experiment.as_ref().map(|e| DefaultExperiment {
            start_time: e.start_time,
            stop_time: e.stop_time,
            tolerance: e.tolerance,
            step_size: e.step_size,
        }),
        variables,
        binaries: Vec::new(),
    }
}

/// The text of every start tag `<tag ...>` in `xml` (attributes included, without the `<`).
fn start_tags<'a>(xml: &'a str, tag: &str) -> Vec<&'a str> {
    let open = format!("<{tag}");
    let mut out = Vec::new();
    let mut rest = xml;
    while let Some(i) = rest.find(&open) {
        let after = &rest[i + open.len()..];
        // `<Float64` must not match `<Float64Type`.
        if after.starts_with(|c: char| c.is_whitespace() || c == '>' || c == '/') {
            let end = after.find('>').unwrap_or(after.len());
            out.push(&after[..end]);
        }
        rest = after;
    }
    out
}

/// The value of attribute `name` in a start tag's text.
fn attr(tag: &str, name: &str) -> Option<String> {
    let mut rest = tag;
    let key = format!("{name}=");
    while let Some(i) = rest.find(&key) {
        let before_ok = i == 0 || rest[..i].ends_with(char::is_whitespace);
        let after = &rest[i + key.len()..];
        let quote = after.chars().next()?;
        if before_ok && (quote == '"' || quote == '\'') {
            let body = &after[1..];
            let end = body.find(quote)?;
            return Some(
                body[..end]
                    .replace("&quot;", "\"")
                    .replace("&apos;", "'")
                    .replace("&lt;", "<")
                    .replace("&gt;", ">")
                    .replace("&amp;", "&"),
            );
        }
        rest = after;
    }
    None
}

/// The attributes of FMI 3 float variables that `fmi-schema` 0.8 does not know and refuses
/// (its parser is strict): the units are read here from the text, the rest is not used.
const FMI3_FLOAT_ATTRIBUTES_UNKNOWN_TO_FMI_SCHEMA: [&str; 6] = [
    "quantity",
    "unit",
    "displayUnit",
    "relativeQuantity",
    "unbounded",
    "nominal",
];

/// An FMI 3 model description `fmi-schema` 0.8 parses: its float variables without the
/// attributes it does not know (an FMU that gives a variable's unit directly would be
/// refused otherwise). Unchanged where there are none.
fn fmi3_for_schema(xml: &str) -> std::borrow::Cow<'_, str> {
    let mut out = String::with_capacity(xml.len());
    let mut rest = xml;
    let mut changed = false;
    while let Some(i) = rest.find("<Float") {
        let after = &rest[i..];
        let name_end = after[1..]
            .find(|c: char| c.is_whitespace() || c == '>' || c == '/')
            .map_or(after.len(), |e| e + 1);
        let tag_name = &after[1..name_end];
        let end = after.find('>').map_or(after.len(), |e| e + 1);
        out.push_str(&rest[..i]);
        if tag_name == "Float64" || tag_name == "Float32" {
            let mut tag = after[..end].to_string();
            for a in FMI3_FLOAT_ATTRIBUTES_UNKNOWN_TO_FMI_SCHEMA {
                while let Some(t) = without_attr(&tag, a) {
                    tag = t;
                    changed = true;
                }
            }
            out.push_str(&tag);
        } else {
            out.push_str(&after[..end]);
        }
        rest = &after[end..];
    }
    if !changed {
        return std::borrow::Cow::Borrowed(xml);
    }
    out.push_str(rest);
    std::borrow::Cow::Owned(out)
}

/// A start tag's text without attribute `name` (and the space before it); None if it has
/// none.
fn without_attr(tag: &str, name: &str) -> Option<String> {
    let key = format!("{name}=");
    let mut from = 0;
    while let Some(i) = tag[from..].find(&key).map(|i| i + from) {
        let starts_word = tag[..i].ends_with(char::is_whitespace);
        let body = &tag[i + key.len()..];
        let quote = body.chars().next()?;
        if starts_word && (quote == '"' || quote == '\'') {
            let close = body[1..].find(quote)? + 1;
            let start = tag[..i].trim_end().len();
            return Some(format!("{}{}", &tag[..start], &body[close + 1..]));
        }
        from = i + key.len();
    }
    None
}

/// The archive with its model description made parsable by `fmi-schema` 0.8
/// ([`fmi3_for_schema`]), in memory; None where it parses as it is.
fn fmi3_archive_for_schema(path: &Path) -> Result<Option<Vec<u8>>, String> {
    let bad = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let f = std::fs::File::open(path).map_err(|e| bad(&e))?;
    let mut zip = zip::ZipArchive::new(f).map_err(|e| bad(&e))?;
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .map_err(|e| bad(&e))?
        .read_to_string(&mut xml)
        .map_err(|e| bad(&e))?;
    let fixed = fmi3_for_schema(&xml);
    if matches!(fixed, std::borrow::Cow::Borrowed(_)) {
        return Ok(None);
    }
    let mut out = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for i in 0..zip.len() {
        let mut e = zip.by_index(i).map_err(|e| bad(&e))?;
        let name = e.name().to_string();
        if e.is_dir() {
            out.add_directory(name, zip::write::SimpleFileOptions::default())
                .map_err(|e| bad(&e))?;
            continue;
        }
        let mut bytes = Vec::new();
        e.read_to_end(&mut bytes).map_err(|e| bad(&e))?;
        if name == "modelDescription.xml" {
            bytes = fixed.as_bytes().to_vec();
        }
        out.start_file(name, zip::write::SimpleFileOptions::default())
            .map_err(|e| bad(&e))?;
        std::io::Write::write_all(&mut out, &bytes).map_err(|e| bad(&e))?;
    }
    let cursor = out.finish().map_err(|e| bad(&e))?;
    Ok(Some(cursor.into_inner()))
}

/// FMI 2 units by variable name: the Real element's unit, else its declared type's.
fn fmi2_units(xml: &str) -> BTreeMap<String, String> {
    let mut types = BTreeMap::new();
    // <SimpleType name="X"> <Real unit="U"/> </SimpleType>
    let mut rest = xml;
    while let Some(i) = rest.find("<SimpleType") {
        let block_end = rest[i..]
            .find("</SimpleType>")
            .map_or(rest.len(), |e| i + e);
        let block = &rest[i..block_end];
        if let (Some(name), Some(real)) = (
            start_tags(block, "SimpleType")
                .first()
                .and_then(|t| attr(t, "name")),
            start_tags(block, "Real").first().copied(),
        ) {
            if let Some(u) = attr(real, "unit") {
                types.insert(name, u);
            }
        }
        rest = &rest[block_end.max(i + 1)..];
    }
    let mut units = BTreeMap::new();
    let mut rest = xml;
    while let Some(i) = rest.find("<ScalarVariable") {
        let block_end = rest[i..]
            .find("</ScalarVariable>")
            .map_or(rest.len(), |e| i + e);
        let block = &rest[i..block_end];
        let name = start_tags(block, "ScalarVariable")
            .first()
            .and_then(|t| attr(t, "name"));
        if let (Some(name), Some(real)) = (name, start_tags(block, "Real").first().copied()) {
            let unit = attr(real, "unit")
                .or_else(|| attr(real, "declaredType").and_then(|t| types.get(&t).cloned()));
            if let Some(u) = unit {
                units.insert(name, u);
            }
        }
        rest = &rest[block_end.max(i + 1)..];
    }
    units
}

/// FMI 3 units by variable name: the Float element's unit, else its declared type's.
fn fmi3_units(xml: &str) -> BTreeMap<String, String> {
    let mut types = BTreeMap::new();
    for tag in ["Float64Type", "Float32Type"] {
        for t in start_tags(xml, tag) {
            if let (Some(n), Some(u)) = (attr(t, "name"), attr(t, "unit")) {
                types.insert(n, u);
            }
        }
    }
    let mut units = BTreeMap::new();
    for tag in ["Float64", "Float32"] {
        for t in start_tags(xml, tag) {
            let Some(name) = attr(t, "name") else {
                continue;
            };
            let unit = attr(t, "unit")
                .or_else(|| attr(t, "declaredType").and_then(|d| types.get(&d).cloned()));
            if let Some(u) = unit {
                units.insert(name, u);
            }
        }
    }
    units
}

/// What a scene asks of an FMU partner.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FmuSpec {
    /// The partner's (and the FMU instance's) name.
    pub name: String,
    /// The archive.
    pub file: PathBuf,
    /// Parameters to set before initialisation, by variable name.
    pub parameters: BTreeMap<String, f64>,
    /// Start values of inputs and other variables with an exact or approximate start.
    pub start: BTreeMap<String, f64>,
    /// Units for connected variables whose model description gives none.
    pub units: BTreeMap<String, String>,
    /// The FMU variables the scene feeds (causality input).
    pub inputs: Vec<String>,
    /// The FMU variables the scene reads (causality output).
    pub outputs: Vec<String>,
    /// Whether to ask the FMU for its debug log.
    pub logging: bool,
    /// The co-simulation's start and end times \[s\] (for initialisation).
    pub start_time: f64,
    /// The end time \[s\].
    pub stop_time: f64,
}

/// An instance of one FMI version (one per partner: the size difference does not matter).
#[allow(clippy::large_enum_variant)]
enum Instance {
    V2 {
        inst: fmi::fmi2::instance::InstanceCS,
        saved: Option<fmi::fmi2::instance::FmuState>,
    },
    V3 {
        inst: fmi::fmi3::instance::InstanceCS,
    },
}

/// The loaded archive (its temporary folder lives as long as the instance).
#[allow(dead_code)]
enum Import {
    V2(fmi::fmi2::import::Fmi2Import),
    V3(fmi::fmi3::import::Fmi3Import),
}

/// One connected signal: its spec and value reference.
struct Port {
    spec: SignalSpec,
    vr: u32,
}

/// An FMU as a co-simulation partner (see the module's documentation).
pub struct FmuPartner {
    name: String,
    // Declared before `_import`: the instance is freed before the archive's folder goes.
    instance: Instance,
    _import: Import,
    inputs: Vec<Port>,
    outputs: Vec<Port>,
    /// The outputs at the last communication point.
    values: Vec<Vec<f64>>,
    /// The first communication step, for an FMU that needs them all equal.
    fixed_step: Option<f64>,
    caps: CoSimCaps,
    /// Whether the instance can still be terminated (initialised and not failed).
    live: bool,
}

/// Checks `spec` against the FMU's description: every failure names the FMU, the variable and
/// what was wrong. Returns the co-simulation capabilities and the connected ports.
fn check_spec(info: &FmuInfo, spec: &FmuSpec) -> Result<(CoSimCaps, Vec<Port>, Vec<Port>), String> {
    let who = format!("FMU \"{}\" ({})", spec.name, info.file);
    let caps = info.co_simulation.clone().ok_or_else(|| {
        format!(
            "{who} is a model-exchange FMU without a co-simulation interface: only co-simulation FMUs can be partners"
        )
    })?;
    let binary = info.platform_binary(&caps.model_identifier);
    if !info.binaries.contains(&binary) {
        return Err(format!(
            "{who} has no binary for this platform: {binary} is missing (the archive has {})",
            if info.binaries.is_empty() {
                "no binaries".to_string()
            } else {
                info.binaries.join(", ")
            }
        ));
    }
    let real = |v: &Variable| matches!(v.type_name.as_str(), "Real" | "Float64");
    let find = |name: &str, what: &str| {
        info.variable(name).ok_or_else(|| {
            let names: Vec<&str> = info.variables.iter().map(|v| v.name.as_str()).collect();
            format!(
                "{who} has no variable \"{name}\" ({what}); its variables are {}",
                names.join(", ")
            )
        })
    };
    let port = |name: &str, causality: &str| -> Result<Port, String> {
        let v = find(name, causality)?;
        if v.causality != causality {
            return Err(format!(
                "{who}: variable \"{name}\" has causality {}, but the scene connects it as an {causality}",
                v.causality
            ));
        }
        if !real(v) {
            return Err(format!(
                "{who}: variable \"{name}\" is of type {}; only Real (FMI 2) and Float64 (FMI 3) variables are exchanged",
                v.type_name
            ));
        }
        if !matches!(v.variability.as_str(), "continuous" | "discrete") {
            return Err(format!(
                "{who}: variable \"{name}\" has variability {}; an exchanged signal must be continuous or discrete",
                v.variability
            ));
        }
        if v.len == 0 {
            return Err(format!(
                "{who}: variable \"{name}\" is an array whose size is set by another variable; only fixed sizes are exchanged"
            ));
        }
        let unit = match (&v.unit, spec.units.get(name)) {
            (Some(a), Some(b)) if a != b => {
                return Err(format!(
                    "{who}: variable \"{name}\" is in {a}, but the scene's units give it {b}"
                ))
            }
            (Some(a), _) => a.clone(),
            (None, Some(b)) => b.clone(),
            (None, None) => {
                return Err(format!(
                    "{who}: variable \"{name}\" declares no unit; give it in the partner's units (units = {{ {name} = \"...\" }})"
                ))
            }
        };
        Ok(Port {
            spec: SignalSpec::new(name, &unit, v.len),
            vr: v.value_reference,
        })
    };
    let inputs = spec
        .inputs
        .iter()
        .map(|n| port(n, "input"))
        .collect::<Result<Vec<_>, _>>()?;
    let outputs = spec
        .outputs
        .iter()
        .map(|n| port(n, "output"))
        .collect::<Result<Vec<_>, _>>()?;
    for (name, value) in &spec.parameters {
        let v = find(name, "parameter")?;
        if !matches!(v.causality.as_str(), "parameter") {
            return Err(format!(
                "{who}: \"{name}\" has causality {}; only parameters can be set in parameters",
                v.causality
            ));
        }
        if !matches!(v.variability.as_str(), "fixed" | "tunable") {
            return Err(format!(
                "{who}: parameter \"{name}\" has variability {}; only fixed and tunable parameters can be set",
                v.variability
            ));
        }
        if !real(v) || v.len != 1 {
            return Err(format!(
                "{who}: parameter \"{name}\" is of type {} with {} values; only scalar Real/Float64 parameters can be set",
                v.type_name, v.len
            ));
        }
        if !value.is_finite() {
            return Err(format!(
                "{who}: parameter \"{name}\" must be finite (got {value})"
            ));
        }
    }
    for (name, value) in &spec.start {
        let v = find(name, "start value")?;
        if matches!(v.causality.as_str(), "parameter" | "independent")
            || v.variability == "constant"
        {
            return Err(format!(
                "{who}: \"{name}\" ({} {}) takes no start value here (parameters go in parameters)",
                v.causality, v.variability
            ));
        }
        if v.causality == "output" && v.start.is_none() {
            return Err(format!(
                "{who}: output \"{name}\" is calculated by the FMU and takes no start value"
            ));
        }
        if !real(v) || v.len != 1 || !value.is_finite() {
            return Err(format!(
                "{who}: start value of \"{name}\": only finite values of scalar Real/Float64 variables can be set"
            ));
        }
    }
    if spec.stop_time.partial_cmp(&spec.start_time) != Some(std::cmp::Ordering::Greater) {
        return Err(format!(
            "{who}: the co-simulation must end after it starts (from {} s to {} s)",
            spec.start_time, spec.stop_time
        ));
    }
    Ok((caps, inputs, outputs))
}

impl FmuPartner {
    /// Loads, checks, instantiates and initialises the FMU `spec` asks for.
    pub fn new(spec: &FmuSpec) -> Result<Self, String> {
        install_log_sink();
        let info = inspect(&spec.file)?;
        let (caps, inputs, outputs) = check_spec(&info, spec)?;
        let who = format!("FMU \"{}\"", spec.name);
        let param_vrs: Vec<(u32, f64)> = spec
            .parameters
            .iter()
            .chain(&spec.start)
            .map(|(n, v)| (info.variable(n).expect("checked").value_reference, *v))
            .collect();
        let _current = CurrentInstance::set(&spec.name);
        let load_err = |e: fmi::Error| format!("{who}: {} cannot be loaded: {e}", info.file);
        let (instance, import) = match info.fmi_version {
            FmiVersion::V2 => {
                use fmi::fmi2::instance::Common;
                use fmi::traits::FmiInstance;
                let import: fmi::fmi2::import::Fmi2Import =
                    fmi::import::from_path(&spec.file).map_err(load_err)?;
                let mut inst = import
                    .instantiate_cs(&spec.name, false, spec.logging)
                    .map_err(|e| format!("{who}: fmi2Instantiate failed: {e}"))?;
                let step = |r: Result<fmi::fmi2::Fmi2Res, fmi::fmi2::Fmi2Error>, what: &str| {
                    r.map(|_| ())
                        .map_err(|e| format!("{who}: {what} failed: {e}"))
                };
                for (vr, v) in &param_vrs {
                    step(
                        inst.set_real(&[*vr], &[*v]),
                        "setting a parameter or start value",
                    )?;
                }
                step(
                    FmiInstance::enter_initialization_mode(
                        &mut inst,
                        None,
                        spec.start_time,
                        Some(spec.stop_time),
                    ),
                    "initialisation",
                )?;
                step(
                    FmiInstance::exit_initialization_mode(&mut inst),
                    "leaving initialisation",
                )?;
                (Instance::V2 { inst, saved: None }, Import::V2(import))
            }
            FmiVersion::V3 => {
                use fmi::fmi3::{Fmi3Model, GetSet};
                let import: fmi::fmi3::import::Fmi3Import =
                    match fmi3_archive_for_schema(&spec.file).map_err(|e| format!("{who}: {e}"))? {
                        Some(bytes) => fmi::import::new(std::io::Cursor::new(bytes)),
                        None => fmi::import::from_path(&spec.file),
                    }
                    .map_err(load_err)?;
                let mut inst = import
                    .instantiate_cs(&spec.name, false, spec.logging, false, false, &[])
                    .map_err(|e| format!("{who}: fmi3InstantiateCoSimulation failed: {e}"))?;
                let step = |r: Result<fmi::fmi3::Fmi3Res, fmi::fmi3::Fmi3Error>, what: &str| {
                    r.map(|_| ())
                        .map_err(|e| format!("{who}: {what} failed: {e}"))
                };
                for (vr, v) in &param_vrs {
                    step(
                        inst.set_float64(&[*vr], &[*v]),
                        "setting a parameter or start value",
                    )?;
                }
                step(
                    fmi::fmi3::Common::enter_initialization_mode(
                        &mut inst,
                        None,
                        spec.start_time,
                        Some(spec.stop_time),
                    ),
                    "initialisation",
                )?;
                step(
                    fmi::fmi3::Common::exit_initialization_mode(&mut inst),
                    "leaving initialisation",
                )?;
                (Instance::V3 { inst }, Import::V3(import))
            }
        };
        let mut p = FmuPartner {
            name: spec.name.clone(),
            instance,
            _import: import,
            inputs,
            outputs,
            values: Vec::new(),
            fixed_step: None,
            caps,
            live: true,
        };
        p.read_outputs()?;
        Ok(p)
    }

    /// The co-simulation capabilities.
    pub fn capabilities(&self) -> &CoSimCaps {
        &self.caps
    }

    fn read_outputs(&mut self) -> Result<(), String> {
        let _current = CurrentInstance::set(&self.name);
        let mut values = Vec::with_capacity(self.outputs.len());
        for o in &self.outputs {
            let mut v = vec![0.0; o.spec.len];
            let r = match &mut self.instance {
                Instance::V2 { inst, .. } => {
                    use fmi::fmi2::instance::Common;
                    inst.get_real(&[o.vr], &mut v)
                        .map(|_| ())
                        .map_err(|e| e.to_string())
                }
                Instance::V3 { inst } => {
                    use fmi::fmi3::GetSet;
                    inst.get_float64(&[o.vr], &mut v)
                        .map(|_| ())
                        .map_err(|e| e.to_string())
                }
            };
            r.map_err(|e| format!("reading output \"{}\" failed: {e}", o.spec.name))?;
            values.push(v);
        }
        self.values = values;
        Ok(())
    }
}

impl Drop for FmuPartner {
    fn drop(&mut self) {
        // Terminate a live instance; one that failed is only freed (FMI allows no terminate
        // after an error). Freeing is the instance's own drop.
        if self.live {
            let _current = CurrentInstance::set(&self.name);
            match &mut self.instance {
                Instance::V2 { inst, .. } => {
                    let _ = fmi::traits::FmiInstance::terminate(inst);
                }
                Instance::V3 { inst } => {
                    let _ = fmi::fmi3::Common::terminate(inst);
                }
            }
        }
    }
}

impl Partner for FmuPartner {
    fn name(&self) -> &str {
        &self.name
    }

    fn inputs(&self) -> Vec<SignalSpec> {
        self.inputs.iter().map(|p| p.spec.clone()).collect()
    }

    fn outputs(&self) -> Vec<SignalSpec> {
        self.outputs.iter().map(|p| p.spec.clone()).collect()
    }

    fn set_input(&mut self, index: usize, input: &WindowInput) -> Result<(), String> {
        // Held across the window; the master gives the value at the window's middle
        // (`holds_inputs`).
        let port = &self.inputs[index];
        let v: Vec<f64> = input.value.clone();
        let _current = CurrentInstance::set(&self.name);
        let r = match &mut self.instance {
            Instance::V2 { inst, .. } => {
                use fmi::fmi2::instance::Common;
                inst.set_real(&[port.vr], &v)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            }
            Instance::V3 { inst } => {
                use fmi::fmi3::GetSet;
                inst.set_float64(&[port.vr], &v)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            }
        };
        r.map_err(|e| format!("setting input \"{}\" failed: {e}", port.spec.name))
    }

    fn holds_inputs(&self) -> bool {
        true
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        if !self.caps.can_handle_variable_communication_step_size {
            match self.fixed_step {
                None => self.fixed_step = Some(h),
                Some(h0) if (h - h0).abs() > 1e-9 * h0 => {
                    return Err(format!(
                        "the FMU needs every communication step to be {h0} s (canHandleVariableCommunicationStepSize is false), but this window is {h} s: choose a window that divides the run's end time"
                    ))
                }
                _ => {}
            }
        }
        if let Some(hi) = self.caps.fixed_internal_step_size {
            let n = (h / hi).round();
            if n < 1.0 || (n * hi - h).abs() > 1e-9 * h {
                return Err(format!(
                    "the FMU steps internally by {hi} s (fixedInternalStepSize); the window of {h} s is not a multiple of it"
                ));
            }
        }
        let _current = CurrentInstance::set(&self.name);
        let r = match &mut self.instance {
            Instance::V2 { inst, .. } => {
                use fmi::fmi2::instance::CoSimulation;
                inst.do_step(t, h, true)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            }
            Instance::V3 { inst } => {
                use fmi::fmi3::CoSimulation;
                let (mut event, mut terminate, mut early, mut last) = (false, false, false, t);
                match inst.do_step(
                    t,
                    h,
                    true,
                    &mut event,
                    &mut terminate,
                    &mut early,
                    &mut last,
                ) {
                    Ok(_) if terminate => Err(format!(
                        "the FMU asked to terminate the simulation at t = {last} s"
                    )),
                    Ok(_) if early => Err(format!(
                        "the FMU returned early, at t = {last} s (early return was not allowed)"
                    )),
                    Ok(_) => Ok(()),
                    Err(e) => Err(e.to_string()),
                }
            }
        };
        if let Err(e) = r {
            self.live = false;
            return Err(format!("doStep from t = {t} s over {h} s failed: {e}"));
        }
        self.read_outputs()
    }

    fn output(&self, index: usize) -> Vec<f64> {
        self.values[index].clone()
    }

    fn can_save(&self) -> bool {
        matches!(self.instance, Instance::V2 { .. }) && self.caps.can_get_and_set_fmu_state
    }

    fn save(&mut self) -> Result<(), String> {
        let _current = CurrentInstance::set(&self.name);
        match &mut self.instance {
            Instance::V2 { inst, saved } if self.caps.can_get_and_set_fmu_state => {
                match saved {
                    Some(s) => inst
                        .update_fmu_state(s)
                        .ok()
                        .map(|_| ())
                        .map_err(|e| format!("fmi2GetFMUstate failed: {e}")),
                    None => {
                        *saved = Some(
                            inst.get_fmu_state()
                                .map_err(|e| format!("fmi2GetFMUstate failed: {e}"))?,
                        );
                        Ok(())
                    }
                }
            }
            _ => Err("this FMU cannot save its state (FMI 3 state saving is not available in fmi 0.8, or canGetAndSetFMUstate is false)".into()),
        }
    }

    fn restore(&mut self) -> Result<(), String> {
        let _current = CurrentInstance::set(&self.name);
        let r = match &mut self.instance {
            Instance::V2 {
                inst,
                saved: Some(s),
            } => inst
                .set_fmu_state(s)
                .ok()
                .map(|_| ())
                .map_err(|e| format!("fmi2SetFMUstate failed: {e}")),
            _ => Err("no saved state to restore".into()),
        };
        r?;
        self.read_outputs()
    }
}

// The log sink: FMU messages (through the `log` crate, where `fmi` sends them) to stderr with
// the instance that was being called.

thread_local! {
    static CURRENT: std::cell::RefCell<Vec<String>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Marks an FMU instance as the one being called until dropped.
struct CurrentInstance;

impl CurrentInstance {
    fn set(name: &str) -> Self {
        CURRENT.with(|c| c.borrow_mut().push(name.to_string()));
        CurrentInstance
    }
}

impl Drop for CurrentInstance {
    fn drop(&mut self) {
        CURRENT.with(|c| {
            c.borrow_mut().pop();
        });
    }
}

static LOG: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());

/// The most FMU log lines [`fmu_log`] keeps.
const LOG_KEEP: usize = 1000;

struct Sink;

impl log::Log for Sink {
    fn enabled(&self, m: &log::Metadata) -> bool {
        m.level() <= log::Level::Info
    }

    fn log(&self, r: &log::Record) {
        if !self.enabled(r.metadata()) {
            return;
        }
        let instance = CURRENT.with(|c| c.borrow().last().cloned());
        // Only what an FMU (or `fmi` about an FMU call) says; other crates' chatter is not
        // the run's business.
        let Some(instance) = instance else { return };
        let line = format!(
            "fmu \"{instance}\" [{} {}]: {}",
            r.level().as_str().to_lowercase(),
            r.target(),
            r.args()
        );
        eprintln!("{line}");
        let mut log = LOG.lock().unwrap_or_else(|e| e.into_inner());
        if log.len() >= LOG_KEEP {
            log.remove(0);
        }
        log.push(line);
    }

    fn flush(&self) {}
}

static SINK: Sink = Sink;

fn install_log_sink() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        if log::set_logger(&SINK).is_ok() {
            log::set_max_level(log::LevelFilter::Info);
        }
    });
}

/// The last FMU log lines (at most 1000), oldest first: `fmu "INSTANCE" [LEVEL CATEGORY]:
/// MESSAGE`.
pub fn fmu_log() -> Vec<String> {
    LOG.lock().unwrap_or_else(|e| e.into_inner()).clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fmi3_float_attributes_fmi_schema_refuses_are_taken_out_for_it() {
        let xml = r#"<ModelVariables><Float64 name="p" valueReference="1" unit="Pa" quantity='Pressure' causality="output"/><Float64Type name="P" unit="Pa"/><Int32 name="n" valueReference="2"/></ModelVariables>"#;
        let fixed = fmi3_for_schema(xml);
        assert_eq!(
            fixed,
            r#"<ModelVariables><Float64 name="p" valueReference="1" causality="output"/><Float64Type name="P" unit="Pa"/><Int32 name="n" valueReference="2"/></ModelVariables>"#
        );
        assert!(matches!(
            fmi3_for_schema("<Float64 name=\"q\"/>"),
            std::borrow::Cow::Borrowed(_)
        ));
    }

    #[test]
    fn attributes_and_tags_are_read_from_the_description_text() {
        let xml = r#"<a><Float64Type name="P" unit="Pa"/><Float64 name="p" declaredType="P"/><Float64 name='q' unit="m"/></a>"#;
        assert_eq!(start_tags(xml, "Float64").len(), 2);
        let u = fmi3_units(xml);
        assert_eq!(u.get("p").map(String::as_str), Some("Pa"));
        assert_eq!(u.get("q").map(String::as_str), Some("m"));
        assert_eq!(
            attr(r#"x name="a &amp; b""#, "name").as_deref(),
            Some("a & b")
        );
        let xml2 = r#"<TypeDefinitions><SimpleType name="F"><Real unit="N"/></SimpleType></TypeDefinitions><ModelVariables><ScalarVariable name="f"><Real declaredType="F"/></ScalarVariable><ScalarVariable name="x"><Real unit="m" start="0"/></ScalarVariable><ScalarVariable name="n"><Integer/></ScalarVariable></ModelVariables>"#;
        let u2 = fmi2_units(xml2);
        assert_eq!(u2.get("f").map(String::as_str), Some("N"));
        assert_eq!(u2.get("x").map(String::as_str), Some("m"));
        assert!(!u2.contains_key("n"));
    }
}
