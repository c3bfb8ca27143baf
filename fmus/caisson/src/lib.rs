//! `caisson`: an FMI 2.0 co-simulation FMU (the FMI 2 C interface written here by hand: the
//! `fmi-export` crate makes FMI 3 only). A caisson on an elastic-plastic foundation takes the
//! horizontal force from the DEM and gives back its displacement ([`model`] has the equation).
//!
//! Variables (value references): parameters `mass` (0, kg), `stiffness` (1, N/m),
//! `yield_force` (2, N), `damping` (3, N.s/m), `internal_step` (4, s); input `force` (5, N);
//! outputs `displacement` (6, m), `velocity` (7, m/s), `foundation_force` (8, N), `slip`
//! (9, m). Capabilities: input derivatives (`canInterpolateInputs`), state save and restore
//! (`canGetAndSetFMUstate`, not serialisation), and a fixed communication step
//! (`canHandleVariableCommunicationStepSize = false`): every step must have the first step's
//! size. `modelDescription.xml` beside this crate declares the same.
//!
//! # Safety
//! Every `unsafe` function here is an FMI 2 C entry point: its contract is the standard's
//! (a component pointer that fmi2Instantiate returned and that was not freed, arrays of the
//! lengths given). The functions check for null pointers and return fmi2Error instead.

// The contract is the FMI standard's, stated once above.
#![allow(clippy::missing_safety_doc)]

pub mod model;

use model::{Params, State};
use std::ffi::{c_char, c_int, c_uint, c_void, CStr};

/// The GUID in `modelDescription.xml`.
pub const GUID: &str = "{5f6c1c2e-6a4b-4f0e-9d1a-b7a1c0ffee02}";

type Status = c_int;
const OK: Status = 0;
const WARNING: Status = 1;
const DISCARD: Status = 2;
const ERROR: Status = 3;

type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, ...);

/// fmi2CallbackFunctions.
#[repr(C)]
pub struct Callbacks {
    logger: Option<Logger>,
    allocate: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    environment: *mut c_void,
}

/// The stages of an instance's life (FMI 2's state machine, the parts a slave has).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    Instantiated,
    Initialisation,
    Stepping,
    Terminated,
    Failed,
}

/// One instance.
struct Caisson {
    name: std::ffi::CString,
    logger: Option<Logger>,
    environment: *mut c_void,
    logging: bool,
    mode: Mode,
    params: Params,
    state: State,
    time: f64,
    /// The input force as last set, the time it was set and its slope.
    force: f64,
    force_time: f64,
    slope: f64,
    /// The first communication step (every later one must equal it).
    step: Option<f64>,
}

impl Caisson {
    fn log(&self, status: Status, category: &str, message: &str) {
        if let Some(logger) = self.logger {
            if status < WARNING && !self.logging {
                return;
            }
            let cat = std::ffi::CString::new(category).unwrap_or_default();
            let msg = std::ffi::CString::new(message.replace('\0', " ")).unwrap_or_default();
            // The message goes through "%s": it may contain '%'.
            unsafe {
                logger(
                    self.environment,
                    self.name.as_ptr(),
                    status,
                    cat.as_ptr(),
                    c"%s".as_ptr(),
                    msg.as_ptr(),
                )
            };
        }
    }

    fn fail(&mut self, message: &str) -> Status {
        self.log(ERROR, "logStatusError", message);
        ERROR
    }

    fn get(&self, vr: c_uint) -> Option<f64> {
        let p = &self.params;
        let s = &self.state;
        Some(match vr {
            0 => p.mass,
            1 => p.stiffness,
            2 => p.yield_force,
            3 => p.damping,
            4 => p.internal_step,
            5 => self.force,
            6 => s.x,
            7 => s.v,
            8 => s.foundation_force(p),
            9 => s.slip,
            _ => return None,
        })
    }

