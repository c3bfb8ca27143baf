//! An FMU as a co-simulation partner: the scene's spec checked against the description,
//! instantiation, parameters and start values, initialisation, windows, state save and
//! restore.

use super::inspect::{inspect, CoSimCaps, FmiVersion, FmuInfo, Variable};
use super::log_sink::{install_log_sink, CurrentInstance};
use super::xml::fmi3_archive_for_schema;
use crate::cosim::{Partner, SignalSpec, WindowInput};
use fmi::traits::FmiStatus;
use std::collections::BTreeMap;
use std::path::PathBuf;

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
