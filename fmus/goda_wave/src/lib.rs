//! `goda_wave`: an FMI 3.0 co-simulation FMU giving Goda's wave pressure on the upright section
//! of a caisson breakwater, scaled in time by a periodic half-sine pulse (the paper's wave: a
//! `loading` time of pressure, then `unloading` without, repeated).
//!
//! Outputs at the communication points: the profile's corner heights relative to the SWL
//! (`elevation`: the sea bed, the SWL, eta*), the pressures there (`pressure` = s(t) [p2, p1,
//! 0]), the time factor s(t) and the horizontal force per metre of breakwater (s(t) F_H). The
//! pressure between the corners is the straight line through them. Goda's formulas come from
//! `breakwater-goda`, the crate the simulator itself evaluates.
//!
//! The pulse is s(t) = sin(pi t' / loading) for t' = t mod (loading + unloading) below
//! `loading`, else 0. The simulator's built-in load uses a chord table of the same sine (within
//! 3e-4 of it), so the two agree to that.
//!
//! Units (the FMU's variables carry none in their declarations: fmi-export 0.3 writes no unit
//! definitions): heights and depths in m, the period and times in s, angles in degrees,
//! pressures in Pa, the force in N/m, the density in kg/m^3.

use breakwater_goda::{goda, GodaInput, GodaPressure};
use fmi::fmi3::{Fmi3Error, Fmi3Res};
use fmi_export::fmi3::{CSDoStepResult, Context, DefaultLoggingCategory, UserModel};
use fmi_export::FmuModel;

/// The FMU's variables. Parameters are Goda's inputs (see `breakwater_goda::GodaInput`).
#[derive(FmuModel, Debug)]
#[model(model_exchange = false, co_simulation = true, user_model = false)]
pub struct GodaWave {
    /// Design wave height H_D = H_max [m].
    #[variable(causality = Parameter, variability = Fixed, start = 10.0, initial = Exact)]
    pub hd: f64,
    /// Wave period T [s].
    #[variable(causality = Parameter, variability = Fixed, start = 12.0, initial = Exact)]
    pub t: f64,
    /// Water depth at the structure h [m].
    #[variable(causality = Parameter, variability = Fixed, start = 15.0, initial = Exact)]
    pub h: f64,
    /// Depth of the caisson's base below the SWL h' [m].
    #[variable(causality = Parameter, variability = Fixed, start = 10.0, initial = Exact)]
    pub h_prime: f64,
    /// Depth above the mound's berm d [m].
    #[variable(causality = Parameter, variability = Fixed, start = 8.0, initial = Exact)]
    pub d: f64,
    /// Crest freeboard h_c [m].
    #[variable(causality = Parameter, variability = Fixed, start = 5.0, initial = Exact)]
    pub hc: f64,
    /// Wave angle to the breakwater's normal beta [deg].
    #[variable(causality = Parameter, variability = Fixed, start = 0.0, initial = Exact)]
    pub beta: f64,
    /// Water density [kg/m^3].
    #[variable(causality = Parameter, variability = Fixed, start = 1030.0, initial = Exact)]
    pub rho: f64,
    /// Duration of the pressure pulse in each period [s].
    #[variable(causality = Parameter, variability = Fixed, start = 1.0, initial = Exact)]
    pub loading: f64,
    /// Time without pressure after each pulse [s].
    #[variable(causality = Parameter, variability = Fixed, start = 4.0, initial = Exact)]
    pub unloading: f64,
    /// The profile's corner heights relative to the SWL [m]: the sea bed, the SWL, eta*.
    #[variable(causality = Output, variability = Continuous, initial = Calculated)]
    pub elevation: [f64; 3],
    /// The pressures at the corners [Pa].
    #[variable(causality = Output, variability = Continuous, initial = Calculated)]
    pub pressure: [f64; 3],
    /// The pulse's time factor s(t) [1].
    #[variable(causality = Output, variability = Continuous, initial = Calculated)]
    pub factor: f64,
    /// The horizontal wave force per metre of breakwater s(t) F_H [N/m].
    #[variable(causality = Output, variability = Continuous, initial = Calculated)]
    pub force: f64,
    /// Goda's pressures for the parameters (set when the parameters are fixed).
    #[variable(skip = true)]
    pub goda: Option<GodaPressure>,
}