    fn set(&mut self, vr: c_uint, v: f64) -> Result<(), String> {
        let parameter = vr <= 4;
        if parameter && !matches!(self.mode, Mode::Instantiated | Mode::Initialisation) {
            return Err(format!(
                "value reference {vr} is a fixed parameter: it can be set only before initialisation ends"
            ));
        }
        match vr {
            0 => self.params.mass = v,
            1 => self.params.stiffness = v,
            2 => self.params.yield_force = v,
            3 => self.params.damping = v,
            4 => self.params.internal_step = v,
            5 => {
                if !v.is_finite() {
                    return Err(format!("force must be finite (got {v})"));
                }
                self.force = v;
                self.force_time = self.time;
                self.slope = 0.0;
            }
            6..=9 => {
                return Err(format!(
                    "value reference {vr} is an output and cannot be set"
                ))
            }
            _ => return Err(format!("no variable has value reference {vr}")),
        }
        Ok(())
    }
}

/// The instance behind a component pointer.
unsafe fn instance<'a>(c: *mut c_void) -> Option<&'a mut Caisson> {
    (c as *mut Caisson).as_mut()
}

fn slice<'a, T>(p: *const T, n: usize) -> &'a [T] {
    if n == 0 || p.is_null() {
        &[]
    } else {
        unsafe { std::slice::from_raw_parts(p, n) }
    }
}

