//! The co-simulation master: partners (the DEM, a wave load, FMUs, a CFD case) advance in
//! coupling windows and exchange named signals at the windows' ends.
//!
//! - A [`Partner`] declares its input and output [`SignalSpec`]s (a name, a unit, a length:
//!   scalars and arrays such as a pressure profile sampled at elevations), takes its inputs for
//!   a window, advances across it ([`Partner::do_step`], landing exactly on its end) and gives
//!   its outputs at the end.
//! - A [`Connection`] takes one partner's output to another's input; [`Master::new`] checks
//!   that both exist, that the units are the same and the lengths agree, and that every input
//!   is fed at most once (an input left unconnected keeps its partner's own value).
//! - [`Ordering::Jacobi`]: every partner steps on the inputs known at the window's start (they
//!   could run at once). [`Ordering::GaussSeidel`]: partners step in their order, and a
//!   partner takes the outputs its predecessors have just produced for the window's end.
//! - [`Extrapolation`]: what an input does inside a window, given with its slope the way FMI's
//!   `fmi2SetRealInputDerivatives` gives it. Constant: held at its last value (under
//!   Gauss-Seidel, an output its giver has already produced for the window's end is held at
//!   that new value); first order in the window size. Linear: continued along the line through
//!   its last two values (under Gauss-Seidel, for an output already produced, the line from the
//!   window's start value to the new one); second order. Both remove the lag of using the
//!   previous window's value only up to their order.
//!
//! - [`Iteration`] (optional): each window repeated from saved partner states until the
//!   exchanged values at its end reproduce themselves, with Aitken's dynamic relaxation.
//!
//! `tests/laws/cosim_master.rs` checks the orders on two linear oscillators coupled by a spring and
//! split across two partners, against their exact solution.

use std::fmt;

pub mod dem;
pub mod fmu;
pub mod openfoam;
pub mod registry;

/// The registered partner models (`registry`), in the order their partners step (under
/// Gauss-Seidel a partner takes its predecessors' outputs of the same window): the built-in
/// Goda wave, the fluid, the FMUs; the DEM partner steps after them all.
pub static PARTNERS: &[&dyn registry::PartnerModel] =
    &[&dem::GodaModel, &openfoam::OpenFoamModel, &fmu::FmuModel];

/// Whether `t` is a whole number (at least one) of `step`s, to 1e-9 of `t`: a window that
/// divides a record interval, a checkpoint period or an FMU's fixed internal step that
/// divides the window.
pub fn is_multiple(t: f64, step: f64) -> bool {
    let n = (t / step).round();
    n >= 1.0 && (n * step - t).abs() <= 1e-9 * t
}

/// The registered partner model of `key` (under `[cosim]`).
pub fn partner_model(key: &str) -> Option<&'static dyn registry::PartnerModel> {
    PARTNERS.iter().copied().find(|m| m.key() == key)
}

/// One signal a partner takes or gives: a name, a unit and a length (1: a scalar).
#[derive(Clone, Debug, PartialEq)]
pub struct SignalSpec {
    /// The name, unique among the partner's inputs (or outputs).
    pub name: String,
    /// The unit, as written in the scene ("Pa", "m", "N"; "1" for none).
    pub unit: String,
    /// The number of values.
    pub len: usize,
}

impl SignalSpec {
    /// A signal of `len` values in `unit`.
    pub fn new(name: &str, unit: &str, len: usize) -> Self {
        SignalSpec {
            name: name.into(),
            unit: unit.into(),
            len,
        }
    }
}

/// One armour particle a fluid partner's field acts on (`[cosim.dem] armour`), as the DEM
/// gives it to the partners that make it (`openfoam::armour`).
#[derive(Clone, Debug, PartialEq)]
pub struct ArmourParticle {
    /// Its centre in the DEM's coordinates, z against the DEM's still water level \[m\].
    pub x: [f64; 3],
    /// Its radius \[m\].
    pub radius: f64,
    /// Its share of its block's volume \[m^3\].
    pub volume: f64,
    /// Its block's nominal diameter D_n = V_block^(1/3) \[m\].
    pub nominal_diameter: f64,
}

