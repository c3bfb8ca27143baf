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
//!
//! The files: `inspect.rs` (the description as the archive gives it), `xml.rs` (the attributes
//! `fmi` does not read, and the FMI 3 description rewritten for its schema), `partner.rs` (the
//! FMU as a partner of the master), `log_sink.rs` (the FMU log sink).

mod inspect;
mod log_sink;
mod partner;
pub mod table;
mod xml;

pub use inspect::{inspect, CoSimCaps, DefaultExperiment, FmiVersion, FmuInfo, Variable};
pub use log_sink::fmu_log;
pub use partner::{FmuPartner, FmuSpec};
pub use table::{FmuModel, FmuTable};