fn slice_mut<'a, T>(p: *mut T, n: usize) -> &'a mut [T] {
    if n == 0 || p.is_null() {
        &mut []
    } else {
        unsafe { std::slice::from_raw_parts_mut(p, n) }
    }
}

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: *mut c_void,
    on: c_int,
    _n: usize,
    _categories: *const *const c_char,
) -> Status {
    match instance(c) {
        Some(m) => {
            m.logging = on != 0;
            OK
        }
        None => ERROR,
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    _resources: *const c_char,
    functions: *const Callbacks,
    _visible: c_int,
    logging_on: c_int,
) -> *mut c_void {
    let name = if name.is_null() {
        std::ffi::CString::new("caisson").unwrap()
    } else {
        CStr::from_ptr(name).to_owned()
    };
    let (logger, environment) = match functions.as_ref() {
        Some(f) => (f.logger, f.environment),
        None => (None, std::ptr::null_mut()),
    };
    let m = Caisson {
        name,
        logger,
        environment,
        logging: logging_on != 0,
        mode: Mode::Instantiated,
        params: Params::default(),
        state: State::default(),
        time: 0.0,
        force: 0.0,
        force_time: 0.0,
        slope: 0.0,
        step: None,
    };
    // fmi2CoSimulation is 1.
    if fmu_type != 1 {
        m.log(
            ERROR,
            "logStatusError",
            "caisson is a co-simulation FMU only (fmuType must be fmi2CoSimulation)",
        );
        return std::ptr::null_mut();
    }
    let given = if guid.is_null() {
        ""
    } else {
        CStr::from_ptr(guid).to_str().unwrap_or("")
    };
    if given != GUID {
        m.log(
            ERROR,
            "logStatusError",
            &format!("GUID {given} is not this FMU's {GUID}"),
        );
        return std::ptr::null_mut();
    }
    Box::into_raw(Box::new(m)) as *mut c_void
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    if !c.is_null() {
        drop(Box::from_raw(c as *mut Caisson));
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: *mut c_void,
    _tolerance_defined: c_int,
    _tolerance: f64,
    start: f64,
    _stop_defined: c_int,
    _stop: f64,
) -> Status {
    let Some(m) = instance(c) else { return ERROR };
    m.time = start;
    m.force_time = start;
    OK
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> Status {
    let Some(m) = instance(c) else { return ERROR };
    m.mode = Mode::Initialisation;
    OK
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> Status {
    let Some(m) = instance(c) else { return ERROR };
    if let Err(e) = m.params.check() {
        m.mode = Mode::Failed;
        return m.fail(&e);
    }
    m.mode = Mode::Stepping;
    OK
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: *mut c_void) -> Status {
    let Some(m) = instance(c) else { return ERROR };
    m.mode = Mode::Terminated;
    OK
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: *mut c_void) -> Status {
    let Some(m) = instance(c) else { return ERROR };
    m.mode = Mode::Instantiated;
    m.params = Params::default();
    m.state = State::default();
    m.time = 0.0;
    m.force = 0.0;
    m.force_time = 0.0;
    m.slope = 0.0;
    m.step = None;
    OK
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    out: *mut f64,
) -> Status {
    let Some(m) = instance(c) else { return ERROR };
    let (vr, out) = (slice(vr, n), slice_mut(out, n));
    for (r, o) in vr.iter().zip(out) {
        match m.get(*r) {
            Some(v) => *o = v,
            None => return m.fail(&format!("no variable has value reference {r}")),
        }
    }
    OK
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    v: *const f64,
) -> Status {
    let Some(m) = instance(c) else { return ERROR };
    for (r, x) in slice(vr, n).iter().zip(slice(v, n)) {
        if let Err(e) = m.set(*r, *x) {
            return m.fail(&e);
        }
    }
    OK
}

/// No integer, boolean or string variables: asking for one is an error.
unsafe fn no_such(c: *mut c_void, n: usize, kind: &str) -> Status {
    let Some(m) = instance(c) else { return ERROR };
    if n == 0 {
        return OK;
    }
    m.fail(&format!("caisson has no {kind} variables"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: *mut c_void,
    _vr: *const c_uint,
    n: usize,
    _v: *mut c_int,
) -> Status {
    no_such(c, n, "integer")
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: *mut c_void,
    _vr: *const c_uint,
    n: usize,
    _v: *const c_int,
) -> Status {
    no_such(c, n, "integer")
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: *mut c_void,
    _vr: *const c_uint,
    n: usize,
    _v: *mut c_int,
) -> Status {
    no_such(c, n, "boolean")
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: *mut c_void,
    _vr: *const c_uint,
    n: usize,
    _v: *const c_int,
) -> Status {
    no_such(c, n, "boolean")
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: *mut c_void,
    _vr: *const c_uint,
    n: usize,
    _v: *mut *const c_char,
) -> Status {
    no_such(c, n, "string")
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: *mut c_void,
    _vr: *const c_uint,
    n: usize,
    _v: *const *const c_char,
) -> Status {
    no_such(c, n, "string")
}

/// A saved state: the parts of an instance that change while stepping.
#[derive(Clone, Copy)]
struct Saved {
    state: State,
    time: f64,
    force: f64,
    force_time: f64,
    slope: f64,
    step: Option<f64>,
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: *mut c_void, out: *mut *mut c_void) -> Status {
    let Some(m) = instance(c) else { return ERROR };
    if out.is_null() {
        return m.fail("fmi2GetFMUstate: no place for the state");
    }
    let s = Saved {
        state: m.state,
        time: m.time,
        force: m.force,
        force_time: m.force_time,
        slope: m.slope,
        step: m.step,
    };
    // A state given back is overwritten in place (FMI 2 allows reusing it).
    if let Some(old) = ((*out) as *mut Saved).as_mut() {
        *old = s;
    } else {
        *out = Box::into_raw(Box::new(s)) as *mut c_void;
    }
    OK
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: *mut c_void, s: *mut c_void) -> Status {
    let Some(m) = instance(c) else { return ERROR };
    let Some(s) = (s as *const Saved).as_ref() else {
        return m.fail("fmi2SetFMUstate: no state given");
    };
    m.state = s.state;
    m.time = s.time;
    m.force = s.force;
    m.force_time = s.force_time;
    m.slope = s.slope;
    m.step = s.step;
    OK
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(_c: *mut c_void, s: *mut *mut c_void) -> Status {
    if !s.is_null() && !(*s).is_null() {
        drop(Box::from_raw(*s as *mut Saved));
        *s = std::ptr::null_mut();
    }
    OK
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: *mut c_void,
    _s: *mut c_void,
    _n: *mut usize,
) -> Status {
    let Some(m) = instance(c) else { return ERROR };
    m.fail("caisson cannot serialise its state (canSerializeFMUstate is false)")
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: *mut c_void,
    _s: *mut c_void,
    _b: *mut c_char,
    _n: usize,
) -> Status {
    fmi2SerializedFMUstateSize(c, std::ptr::null_mut(), std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: *mut c_void,
    _b: *const c_char,
    _n: usize,
    _s: *mut *mut c_void,
) -> Status {
    fmi2SerializedFMUstateSize(c, std::ptr::null_mut(), std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: *mut c_void,
    _u: *const c_uint,
    _nu: usize,
    _z: *const c_uint,
    _nz: usize,
    _dv: *const f64,
    _dz: *mut f64,
) -> Status {
    let Some(m) = instance(c) else { return ERROR };
    m.fail("caisson gives no directional derivatives (providesDirectionalDerivative is false)")
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    order: *const c_int,
    v: *const f64,
) -> Status {
    let Some(m) = instance(c) else { return ERROR };
    for ((r, o), d) in slice(vr, n).iter().zip(slice(order, n)).zip(slice(v, n)) {
        if *r != 5 {
            return m.fail(&format!("value reference {r} is not an input"));
        }
        if *o != 1 {
            return m.fail(&format!(
                "only first input derivatives are taken (order {o} given)"
            ));
        }
        if !d.is_finite() {
            return m.fail(&format!("the force's derivative must be finite (got {d})"));
        }
        m.slope = *d;
    }
    OK
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: *mut c_void,
    _vr: *const c_uint,
    _n: usize,
    _order: *const c_int,
    _v: *mut f64,
) -> Status {
    let Some(m) = instance(c) else { return ERROR };
    m.fail("caisson gives no output derivatives (maxOutputDerivativeOrder is 0)")
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: *mut c_void,
    t: f64,
    h: f64,
    _no_set_prior: c_int,
) -> Status {
    let Some(m) = instance(c) else { return ERROR };
    if m.mode != Mode::Stepping {
        return m.fail(&format!("fmi2DoStep called in the {:?} state", m.mode));
    }
    if !(h.is_finite() && h > 0.0) {
        return m.fail(&format!(
            "the communication step must be positive (got {h})"
        ));
    }
    if (t - m.time).abs() > 1e-9 * t.abs().max(1.0) {
        return m.fail(&format!(
            "the step starts at t = {t} but the FMU stands at t = {}",
            m.time
        ));
    }
    match m.step {
        None => m.step = Some(h),
        Some(h0) if (h - h0).abs() > 1e-9 * h0 => {
            return m.fail(&format!(
                "the communication step must stay {h0} s (canHandleVariableCommunicationStepSize is false; got {h})"
            ))
        }
        _ => {}
    }
    let f0 = m.force + m.slope * (t - m.force_time);
    let p = m.params;
    m.state.advance(&p, h, f0, m.slope);
    m.time = t + h;
    if !(m.state.x.is_finite() && m.state.v.is_finite()) {
        m.mode = Mode::Failed;
        return m.fail("the caisson's motion is no longer finite");
    }
    OK
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: *mut c_void) -> Status {
    let Some(m) = instance(c) else { return ERROR };
    m.fail("caisson steps synchronously: there is no step to cancel")
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(_c: *mut c_void, _k: c_int, _v: *mut c_int) -> Status {
    DISCARD
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: *mut c_void, k: c_int, v: *mut f64) -> Status {
    let Some(m) = instance(c) else { return ERROR };
    // fmi2LastSuccessfulTime is 2.
    if k == 2 && !v.is_null() {
        *v = m.time;
        return OK;
    }
    DISCARD
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    _c: *mut c_void,
    _k: c_int,
    _v: *mut c_int,
) -> Status {
    DISCARD
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    _c: *mut c_void,
    _k: c_int,
    _v: *mut c_int,
) -> Status {
    DISCARD
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    _c: *mut c_void,
    _k: c_int,
    _v: *mut *const c_char,
) -> Status {
    DISCARD
}