/// An input for one window: its values at the window's start and their rates of change \[per
/// s\] across it (zero for a held value).
#[derive(Clone, Debug, PartialEq)]
pub struct WindowInput {
    /// The values at the window's start.
    pub value: Vec<f64>,
    /// Their slopes inside the window.
    pub slope: Vec<f64>,
}

impl WindowInput {
    /// The input at `dt` after the window's start.
    pub fn at(&self, dt: f64) -> Vec<f64> {
        self.value
            .iter()
            .zip(&self.slope)
            .map(|(v, s)| v + s * dt)
            .collect()
    }
}

/// Why a co-simulation cannot be set up or stopped.
#[derive(Debug, Clone, PartialEq)]
pub enum CosimError {
    /// A connection or setting that does not fit the partners.
    Setup(String),
    /// A partner failed in a window.
    Partner {
        /// The partner's name.
        partner: String,
        /// The window's start \[s\].
        time: f64,
        /// What went wrong.
        message: String,
    },
}

impl fmt::Display for CosimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CosimError::Setup(m) => write!(f, "co-simulation: {m}"),
            CosimError::Partner {
                partner,
                time,
                message,
            } => write!(
                f,
                "co-simulation partner \"{partner}\" failed in the window from t = {time:.6e} s: {message}"
            ),
        }
    }
}

impl std::error::Error for CosimError {}

/// A co-simulation partner.
pub trait Partner {
    /// The partner's name (unique in a master).
    fn name(&self) -> &str;
    /// The signals it takes.
    fn inputs(&self) -> Vec<SignalSpec>;
    /// The signals it gives.
    fn outputs(&self) -> Vec<SignalSpec>;
    /// Sets input `index` (into [`Partner::inputs`]) for the next window.
    fn set_input(&mut self, index: usize, input: &WindowInput) -> Result<(), String>;
    /// Whether the partner holds each input at one value across a window (an FMU: see
    /// [`fmu`]); the master then gives it the input's value at the window's middle, with a
    /// zero slope.
    fn holds_inputs(&self) -> bool {
        false
    }
    /// Advances from `t` across a window of `h` seconds, landing exactly on `t + h`.
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String>;
    /// Output `index` (into [`Partner::outputs`]) at the end of the last window (or at the
    /// start, before the first).
    fn output(&self, index: usize) -> Vec<f64>;
    /// Output `index`'s exact course in time, where the partner knows it ahead (a prescribed
    /// load's schedule): a taker that can follow it inside the window does, instead of the
    /// master's extrapolation. None by default.
    fn output_schedule(&self, _index: usize) -> Option<crate::loads::Schedule> {
        None
    }
    /// Takes input `index`'s exact course in time for the coming window (after
    /// [`Partner::set_input`]); returns whether it follows it. False by default.
    fn set_input_schedule(
        &mut self,
        _index: usize,
        _schedule: &crate::loads::Schedule,
    ) -> Result<bool, String> {
        Ok(false)
    }
    /// Whether [`Partner::save`] and [`Partner::restore`] work (iterated coupling needs them).
    fn can_save(&self) -> bool {
        false
    }
    /// Keeps the current state (one slot; FMI 2's fmi2GetFMUstate, the engine's snapshot).
    fn save(&mut self) -> Result<(), String> {
        Err("this partner cannot save its state".into())
    }
    /// Goes back to the state last saved.
    fn restore(&mut self) -> Result<(), String> {
        Err("this partner cannot restore a state".into())
    }
}

/// A partner the master steps and its owner keeps reading between windows (the run's DEM
/// partner, whose engine the run records): the master holds this handle, the owner another
/// clone of `Rc`, so neither has to find the partner's type again.
pub struct Shared<P: Partner> {
    partner: std::rc::Rc<std::cell::RefCell<P>>,
    name: String,
}

