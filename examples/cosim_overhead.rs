//! The co-simulation master's own cost per window (issue 15): two trivial partners that
//! copy their input to their output, exchanging a scalar and a 64-value profile both ways, for
//! 200,000 windows per setting; the wall time per window, medians of interleaved repeats. Then
//! the same with a trivial FMU partner (fmus/, built by scripts/build-fmus.sh): the goda_wave
//! FMU (FMI 3.0, a formula per step) feeding a sink its profile, and the caisson FMU (FMI
//! 2.0) exchanging its force and displacement with an echo, 20,000 windows each; per window
//! the total, the time inside the FMU's calls (doStep, get and set) and the master's own.
//!
//!     cargo run --release --example cosim_overhead [-- REPEATS]

use breakwater::cosim::fmu::{FmuPartner, FmuSpec};
use breakwater::cosim::{
    Connection, Extrapolation, Iteration, Master, Ordering, Partner, SignalSpec, WindowInput,
};

/// Gives back what it is given: the master's work is all there is.
struct Echo {
    name: &'static str,
    values: Vec<Vec<f64>>,
    saved: Vec<Vec<f64>>,
}

impl Partner for Echo {
    fn name(&self) -> &str {
        self.name
    }
    fn inputs(&self) -> Vec<SignalSpec> {
        vec![SignalSpec::new("s", "N", 1), SignalSpec::new("p", "Pa", 64)]
    }
    fn outputs(&self) -> Vec<SignalSpec> {
        self.inputs()
    }
    fn set_input(&mut self, index: usize, input: &WindowInput) -> Result<(), String> {
        self.values[index].clone_from(&input.value);
        Ok(())
    }
    fn do_step(&mut self, _t: f64, _h: f64) -> Result<(), String> {
        Ok(())
    }
    fn output(&self, index: usize) -> Vec<f64> {
        self.values[index].clone()
    }
    fn can_save(&self) -> bool {
        true
    }
    fn save(&mut self) -> Result<(), String> {
        self.saved.clone_from(&self.values);
        Ok(())
    }
    fn restore(&mut self) -> Result<(), String> {
        self.values.clone_from(&self.saved);
        Ok(())
    }
}

fn per_window(ordering: Ordering, extrapolation: Extrapolation, iterated: bool) -> f64 {
    let echo = |name| -> Box<dyn Partner> {
        Box::new(Echo {
            name,
            values: vec![vec![1.0], vec![2.0; 64]],
            saved: vec![],
        })
    };
    let links = [
        Connection::new("a", "s", "b", "s"),
        Connection::new("a", "p", "b", "p"),
        Connection::new("b", "s", "a", "s"),
        Connection::new("b", "p", "a", "p"),
    ];
    let n = 200_000;
    let mut m = Master::new(
        vec![echo("a"), echo("b")],
        &links,
        1e-3,
        ordering,
        extrapolation,
    )
    .expect("valid");
    if iterated {
        m.iterate(Iteration {
            max: 5,
            tol: 1e-9,
            aitken: true,
            omega: 0.5,
        })
        .expect("both save");
    }
    let t0 = std::time::Instant::now();
    m.run_to(n as f64 * 1e-3).expect("runs");
    t0.elapsed().as_secs_f64() / n as f64
}

/// Takes signals and gives one back: the FMUs' counterpart.
struct Sink {
    inputs: Vec<SignalSpec>,
    outputs: Vec<SignalSpec>,
    out: Vec<f64>,
}

impl Partner for Sink {
    fn name(&self) -> &str {
        "sink"
    }
    fn inputs(&self) -> Vec<SignalSpec> {
        self.inputs.clone()
    }
    fn outputs(&self) -> Vec<SignalSpec> {
        self.outputs.clone()
    }
    fn set_input(&mut self, _index: usize, input: &WindowInput) -> Result<(), String> {
        // Something that depends on the input, given back.
        self.out[0] = 1.0e5 + 1.0e-3 * input.value[0];
        Ok(())
    }
    fn do_step(&mut self, _t: f64, _h: f64) -> Result<(), String> {
        Ok(())
    }
    fn output(&self, _index: usize) -> Vec<f64> {
        self.out.clone()
    }
}