impl Default for GodaWave {
    fn default() -> Self {
        let p = GodaInput::paper();
        GodaWave {
            hd: p.hd.unwrap_or(10.0),
            t: p.t,
            h: p.h,
            h_prime: p.h_prime,
            d: p.d,
            hc: p.hc,
            beta: p.beta,
            rho: p.rho,
            loading: 1.0,
            unloading: 4.0,
            elevation: [0.0; 3],
            pressure: [0.0; 3],
            factor: 0.0,
            force: 0.0,
            goda: None,
        }
    }
}

/// The half-sine pulse's factor at time `t` (see the crate's documentation).
pub fn pulse_factor(t: f64, loading: f64, unloading: f64) -> f64 {
    let period = loading + unloading;
    let tm = t - (t / period).floor() * period;
    if tm < loading {
        (std::f64::consts::PI * tm / loading).sin()
    } else {
        0.0
    }
}

impl GodaWave {
    fn input(&self) -> GodaInput {
        GodaInput {
            hd: Some(self.hd),
            t: self.t,
            h: self.h,
            h_prime: self.h_prime,
            d: self.d,
            hc: self.hc,
            beta: self.beta,
            rho: self.rho,
            ..GodaInput::paper()
        }
    }

    /// Goda's pressures, computed once from the fixed parameters.
    fn pressures(&mut self) -> Result<GodaPressure, String> {
        if let Some(p) = &self.goda {
            return Ok(p.clone());
        }
        if !(self.loading.is_finite() && self.loading > 0.0) {
            return Err(format!(
                "loading must be a positive time in s (got {})",
                self.loading
            ));
        }
        if !(self.unloading.is_finite() && self.unloading >= 0.0) {
            return Err(format!(
                "unloading must be a time of at least 0 s (got {})",
                self.unloading
            ));
        }
        let p = goda(&self.input())?;
        self.goda = Some(p.clone());
        Ok(p)
    }

    /// The outputs at time `t`.
    fn update(&mut self, t: f64) -> Result<(), String> {
        let p = self.pressures()?;
        let (z, q) = p.profile_points();
        let s = pulse_factor(t, self.loading, self.unloading);
        self.elevation = z;
        self.pressure = q.map(|v| s * v);
        self.factor = s;
        self.force = s * p.fh;
        Ok(())
    }
}

impl UserModel for GodaWave {
    type LoggingCategory = DefaultLoggingCategory;

    fn calculate_values(&mut self, context: &dyn Context<Self>) -> Result<Fmi3Res, Fmi3Error> {
        match self.update(context.time()) {
            Ok(()) => Ok(Fmi3Res::OK),
            Err(m) => {
                context.log(
                    Fmi3Error::Error.into(),
                    DefaultLoggingCategory::LogAll,
                    format_args!("goda_wave: {m}"),
                );
                Err(Fmi3Error::Error)
            }
        }
    }

    fn do_step(
        &mut self,
        context: &mut dyn Context<Self>,
        current_communication_point: f64,
        communication_step_size: f64,
        _no_set_fmu_state_prior_to_current_point: bool,
    ) -> Result<CSDoStepResult, Fmi3Error> {
        // Stateless in time: the outputs at the step's end are the formula's values there.
        let end = current_communication_point + communication_step_size;
        context.set_time(end);
        self.calculate_values(context)?;
        Ok(CSDoStepResult::completed(end))
    }
}

fmi_export::export_fmu!(GodaWave);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pulse_is_a_half_sine_once_a_period() {
        assert_eq!(pulse_factor(0.0, 1.0, 4.0), 0.0);
        assert!((pulse_factor(0.5, 1.0, 4.0) - 1.0).abs() < 1e-15);
        assert!((pulse_factor(5.25, 1.0, 4.0) - (0.25 * std::f64::consts::PI).sin()).abs() < 1e-12);
        assert_eq!(pulse_factor(2.0, 1.0, 4.0), 0.0);
    }

    #[test]
    fn the_outputs_are_gods_profile_times_the_pulse() {
        let mut m = GodaWave::default();
        m.update(0.5).unwrap();
        let p = goda(&GodaInput::paper()).unwrap();
        assert_eq!(m.pressure, [p.p2, p.p1, 0.0]);
        assert_eq!(m.elevation, [-p.h, 0.0, p.eta_star]);
        assert_eq!(m.force, p.fh);
    }
}