impl<P: Partner> Shared<P> {
    /// A handle on `partner` for the master.
    pub fn new(partner: &std::rc::Rc<std::cell::RefCell<P>>) -> Self {
        let name = partner.borrow().name().to_string();
        Shared {
            partner: partner.clone(),
            name,
        }
    }
}

impl<P: Partner> Partner for Shared<P> {
    fn name(&self) -> &str {
        &self.name
    }
    fn inputs(&self) -> Vec<SignalSpec> {
        self.partner.borrow().inputs()
    }
    fn outputs(&self) -> Vec<SignalSpec> {
        self.partner.borrow().outputs()
    }
    fn set_input(&mut self, index: usize, input: &WindowInput) -> Result<(), String> {
        self.partner.borrow_mut().set_input(index, input)
    }
    fn holds_inputs(&self) -> bool {
        self.partner.borrow().holds_inputs()
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        self.partner.borrow_mut().do_step(t, h)
    }
    fn output(&self, index: usize) -> Vec<f64> {
        self.partner.borrow().output(index)
    }
    fn output_schedule(&self, index: usize) -> Option<crate::loads::Schedule> {
        self.partner.borrow().output_schedule(index)
    }
    fn set_input_schedule(
        &mut self,
        index: usize,
        schedule: &crate::loads::Schedule,
    ) -> Result<bool, String> {
        self.partner
            .borrow_mut()
            .set_input_schedule(index, schedule)
    }
    fn can_save(&self) -> bool {
        self.partner.borrow().can_save()
    }
    fn save(&mut self) -> Result<(), String> {
        self.partner.borrow_mut().save()
    }
    fn restore(&mut self) -> Result<(), String> {
        self.partner.borrow_mut().restore()
    }
}

/// Iterated (implicit) coupling: each window is repeated from the saved states until the
/// exchanged values at its end agree with the ones the partners were given, within `tol`
/// (relative to the values, at least absolute), with Aitken's dynamic relaxation or a fixed
/// factor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Iteration {
    /// Most repetitions of a window; more is an error.
    pub max: usize,
    /// Tolerance on the change of the exchanged values, relative to their size (and absolute
    /// below 1).
    pub tol: f64,
    /// Aitken's dynamic relaxation (else the fixed factor `omega`).
    pub aitken: bool,
    /// The first (Aitken) or every (fixed) relaxation factor, in (0, 1].
    pub omega: f64,
}

/// One partner's output feeding another's input, by partner and signal names.
#[derive(Clone, Debug, PartialEq)]
pub struct Connection {
    /// The giving partner.
    pub from: String,
    /// Its output signal.
    pub output: String,
    /// The taking partner.
    pub to: String,
    /// Its input signal.
    pub input: String,
}

impl Connection {
    /// `from.output -> to.input`.
    pub fn new(from: &str, output: &str, to: &str, input: &str) -> Self {
        Connection {
            from: from.into(),
            output: output.into(),
            to: to.into(),
            input: input.into(),
        }
    }
}

/// The order partners step in within a window.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ordering {
    /// All on the inputs known at the window's start.
    Jacobi,
    /// One after the other, each on its predecessors' new outputs.
    GaussSeidel,
}

/// What an input does inside a window where its new value is not yet known.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Extrapolation {
    /// Held at its last value.
    Constant,
    /// Continued along the line through its last two values.
    Linear,
}

/// A connection resolved to indices.
#[derive(Clone, Copy, Debug)]
struct Link {
    from: usize,
    output: usize,
    to: usize,
    input: usize,
}

