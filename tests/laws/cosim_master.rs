//! The co-simulation master checked on a system with a known solution: two unit masses on
//! springs k, joined by a spring k_c, split across two partners (each integrates its own mass
//! with RK4 at a fine internal step and takes the other's position as its input). Started from
//! x1 = 1, x2 = 0 at rest: x1 = (cos w1 t + cos w2 t) / 2, x2 = (cos w1 t - cos w2 t) / 2 with
//! w1 = sqrt(k), w2 = sqrt(k + 2 k_c). As the window halves, the error at t = 2 s falls like
//! H^1 with inputs held constant and like H^2 with linear extrapolation, under both orderings.
//! Also every setup error the master names.

use breakwater::cosim::{
    Connection, CosimError, Extrapolation, Iteration, Master, Ordering, Partner, SignalSpec,
    WindowInput,
};

const K: f64 = 4.0;
const KC: f64 = 1.0;

/// One mass: m x'' = -k x - k_c (x - x_other(t)).
struct Oscillator {
    name: String,
    x: f64,
    v: f64,
    other: WindowInput,
    saved: Option<(f64, f64)>,
}

impl Oscillator {
    fn new(name: &str, x: f64, other: f64) -> Self {
        Oscillator {
            name: name.into(),
            x,
            v: 0.0,
            other: WindowInput {
                value: vec![other],
                slope: vec![0.0],
            },
            saved: None,
        }
    }
}

impl Partner for Oscillator {
    fn name(&self) -> &str {
        &self.name
    }
    fn inputs(&self) -> Vec<SignalSpec> {
        vec![SignalSpec::new("x_other", "m", 1)]
    }
    fn outputs(&self) -> Vec<SignalSpec> {
        vec![SignalSpec::new("x", "m", 1)]
    }
    fn set_input(&mut self, index: usize, input: &WindowInput) -> Result<(), String> {
        assert_eq!(index, 0);
        self.other = input.clone();
        Ok(())
    }
    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), String> {
        // RK4 at a step of at most 1e-4 s: its own error (~1e-16) is far below the coupling's.
        let n = (h / 1e-4).ceil().max(1.0) as usize;
        let dt = h / n as f64;
        let acc = |x: f64, s: f64| -K * x - KC * (x - self.other.at(s)[0]);
        let (mut x, mut v) = (self.x, self.v);
        for i in 0..n {
            let s = i as f64 * dt;
            let (k1x, k1v) = (v, acc(x, s));
            let (k2x, k2v) = (v + 0.5 * dt * k1v, acc(x + 0.5 * dt * k1x, s + 0.5 * dt));
            let (k3x, k3v) = (v + 0.5 * dt * k2v, acc(x + 0.5 * dt * k2x, s + 0.5 * dt));
            let (k4x, k4v) = (v + dt * k3v, acc(x + dt * k3x, s + dt));
            x += dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
            v += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        }
        self.x = x;
        self.v = v;
        Ok(())
    }
    fn output(&self, index: usize) -> Vec<f64> {
        assert_eq!(index, 0);
        vec![self.x]
    }
    fn can_save(&self) -> bool {
        true
    }
    fn save(&mut self) -> Result<(), String> {
        self.saved = Some((self.x, self.v));
        Ok(())
    }
    fn restore(&mut self) -> Result<(), String> {
        (self.x, self.v) = self.saved.ok_or("nothing saved")?;
        Ok(())
    }
}

fn pair() -> Vec<Box<dyn Partner>> {
    vec![
        Box::new(Oscillator::new("a", 1.0, 0.0)),
        Box::new(Oscillator::new("b", 0.0, 1.0)),
    ]
}

fn links() -> Vec<Connection> {
    vec![
        Connection::new("a", "x", "b", "x_other"),
        Connection::new("b", "x", "a", "x_other"),
    ]
}

/// |x1 - exact| + |x2 - exact| at t = 2 s with windows of 2/n s (iterated if `it`), and the
/// window passes taken.
fn error_with(
    n: usize,
    ordering: Ordering,
    extrapolation: Extrapolation,
    it: Option<Iteration>,
) -> (f64, u64) {
    let t = 2.0;
    let mut m = Master::new(pair(), &links(), t / n as f64, ordering, extrapolation).unwrap();
    if let Some(it) = it {
        m.iterate(it).unwrap();
    }
    m.run_to(t).unwrap();
    assert!((m.time() - t).abs() < 1e-12 && m.windows() == n as u64);
    let (w1, w2) = (K.sqrt(), (K + 2.0 * KC).sqrt());
    let x1 = 0.5 * ((w1 * t).cos() + (w2 * t).cos());
    let x2 = 0.5 * ((w1 * t).cos() - (w2 * t).cos());
    let p = m.partners();
    (
        (p[0].output(0)[0] - x1).abs() + (p[1].output(0)[0] - x2).abs(),
        m.iterations(),
    )
}

