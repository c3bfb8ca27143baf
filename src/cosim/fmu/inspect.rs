//! What an FMU archive says about itself: its model description read (without loading the
//! binary) into an [`FmuInfo`].

use super::xml::{attr, fmi2_units, fmi3_for_schema, fmi3_units, start_tags};
use std::io::Read;
use std::path::Path;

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