/// The master: partners, their connections, the window and the orderings.
pub struct Master<'a> {
    partners: Vec<Box<dyn Partner + 'a>>,
    links: Vec<Link>,
    /// The coupling window \[s\].
    pub window: f64,
    /// The stepping order.
    pub ordering: Ordering,
    /// The inputs' behaviour inside a window.
    pub extrapolation: Extrapolation,
    /// Iterated coupling, if set (see [`Master::iterate`]).
    iteration: Option<Iteration>,
    /// Repetitions of windows in all (iterated coupling).
    iterations: u64,
    /// Each link's value at the last two window ends (newest last).
    history: Vec<Vec<Vec<f64>>>,
    time: f64,
    windows: u64,
    /// Wall time spent in each partner's do_step \[s\].
    partner_seconds: Vec<f64>,
    /// Wall time of the master's own work (exchange, extrapolation) \[s\].
    master_seconds: f64,
    /// The end of the window being taken \[s\].
    window_end: f64,
}

impl<'a> Master<'a> {
    /// A master over `partners` joined by `connections`, checked: names exist, units are the
    /// same and lengths agree, each input is fed at most once, the window is positive.
    pub fn new(
        partners: Vec<Box<dyn Partner + 'a>>,
        connections: &[Connection],
        window: f64,
        ordering: Ordering,
        extrapolation: Extrapolation,
    ) -> Result<Self, CosimError> {
        let setup = |m: String| Err(CosimError::Setup(m));
        if !(window.is_finite() && window > 0.0) {
            return setup(format!(
                "the coupling window must be a positive time in seconds, got {window}"
            ));
        }
        let names: Vec<String> = partners.iter().map(|p| p.name().to_string()).collect();
        for (k, n) in names.iter().enumerate() {
            if names[..k].contains(n) {
                return setup(format!("two partners are named \"{n}\""));
            }
        }
        let find = |n: &str| {
            names.iter().position(|m| m == n).ok_or_else(|| {
                CosimError::Setup(format!(
                    "no partner is named \"{n}\"; the partners are {}",
                    names
                        .iter()
                        .map(|m| format!("\"{m}\""))
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })
        };
        let signal = |list: &[SignalSpec], partner: &str, what: &str, n: &str| {
            list.iter().position(|s| s.name == n).ok_or_else(|| {
                CosimError::Setup(format!(
                    "partner \"{partner}\" has no {what} \"{n}\"; its {what}s are {}",
                    if list.is_empty() {
                        "none".to_string()
                    } else {
                        list.iter()
                            .map(|s| format!("\"{}\" [{}]", s.name, s.unit))
                            .collect::<Vec<_>>()
                            .join(", ")
                    }
                ))
            })
        };
        let mut links = Vec::new();
        for c in connections {
            let from = find(&c.from)?;
            let to = find(&c.to)?;
            let outs = partners[from].outputs();
            let ins = partners[to].inputs();
            let output = signal(&outs, &c.from, "output", &c.output)?;
            let input = signal(&ins, &c.to, "input", &c.input)?;
            let (o, i) = (&outs[output], &ins[input]);
            let what = format!("{}.{} -> {}.{}", c.from, c.output, c.to, c.input);
            if o.unit != i.unit {
                return setup(format!(
                    "{what}: the output is in {} but the input wants {}",
                    o.unit, i.unit
                ));
            }
            if o.len != i.len {
                return setup(format!(
                    "{what}: the output has {} value(s) but the input takes {}",
                    o.len, i.len
                ));
            }
            if links.iter().any(|l: &Link| l.to == to && l.input == input) {
                return setup(format!("{}.{} is fed twice", c.to, c.input));
            }
            links.push(Link {
                from,
                output,
                to,
                input,
            });
        }
        let n = partners.len();
        let history = links
            .iter()
            .map(|l| vec![partners[l.from].output(l.output)])
            .collect();
        Ok(Master {
            partners,
            links,
            window,
            ordering,
            extrapolation,
            iteration: None,
            iterations: 0,
            history,
            time: 0.0,
            windows: 0,
            partner_seconds: vec![0.0; n],
            master_seconds: 0.0,
            window_end: 0.0,
        })
    }

    /// Iterates every window (implicit coupling); every partner must save and restore its
    /// state. The extrapolation gives the first guess; the inputs then follow the line from
    /// the window's start value to the latest guess of its end value (the ordering no longer
    /// matters once converged).
    pub fn iterate(&mut self, it: Iteration) -> Result<(), CosimError> {
        if !(it.max >= 1 && it.tol > 0.0 && it.omega > 0.0 && it.omega <= 1.0) {
            return Err(CosimError::Setup(format!(
                "iterated coupling needs at least 1 iteration, a positive tolerance and a relaxation factor in (0, 1], got {it:?}"
            )));
        }
        if let Some(p) = self.partners.iter().find(|p| !p.can_save()) {
            return Err(CosimError::Setup(format!(
                "partner \"{}\" cannot save and restore its state; iterated coupling repeats windows and needs it",
                p.name()
            )));
        }
        self.iteration = Some(it);
        Ok(())
    }

    /// Window repetitions in all, first passes included (iterated coupling).
    pub fn iterations(&self) -> u64 {
        self.iterations
    }

    /// The time the partners stand at \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Starts the partners' clock at `t` (a restart's time), on the window grid's `t / window`-th
    /// window end.
    pub fn start_at(&mut self, t: f64) {
        self.time = t;
        self.window_end = t;
    }

    /// Windows taken.
    pub fn windows(&self) -> u64 {
        self.windows
    }

    /// The partners, in order.
    pub fn partners(&self) -> &[Box<dyn Partner + 'a>] {
        &self.partners
    }

    /// Partner `index`, to change between windows.
    pub fn partner_mut(&mut self, index: usize) -> &mut dyn Partner {
        &mut *self.partners[index]
    }

    /// The connections by name, each with its output's signal (unit and length), in the
    /// order [`Master::exchanged`] gives their values.
    pub fn links(&self) -> Vec<(Connection, SignalSpec)> {
        self.links
            .iter()
            .map(|l| {
                let (a, b) = (&self.partners[l.from], &self.partners[l.to]);
                let out = a.outputs()[l.output].clone();
                (
                    Connection::new(a.name(), &out.name, b.name(), &b.inputs()[l.input].name),
                    out,
                )
            })
            .collect()
    }

    /// Each connection's value at the last window's end (at the start, before the first).
    pub fn exchanged(&self) -> Vec<Vec<f64>> {
        self.history
            .iter()
            .map(|h| {
                h.last()
                    .expect("a link's history starts with its initial value")
                    .clone()
            })
            .collect()
    }

    /// Wall time per partner (in do_step) and of the master itself \[s\].
    pub fn cost(&self) -> (Vec<f64>, f64) {
        (self.partner_seconds.clone(), self.master_seconds)
    }

    /// The input a link gives for the window from `self.time` of length `h`: extrapolated from
    /// its history, or (Gauss-Seidel, the giver already stepped) interpolated toward `end`.
    fn window_input(&self, k: usize, h: f64, end: Option<&[f64]>) -> WindowInput {
        let hist = &self.history[k];
        let last = hist
            .last()
            .expect("a link's history starts with its initial value");
        let slope = match (end, self.extrapolation, hist.len()) {
            // Gauss-Seidel, constant: the giver's new value, held.
            (Some(e), Extrapolation::Constant, _) => {
                return WindowInput {
                    value: e.to_vec(),
                    slope: vec![0.0; e.len()],
                }
            }
            // Gauss-Seidel, linear: the line from its value at the window's start to the new.
            (Some(e), Extrapolation::Linear, _) => {
                e.iter().zip(last).map(|(e, l)| (e - l) / h).collect()
            }
            (None, Extrapolation::Linear, n) if n >= 2 => {
                let prev = &hist[n - 2];
                last.iter()
                    .zip(prev)
                    .map(|(l, p)| (l - p) / self.window)
                    .collect()
            }
            _ => vec![0.0; last.len()],
        };
        WindowInput {
            value: last.clone(),
            slope,
        }
    }

    /// One iterated window: guesses of each link's end value, refined until they reproduce
    /// themselves.
    fn step_window_iterated(&mut self, h: f64, it: Iteration) -> Result<(), CosimError> {
        let t = self.time;
        let fail = |p: &dyn Partner, message: String| CosimError::Partner {
            partner: p.name().to_string(),
            time: t,
            message,
        };
        for p in self.partners.iter_mut() {
            p.save().map_err(|m| fail(&**p, m))?;
        }
        // First guesses: the extrapolated values at the window's end.
        let mut guess: Vec<Vec<f64>> = (0..self.links.len())
            .map(|k| self.window_input(k, h, None).at(h))
            .collect();
        let flat = |v: &[Vec<f64>]| v.iter().flatten().copied().collect::<Vec<f64>>();
        let mut omega = it.omega;
        let mut last_r: Option<Vec<f64>> = None;
        for pass in 0..it.max {
            if pass > 0 {
                for p in self.partners.iter_mut() {
                    p.restore().map_err(|m| fail(&**p, m))?;
                }
            }
            for p in 0..self.partners.len() {
                let t0 = std::time::Instant::now();
                let inputs = guess
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| self.links[*k].to == p)
                    .map(|(k, g)| {
                        let last = self.history[k].last().expect("initial value");
                        let input = WindowInput {
                            value: last.clone(),
                            slope: g.iter().zip(last).map(|(g, l)| (g - l) / h).collect(),
                        };
                        (self.links[k].input, input)
                    })
                    .collect();
                self.master_seconds += t0.elapsed().as_secs_f64();
                self.step_partner(p, t, h, inputs)?;
            }
            self.iterations += 1;
            let t0 = std::time::Instant::now();
            let new: Vec<Vec<f64>> = self
                .links
                .iter()
                .map(|l| self.partners[l.from].output(l.output))
                .collect();
            let (g, n) = (flat(&guess), flat(&new));
            let r: Vec<f64> = n.iter().zip(&g).map(|(n, g)| n - g).collect();
            let size = n.iter().map(|v| v * v).sum::<f64>().sqrt().max(1.0);
            let change = r.iter().map(|v| v * v).sum::<f64>().sqrt();
            if change <= it.tol * size {
                self.master_seconds += t0.elapsed().as_secs_f64();
                return self.finish_window();
            }
            // Aitken: omega_k = -omega_{k-1} r_{k-1}.(r_k - r_{k-1}) / |r_k - r_{k-1}|^2.
            if let (true, Some(prev)) = (it.aitken, &last_r) {
                let d: Vec<f64> = r.iter().zip(prev).map(|(a, b)| a - b).collect();
                let dd: f64 = d.iter().map(|v| v * v).sum();
                if dd > 0.0 {
                    let pd: f64 = prev.iter().zip(&d).map(|(a, b)| a * b).sum();
                    omega = -omega * pd / dd;
                }
            }
            let mut at = 0;
            for gk in guess.iter_mut() {
                for v in gk.iter_mut() {
                    *v += omega * r[at];
                    at += 1;
                }
            }
            last_r = Some(r);
            self.master_seconds += t0.elapsed().as_secs_f64();
        }
        Err(CosimError::Partner {
            partner: "(all)".into(),
            time: t,
            message: format!(
                "the iterated coupling did not converge in {} passes to a tolerance of {:e}",
                it.max, it.tol
            ),
        })
    }

    /// Gives partner `p` its `inputs` (by input index) and steps it across the window from `t`
    /// of `h` seconds, booking the master's and the partner's wall time.
    fn step_partner(
        &mut self,
        p: usize,
        t: f64,
        h: f64,
        inputs: Vec<(usize, WindowInput)>,
    ) -> Result<(), CosimError> {
        let fail = |name: &str, message: String| CosimError::Partner {
            partner: name.to_string(),
            time: t,
            message,
        };
        // Exact courses in time, where a giver knows them ahead.
        let schedules: Vec<(usize, crate::loads::Schedule)> = self
            .links
            .iter()
            .filter(|l| l.to == p)
            .filter_map(|l| {
                self.partners[l.from]
                    .output_schedule(l.output)
                    .map(|s| (l.input, s))
            })
            .collect();
        let partner = &mut self.partners[p];
        let t0 = std::time::Instant::now();
        let held = partner.holds_inputs();
        for (i, input) in &inputs {
            let r = if held {
                partner.set_input(
                    *i,
                    &WindowInput {
                        value: input.at(0.5 * h),
                        slope: vec![0.0; input.slope.len()],
                    },
                )
            } else {
                partner.set_input(*i, input)
            };
            r.map_err(|m| fail(partner.name(), m))?;
        }
        for (i, s) in &schedules {
            partner
                .set_input_schedule(*i, s)
                .map_err(|m| fail(partner.name(), m))?;
        }
        // Setting inputs is the partner's work (an FMU's fmi2SetReal), booked with its step.
        self.partner_seconds[p] += t0.elapsed().as_secs_f64();
        let t0 = std::time::Instant::now();
        partner.do_step(t, h).map_err(|m| fail(partner.name(), m))?;
        self.partner_seconds[p] += t0.elapsed().as_secs_f64();
        Ok(())
    }

    /// Records the links' values at a window's end and moves the master's time on.
    fn finish_window(&mut self) -> Result<(), CosimError> {
        for (k, l) in self.links.iter().enumerate() {
            let v = self.partners[l.from].output(l.output);
            let hist = &mut self.history[k];
            hist.push(v);
            if hist.len() > 2 {
                hist.remove(0);
            }
        }
        // The window's end as run_to chose it (exact), not time + h.
        self.time = self.window_end;
        self.windows += 1;
        Ok(())
    }

    /// Takes one window of `h` seconds (the last may be shorter).
    fn step_window(&mut self, h: f64) -> Result<(), CosimError> {
        if let Some(it) = self.iteration {
            return self.step_window_iterated(h, it);
        }
        let t = self.time;
        let mut stepped = vec![false; self.partners.len()];
        for p in 0..self.partners.len() {
            let t0 = std::time::Instant::now();
            let inputs = (0..self.links.len())
                .filter(|&k| self.links[k].to == p)
                .map(|k| {
                    let l = self.links[k];
                    let end = (self.ordering == Ordering::GaussSeidel && stepped[l.from])
                        .then(|| self.partners[l.from].output(l.output));
                    (l.input, self.window_input(k, h, end.as_deref()))
                })
                .collect();
            self.master_seconds += t0.elapsed().as_secs_f64();
            self.step_partner(p, t, h, inputs)?;
            stepped[p] = true;
        }
        let t0 = std::time::Instant::now();
        self.finish_window()?;
        self.master_seconds += t0.elapsed().as_secs_f64();
        Ok(())
    }

    /// Advances every partner to `t_end` in windows of [`Master::window`] (the last one
    /// shortened to land on `t_end`).
    pub fn run_to(&mut self, t_end: f64) -> Result<(), CosimError> {
        while !crate::engine::reached(self.time, t_end) {
            let mut end = (self.time + self.window).min(t_end);
            // Window ends on the grid k * window are computed, not summed: 20,000 windows of
            // 1 ms summed drift by 1.5e-12 s, which an FMU with a fixed step refuses.
            let k = (end / self.window).round();
            if (end - k * self.window).abs() < 1e-9 * self.window {
                end = k * self.window;
            }
            // A sliver left by rounding joins the window before it.
            if t_end - end < 1e-9 * self.window {
                end = t_end;
            }
            self.window_end = end;
            self.step_window(end - self.time)?;
        }
        Ok(())
    }
}