/// Per window: (total, inside the FMU, the master's own) \[s\].
fn fmu_per_window(which: &str) -> (f64, f64, f64) {
    let file = std::path::Path::new("target/fmu").join(format!("{which}.fmu"));
    assert!(
        file.is_file(),
        "{} is missing: run scripts/build-fmus.sh first",
        file.display()
    );
    let n = 20_000;
    let h = 1e-3;
    let (fmu, sink, links) = if which == "goda_wave" {
        let spec = FmuSpec {
            name: "fmu".into(),
            file,
            units: [("elevation", "m"), ("pressure", "Pa")]
                .into_iter()
                .map(|(a, b)| (a.to_string(), b.to_string()))
                .collect(),
            outputs: vec!["elevation".into(), "pressure".into()],
            stop_time: n as f64 * h,
            ..Default::default()
        };
        let sink = Sink {
            inputs: vec![SignalSpec::new("z", "m", 3), SignalSpec::new("p", "Pa", 3)],
            outputs: vec![],
            out: vec![0.0],
        };
        (
            spec,
            sink,
            vec![
                Connection::new("fmu", "elevation", "sink", "z"),
                Connection::new("fmu", "pressure", "sink", "p"),
            ],
        )
    } else {
        let spec = FmuSpec {
            name: "fmu".into(),
            file,
            inputs: vec!["force".into()],
            outputs: vec!["displacement".into()],
            stop_time: n as f64 * h,
            ..Default::default()
        };
        let sink = Sink {
            inputs: vec![SignalSpec::new("x", "m", 1)],
            outputs: vec![SignalSpec::new("f", "N", 1)],
            out: vec![1.0e5],
        };
        (
            spec,
            sink,
            vec![
                Connection::new("fmu", "displacement", "sink", "x"),
                Connection::new("sink", "f", "fmu", "force"),
            ],
        )
    };
    let partner = FmuPartner::new(&fmu).expect("the FMU loads");
    let mut m = Master::new(
        vec![Box::new(partner), Box::new(sink)],
        &links,
        h,
        Ordering::GaussSeidel,
        Extrapolation::Linear,
    )
    .expect("valid");
    let t0 = std::time::Instant::now();
    m.run_to(n as f64 * h).expect("runs");
    let total = t0.elapsed().as_secs_f64() / n as f64;
    let (partners, master) = m.cost();
    (total, partners[0] / n as f64, master / n as f64)
}

fn main() {
    let repeats: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("REPEATS is a number"))
        .unwrap_or(5);
    let settings = [
        (
            "Jacobi, constant",
            Ordering::Jacobi,
            Extrapolation::Constant,
            false,
        ),
        (
            "Gauss-Seidel, linear",
            Ordering::GaussSeidel,
            Extrapolation::Linear,
            false,
        ),
        (
            "iterated (Aitken)",
            Ordering::Jacobi,
            Extrapolation::Linear,
            true,
        ),
    ];
    let mut times = vec![Vec::new(); settings.len()];
    for _ in 0..repeats {
        for (k, (_, o, e, i)) in settings.iter().enumerate() {
            times[k].push(per_window(*o, *e, *i));
        }
    }
    for (k, (name, ..)) in settings.iter().enumerate() {
        let t = &mut times[k];
        t.sort_by(f64::total_cmp);
        println!(
            "{name:<22} {:.2} us per window (median of {repeats}; {:.2}..{:.2})",
            t[t.len() / 2] * 1e6,
            t[0] * 1e6,
            t[t.len() - 1] * 1e6
        );
    }
    let fmus = ["goda_wave", "caisson"];
    let mut runs: Vec<Vec<(f64, f64, f64)>> = vec![Vec::new(); fmus.len()];
    for _ in 0..repeats {
        for (k, f) in fmus.iter().enumerate() {
            runs[k].push(fmu_per_window(f));
        }
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        (v[v.len() / 2], v[0], v[v.len() - 1])
    };
    for (k, f) in fmus.iter().enumerate() {
        let (t, t0, t1) = median(runs[k].iter().map(|r| r.0).collect());
        let (inside, ..) = median(runs[k].iter().map(|r| r.1).collect());
        let (own, o0, o1) = median(runs[k].iter().map(|r| r.2).collect());
        println!(
            "{f} FMU + sink, Gauss-Seidel, linear: {:.2} us per window ({:.2}..{:.2}); inside the FMU {:.2} us; master {:.2} us ({:.2}..{:.2}) (medians of {repeats})",
            t * 1e6,
            t0 * 1e6,
            t1 * 1e6,
            inside * 1e6,
            own * 1e6,
            o0 * 1e6,
            o1 * 1e6
        );
    }
}
