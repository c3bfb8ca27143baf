//! The caisson's equation, apart from the FMI plumbing (the simulator's tests evaluate it too).
//!
//! A rigid caisson of mass M on its foundation: M x'' = F(t) - c x' - f_s, where f_s is the
//! foundation's elastic-perfectly-plastic resistance, k (x - x_p) bounded by the sliding force
//! F_y (friction times the caisson's weight less its uplift); x_p is the permanent slip. The
//! step is semi-implicit Euler on a fixed internal step (the communication step is divided
//! into equal sub-steps no longer than it), with the return mapping of plasticity after each
//! position update; the force is the input's value at each sub-step's start (its value plus
//! its slope times the time into the communication step, FMI 2's input derivative).

/// The parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Mass M \[kg\].
    pub mass: f64,
    /// Foundation stiffness k \[N/m\].
    pub stiffness: f64,
    /// Sliding (yield) force F_y \[N\].
    pub yield_force: f64,
    /// Viscous damping c \[N s/m\].
    pub damping: f64,
    /// The longest internal step \[s\].
    pub internal_step: f64,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            mass: 1.0e6,
            stiffness: 1.0e9,
            yield_force: 5.0e6,
            damping: 2.0e7,
            internal_step: 1.0e-4,
        }
    }
}

impl Params {
    /// Checks the parameters; the message names the one that is wrong.
    pub fn check(&self) -> Result<(), String> {
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} must be positive and finite (got {v})"))
            }
        };
        pos("mass [kg]", self.mass)?;
        pos("stiffness [N/m]", self.stiffness)?;
        pos("yield_force [N]", self.yield_force)?;
        pos("internal_step [s]", self.internal_step)?;
        if !(self.damping.is_finite() && self.damping >= 0.0) {
            return Err(format!(
                "damping [N s/m] must be finite and not negative (got {})",
                self.damping
            ));
        }
        // Semi-implicit Euler on the spring is stable below 2 / omega.
        let limit = 2.0 * (self.mass / self.stiffness).sqrt();
        if self.internal_step >= limit {
            return Err(format!(
                "internal_step [s] must be below 2 sqrt(mass / stiffness) = {limit:.3e} s for a stable step (got {})",
                self.internal_step
            ));
        }
        Ok(())
    }
}

/// The caisson's state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    /// Displacement x \[m\] (positive landward, the direction of the force).
    pub x: f64,
    /// Velocity \[m/s\].
    pub v: f64,
    /// Permanent slip x_p \[m\].
    pub slip: f64,
}

impl State {
    /// The foundation's resistance k (x - x_p) \[N\].
    pub fn foundation_force(&self, p: &Params) -> f64 {
        p.stiffness * (self.x - self.slip)
    }

    /// Advances `h` seconds under the force `force + slope (t - t0)`.
    pub fn advance(&mut self, p: &Params, h: f64, force: f64, slope: f64) {
        // A step a rounding error longer than a multiple of the internal step (a master's
        // t_end - t) takes no extra sub-step.
        let n = (h / p.internal_step * (1.0 - 1e-12)).ceil().max(1.0) as u64;
        let dt = h / n as f64;
        for i in 0..n {
            let f = force + slope * (i as f64 * dt);
            let fs = self.foundation_force(p);
            self.v += dt * (f - p.damping * self.v - fs) / p.mass;
            self.x += dt * self.v;
            let trial = p.stiffness * (self.x - self.slip);
            if trial.abs() > p.yield_force {
                self.slip = self.x - trial.signum() * p.yield_force / p.stiffness;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_steady_force_below_yield_settles_on_the_spring() {
        let p = Params::default();
        let mut s = State::default();
        s.advance(&p, 2.0, 1.0e6, 0.0);
        assert!((s.x - 1.0e-3).abs() < 1e-9, "{}", s.x);
        assert_eq!(s.slip, 0.0);
    }

    #[test]
    fn a_force_above_yield_slides_and_leaves_a_permanent_slip() {
        let p = Params::default();
        let mut s = State::default();
        s.advance(&p, 0.5, 8.0e6, 0.0);
        assert!(s.slip > 0.0);
        assert!((s.foundation_force(&p) - p.yield_force).abs() < 1e-6 * p.yield_force);
        let slip = s.slip;
        s.advance(&p, 5.0, 0.0, 0.0);
        // Unloaded, it slides on until friction and damping stop it, then springs back by
        // F_y / k and keeps the slip.
        assert!(s.slip >= slip);
        assert!(s.v.abs() < 1e-6, "{}", s.v);
        assert!((s.x - s.slip).abs() < 1e-6, "{} {}", s.x, s.slip);
    }
}
