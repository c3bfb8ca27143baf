//! The co-simulation master's own cost per window (issue 15): two trivial partners that
//! copy their input to their output, exchanging a scalar and a 64-value profile both ways, for
//! 200,000 windows per setting; the wall time per window, medians of interleaved repeats.
//!
//!     cargo run --release --example cosim_overhead [-- REPEATS]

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
}