fn error(n: usize, ordering: Ordering, extrapolation: Extrapolation) -> f64 {
    error_with(n, ordering, extrapolation, None).0
}

/// Iterated coupling: the windows' inputs follow the line to the converged end values, an
/// implicit coupling of second order whatever the first guess; Aitken's relaxation needs fewer
/// passes than a fixed factor.
#[test]
fn iterated_coupling_converges_at_second_order_and_aitken_saves_passes() {
    let it = |aitken: bool, omega: f64| Iteration {
        max: 50,
        tol: 1e-12,
        aitken,
        omega,
    };
    for extrapolation in [Extrapolation::Constant, Extrapolation::Linear] {
        let e: Vec<f64> = [20, 40, 80]
            .iter()
            .map(|&n| error_with(n, Ordering::Jacobi, extrapolation, Some(it(true, 0.5))).0)
            .collect();
        let rates: Vec<f64> = e.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        eprintln!("iterated, first guess {extrapolation:?}: errors {e:?}, orders {rates:.3?}");
        for r in &rates {
            assert!((r - 2.0).abs() < 0.1, "{rates:?}");
        }
    }
    let passes = |aitken: bool, omega: f64| {
        error_with(
            20,
            Ordering::Jacobi,
            Extrapolation::Constant,
            Some(it(aitken, omega)),
        )
        .1
    };
    let (aitken, fixed) = (passes(true, 0.5), passes(false, 0.5));
    eprintln!("passes over 20 windows: Aitken {aitken}, fixed 0.5 {fixed}");
    assert!(aitken < fixed, "{aitken} vs {fixed}");
}

#[test]
fn coupled_oscillators_converge_at_the_order_of_their_extrapolation() {
    for ordering in [Ordering::Jacobi, Ordering::GaussSeidel] {
        for (extrapolation, order) in [(Extrapolation::Constant, 1.0), (Extrapolation::Linear, 2.0)]
        {
            let e: Vec<f64> = [200, 400, 800]
                .iter()
                .map(|&n| error(n, ordering, extrapolation))
                .collect();
            let rates: Vec<f64> = e.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
            let shown: Vec<String> = e.iter().map(|x| format!("{x:.3e}")).collect();
            eprintln!("{ordering:?} {extrapolation:?}: errors {shown:?}, orders {rates:.3?}");
            for r in &rates {
                assert!(
                    (r - order).abs() < 0.15,
                    "{ordering:?} {extrapolation:?}: {rates:?}"
                );
            }
            // And the error is small in absolute terms at the finest window.
            assert!(e[2] < if order == 1.0 { 2e-2 } else { 1e-4 }, "{e:?}");
        }
    }
}

#[test]
fn a_window_that_does_not_divide_the_end_lands_on_it() {
    let mut m = Master::new(
        pair(),
        &links(),
        0.3,
        Ordering::GaussSeidel,
        Extrapolation::Linear,
    )
    .unwrap();
    m.run_to(1.0).unwrap();
    assert_eq!(m.windows(), 4);
    assert!((m.time() - 1.0).abs() < 1e-15);
}

/// A Jacobi master with held inputs and windows of 0.1 s.
fn jacobi(
    partners: Vec<Box<dyn Partner>>,
    c: &[Connection],
) -> Result<Master<'static>, CosimError> {
    Master::new(partners, c, 0.1, Ordering::Jacobi, Extrapolation::Constant)
}

fn setup_error(connections: &[Connection], window: f64) -> String {
    match Master::new(
        pair(),
        connections,
        window,
        Ordering::Jacobi,
        Extrapolation::Constant,
    ) {
        Err(e @ CosimError::Setup(_)) => e.to_string(),
        Err(e) => panic!("not a setup error: {e}"),
        Ok(_) => panic!("accepted"),
    }
}

/// A partner whose output is in another unit and of another length.
struct Gauge;
impl Partner for Gauge {
    fn name(&self) -> &str {
        "gauge"
    }
    fn inputs(&self) -> Vec<SignalSpec> {
        vec![]
    }
    fn outputs(&self) -> Vec<SignalSpec> {
        vec![
            SignalSpec::new("p", "Pa", 1),
            SignalSpec::new("profile", "m", 3),
        ]
    }
    fn set_input(&mut self, _: usize, _: &WindowInput) -> Result<(), String> {
        unreachable!()
    }
    fn do_step(&mut self, _: f64, _: f64) -> Result<(), String> {
        Err("the gauge broke".into())
    }
    fn output(&self, index: usize) -> Vec<f64> {
        vec![0.0; [1, 3][index]]
    }
}

#[test]
fn bad_connections_are_named() {
    for (c, window, want) in [
        (
            vec![Connection::new("c", "x", "a", "x_other")],
            0.1,
            "no partner is named \"c\"; the partners are \"a\", \"b\"",
        ),
        (
            vec![Connection::new("a", "v", "b", "x_other")],
            0.1,
            "partner \"a\" has no output \"v\"; its outputs are \"x\" [m]",
        ),
        (
            vec![Connection::new("a", "x", "b", "force")],
            0.1,
            "partner \"b\" has no input \"force\"",
        ),
        (
            vec![
                Connection::new("a", "x", "b", "x_other"),
                Connection::new("b", "x", "b", "x_other"),
            ],
            0.1,
            "b.x_other is fed twice",
        ),
        (links(), 0.0, "the coupling window must be a positive time"),
        (
            links(),
            f64::NAN,
            "the coupling window must be a positive time",
        ),
    ] {
        let e = setup_error(&c, window);
        assert!(e.contains(want), "{e}");
    }
    let with_gauge = || -> Vec<Box<dyn Partner>> {
        let mut p = pair();
        p.push(Box::new(Gauge));
        p
    };
    let unit = jacobi(
        with_gauge(),
        &[Connection::new("gauge", "p", "a", "x_other")],
    )
    .err()
    .unwrap()
    .to_string();
    assert!(
        unit.contains("gauge.p -> a.x_other: the output is in Pa but the input wants m"),
        "{unit}"
    );
    let len = jacobi(
        with_gauge(),
        &[Connection::new("gauge", "profile", "a", "x_other")],
    )
    .err()
    .unwrap()
    .to_string();
    assert!(
        len.contains("the output has 3 value(s) but the input takes 1"),
        "{len}"
    );
    // Iterated coupling needs every partner to save its state.
    let mut m = jacobi(with_gauge(), &links()).unwrap();
    let e = m
        .iterate(Iteration {
            max: 10,
            tol: 1e-9,
            aitken: true,
            omega: 0.5,
        })
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("partner \"gauge\" cannot save and restore its state"),
        "{e}"
    );
    // A partner's failure names it and the window.
    let mut m = jacobi(with_gauge(), &links()).unwrap();
    let e = m.run_to(1.0).unwrap_err().to_string();
    assert!(
        e.contains("partner \"gauge\" failed in the window from t = 0.000000e0 s: the gauge broke"),
        "{e}"
    );
}

/// Records the windows it is given.
struct Clock {
    steps: std::rc::Rc<std::cell::RefCell<Vec<(f64, f64)>>>,
}

impl Partner for Clock {
    fn name(&self) -> &str {
        "clock"
    }
    fn inputs(&self) -> Vec<SignalSpec> {
        Vec::new()
    }
    fn outputs(&self) -> Vec<SignalSpec> {
        Vec::new()
    }
    fn set_input(&mut self, _index: usize, _input: &WindowInput) -> Result<(), String> {
        Ok(())
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        self.steps.borrow_mut().push((t, h));
        Ok(())
    }
    fn output(&self, _index: usize) -> Vec<f64> {
        Vec::new()
    }
}

#[test]
fn window_ends_stay_on_their_grid_over_a_long_run() {
    // 20,000 windows of 1 ms: summed, the last came out 1.5e-12 s short, and an FMU that
    // needs a fixed step refused it. Computed as k * window, every window is 1 ms to 1e-11
    // of itself and the run ends on 20 s exactly; records in between land exactly too.
    let steps = std::rc::Rc::new(std::cell::RefCell::new(Vec::new()));
    let mut m = Master::new(
        vec![Box::new(Clock {
            steps: steps.clone(),
        })],
        &[],
        1e-3,
        Ordering::GaussSeidel,
        Extrapolation::Linear,
    )
    .unwrap();
    for r in 1..=20 {
        m.run_to(r as f64).unwrap();
        assert_eq!(m.time(), r as f64);
    }
    let s = steps.borrow();
    assert_eq!(s.len(), 20_000);
    for (k, (t, h)) in s.iter().enumerate() {
        assert_eq!(*t, k as f64 * 1e-3, "window {k} starts on the grid");
        assert!((h / 1e-3 - 1.0).abs() < 1e-11, "window {k}: {h}");
    }
}
