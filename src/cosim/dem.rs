//! The DEM engine and the built-in Goda wave as co-simulation partners.
//!
//! [`DemPartner`] wraps an engine (either backend, either precision). It subcycles inside a
//! window with its own adaptive step and lands exactly on the window's end
//! ([`Step::advance_to`](crate::engine::Step::advance_to)). Its signals:
//! - input `wave_elevation` (m, n) and `wave_pressure` (Pa, n): a pressure profile over
//!   heights relative to the still water level, straight between the points and constant
//!   beyond them, pushing along the wave's direction on the tributary areas of the positions at
//!   the window's start (as the built-in load refreshes them at each record). Inside the window
//!   the pressure follows the master's extrapolation exactly: value plus slope times the time
//!   into the window (two surface loads, the second on a ramp schedule).
//! - input `wall_displacement` (m, 1): the displacement of one wall (a caisson's face) along a
//!   direction, applied at the window's start; outputs `wall_force` (N, 1): the force the
//!   particles exert on that wall along the same direction, at the window's end, and
//!   `wall_position` (m, 1): the wall's displacement the engine stands at (read back from it).
//! - output `wave_force` (N, 1, with a wave): the force the wave profile applies to the
//!   particles along the wave's direction at the window's end (the loads the engine evaluates,
//!   at the particles' heights then): what the DEM received from its wave partner.
//!
//! - input `armour_force` (N, 3 per armour particle, with [`DemPartner::take_armour_force`]):
//!   a force per particle (x, y, z), held over the window at the master's course's mean
//!   across it (its value at mid-window: with Gauss-Seidel and linear extrapolation the mean
//!   of the giver's values at the window's start and end), a fluid partner's field on the
//!   blocks (`cosim::openfoam::armour`); output `armour_received` (N, 3): the sum the engine
//!   applied, read back from its loads at the window's end.
//! - input `wave_factor` ("1", 1, with [`DemWave::factor`]): a time factor on the profile. A
//!   giver that knows its course ahead (the built-in Goda partner's pulse) hands the schedule
//!   itself over ([`Partner::output_schedule`]); the load is then the built-in one operation
//!   for operation, and a run with the Goda partner equals the direct run bit for bit (with
//!   windows that land on the records). Otherwise the factor is straight across the window.
//!
//! [`GodaPartner`] gives Goda's profile: the corners -h, 0, eta* (`elevation`), their pressures
//! times the scene's pulse at every window's end (`pressure`), the peak pressures
//! (`peak_pressure`) and the pulse's factor (`factor`, with its schedule): the built-in load
//! as one partner among others.

use super::{Partner, SignalSpec, WindowInput};
use crate::engine::{advance_uninterrupted, Advanced, SimSnapshot, Simulator, StepObserver, Until};
use crate::loads::wave::WaveLoad;
use crate::loads::{Schedule, SurfaceLoad, Table};
use crate::physics::goda::GodaPressure;
use crate::real::Real;

/// The wave the DEM partner takes as a profile.
#[derive(Clone, Debug)]
pub struct DemWave {
    /// Which particles the wave loads, the armour factors, the direction and the exposure grid
    /// (the profile and schedule of the built-in load are not used).
    pub exposure: WaveLoad,
    /// The still water level in scene z \[m\].
    pub swl: f64,
    /// The number of profile points the partner takes.
    pub points: usize,
    /// Whether it also takes a time factor on the profile (`wave_factor`).
    pub factor: bool,
}

/// The wall the DEM partner lets another partner move.
#[derive(Clone, Copy, Debug)]
pub struct DemWall {
    /// The wall's index in the model.
    pub index: usize,
    /// The unit direction of its displacement (and of the force given back).
    pub direction: [f64; 3],
}

/// The DEM engine as a partner (see the module's documentation), with the run's step
/// observer, if it has one, lent for the run ([`DemPartner::observe`]).
pub struct DemPartner<'o, T: Real> {
    name: String,
    sim: Box<dyn Simulator<T>>,
    wave: Option<DemWave>,
    wall: Option<(DemWall, [f64; 3])>,
    elevation: Option<WindowInput>,
    pressure: Option<WindowInput>,
    factor: Option<WindowInput>,
    /// The factor's exact schedule for the coming window, if its giver knows it.
    factor_schedule: Option<Schedule>,
    displacement: f64,
    /// Work the moved wall did on the particles \[J\].
    wall_work: f64,
    /// The outputs at the last window's end (None before the first).
    outputs_now: Option<Vec<Vec<f64>>>,
    /// The wave loads of the window being taken.
    loads: Vec<SurfaceLoad>,
    /// The armour particles' indices, where the partner takes a force per particle.
    armour: Option<Vec<usize>>,
    /// The armour's force input of the window being taken.
    armour_input: Option<WindowInput>,
    /// The armour's force loads of the window being taken.
    armour_loads: Vec<SurfaceLoad>,
    /// The scene's own loads (its load models' other than the wave it takes: `[water]`,
    /// `[morison]`), which the run refreshes at its records and the partner keeps on the
    /// engine next to its wave loads.
    scene_loads: Vec<SurfaceLoad>,
    /// The run's step observer (a study's), called after every engine step.
    observer: Option<&'o mut (dyn StepObserver<T> + 'o)>,
    /// The observer asked the run to end.
    ended: bool,
    saved: Option<(SimSnapshot<T>, f64, f64)>,
}

impl<'o, T: Real> DemPartner<'o, T> {
    /// A partner named `name` driving `sim`, with the wave profile and the moving wall it
    /// takes, if any.
    pub fn new(
        name: &str,
        sim: Box<dyn Simulator<T>>,
        wave: Option<DemWave>,
        wall: Option<DemWall>,
    ) -> Result<Self, String> {
        let wall = match wall {
            Some(w) => {
                let points = sim.wall_points();
                let origin = *points.get(w.index).ok_or_else(|| {
                    format!(
                        "partner \"{name}\": wall {} does not exist (the model has {})",
                        w.index,
                        points.len()
                    )
                })?;
                let d = w.direction;
                let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                if !(len.is_finite() && len > 0.0) {
                    return Err(format!(
                        "partner \"{name}\": the wall's displacement direction must be a nonzero vector"
                    ));
                }
                Some((
                    DemWall {
                        index: w.index,
                        direction: d.map(|c| c / len),
                    },
                    origin,
                ))
            }
            None => None,
        };
        if let Some(w) = &wave {
            if w.points < 2 {
                return Err(format!(
                    "partner \"{name}\": a wave profile needs at least 2 points (got {})",
                    w.points
                ));
            }
        }
        Ok(DemPartner {
            name: name.into(),
            sim,
            wave,
            wall,
            elevation: None,
            pressure: None,
            factor: None,
            factor_schedule: None,
            displacement: 0.0,
            wall_work: 0.0,
            outputs_now: None,
            loads: Vec::new(),
            scene_loads: Vec::new(),
            armour: None,
            armour_input: None,
            armour_loads: Vec::new(),
            observer: None,
            ended: false,
            saved: None,
        })
    }

    /// The engine.
    pub fn sim(&self) -> &dyn Simulator<T> {
        &*self.sim
    }

    /// The engine, to change (between windows).
    pub fn sim_mut(&mut self) -> &mut (dyn Simulator<T> + 'static) {
        &mut *self.sim
    }

    /// The work the moved wall did on the particles so far \[J\]: at each move by Δd along
    /// the displacement direction, -F Δd with F the particles' force on the wall along it
    /// just before (the contacts' elastic energy changes by that much at the jump, to first
    /// order in Δd). Counted as external work in the run's energy books.
    pub fn wall_work(&self) -> f64 {
        self.wall_work
    }

    /// Gives the engine back.
    pub fn into_sim(self) -> Box<dyn Simulator<T>> {
        self.sim
    }

    /// The wave loads for a window from `t` of `h` seconds.
    fn wave_loads(&self, t: f64, h: f64) -> Result<Vec<SurfaceLoad>, String> {
        let (Some(w), Some(z), Some(p)) = (&self.wave, &self.elevation, &self.pressure) else {
            return Ok(Vec::new());
        };
        let x: Vec<f64> = z.value.iter().map(|z| z + w.swl).collect();
        if x.iter().any(|v| !v.is_finite()) || x.windows(2).any(|a| a[1] <= a[0]) {
            return Err(format!(
                "wave_elevation must be finite and strictly increasing (got {:?})",
                z.value
            ));
        }
        if p.value.iter().chain(&p.slope).any(|v| !v.is_finite()) {
            return Err(format!("wave_pressure is not finite ({:?})", p.value));
        }
        let areas: Vec<f64> = {
            let st = self.sim.state();
            let pos: Vec<[f64; 3]> = st.x.iter().map(|q| q.map(|c| c.f64())).collect();
            let r: Vec<f64> = st.radius.iter().map(|r| r.f64()).collect();
            // The built-in load's exposure: the armour porous to the wall's load unless the
            // scene says it shields it ([`WaveLoad::surface_load`]).
            w.exposure.surface_load(&pos, &r).area
        };
        if w.factor {
            // The profile (at the window's start) times the factor: its giver's exact
            // schedule, or value plus slope times the time into the window.
            let schedule = match (&self.factor_schedule, &self.factor) {
                (Some(s), _) => s.clone(),
                (None, Some(f)) => Schedule {
                    table: Table {
                        x: vec![t, t + h],
                        y: vec![f.value[0], f.at(h)[0]],
                    },
                    period: None,
                    start: 0.0,
                },
                (None, None) => Schedule::steady(),
            };
            return Ok(vec![SurfaceLoad {
                name: "wave".into(),
                direction: w.exposure.direction,
                profile: Table {
                    x,
                    y: p.value.clone(),
                },
                schedule,
                area: areas,
                flow: None,
            }]);
        }
        let mut loads = vec![SurfaceLoad {
            name: "wave".into(),
            direction: w.exposure.direction,
            profile: Table {
                x: x.clone(),
                y: p.value.clone(),
            },
            schedule: Schedule::steady(),
            area: areas.clone(),
            flow: None,
        }];
        if p.slope.iter().any(|s| *s != 0.0) {
            // The change across the window: slope times the time since its start.
            loads.push(SurfaceLoad {
                name: "wave (change in the window)".into(),
                direction: w.exposure.direction,
                profile: Table {
                    x,
                    y: p.slope.clone(),
                },
                schedule: Schedule {
                    table: Table {
                        x: vec![t, t + h],
                        y: vec![0.0, h],
                    },
                    period: None,
                    start: 0.0,
                },
                area: areas,
                flow: None,
            });
        }
        Ok(loads)
    }

    /// Puts the engine's loads to the window's wave loads and the scene's own, in that order
    /// (a direct run's: the wave's model is the first registered).
    fn install_loads(&mut self) -> Result<(), String> {
        self.sim.clear_loads();
        for l in self
            .loads
            .iter()
            .chain(&self.armour_loads)
            .chain(&self.scene_loads)
        {
            self.sim.add_load(l.clone()).map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    /// Replaces the scene's own loads (the run's, made at the current positions at each
    /// record) and keeps the partner's wave loads: a co-simulation's engine carries both.
    pub fn set_scene_loads(&mut self, loads: Vec<SurfaceLoad>) -> Result<(), String> {
        self.scene_loads = loads;
        self.install_loads()
    }

    /// The wall's outputs now: the force along the direction and the wall's displacement,
    /// read back from the engine.
    fn wall_outputs(&self) -> Option<[f64; 2]> {
        let (w, origin) = self.wall.as_ref()?;
        let d = w.direction;
        let along = |v: [f64; 3]| v[0] * d[0] + v[1] * d[1] + v[2] * d[2];
        let p = self.sim.wall_points()[w.index];
        Some([
            along(self.sim.wall_forces()[w.index]),
            along([p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]]),
        ])
    }

    /// The wave loads' force along the wave's direction at time `t`, at the particles'
    /// heights now \[N\].
    fn wave_force(&self, t: f64) -> f64 {
        let st = self.sim.state();
        self.loads
            .iter()
            .map(|l| {
                let s = l.schedule.eval(t);
                st.x.iter()
                    .zip(&l.area)
                    .filter(|(_, a)| **a > 0.0)
                    .map(|(x, a)| s * l.profile.eval(x[2].f64()) * a)
                    .sum::<f64>()
            })
            .sum()
    }

    /// The outputs now, in the order of [`Partner::outputs`] (one vector each).
    fn outputs_at(&self, t: f64) -> Vec<Vec<f64>> {
        let mut v: Vec<Vec<f64>> = self
            .wall_outputs()
            .map_or(Vec::new(), |o| o.iter().map(|x| vec![*x]).collect());
        if self.wave.is_some() {
            v.push(vec![self.wave_force(t)]);
        }
        if self.armour.is_some() {
            v.push(self.armour_received(t).to_vec());
        }
        v
    }

    /// The armour's force loads' sum at time `t` \[N\] (what the engine applies).
    fn armour_received(&self, t: f64) -> [f64; 3] {
        let st = self.sim.state();
        let mut f = [0.0; 3];
        for l in &self.armour_loads {
            for (x, a) in st.x.iter().zip(&l.area) {
                let p = l.force(t, x[2].f64(), *a);
                for k in 0..3 {
                    f[k] += p[k];
                }
            }
        }
        f
    }

    /// Takes a force per particle of `particles` (model indices) as the input `armour_force`.
    pub fn take_armour_force(&mut self, particles: Vec<usize>) {
        self.armour = Some(particles);
    }

    fn wall_point(&self) -> Option<(usize, [f64; 3])> {
        self.wall.map(|(w, o)| {
            (
                w.index,
                [0, 1, 2].map(|k| o[k] + self.displacement * w.direction[k]),
            )
        })
    }
}

impl<T: Real + 'static> Partner for DemPartner<'_, T> {
    fn name(&self) -> &str {
        &self.name
    }

    fn inputs(&self) -> Vec<SignalSpec> {
        let mut v = Vec::new();
        if let Some(w) = &self.wave {
            v.push(SignalSpec::new("wave_elevation", "m", w.points));
            v.push(SignalSpec::new("wave_pressure", "Pa", w.points));
            if w.factor {
                v.push(SignalSpec::new("wave_factor", "1", 1));
            }
        }
        if self.wall.is_some() {
            v.push(SignalSpec::new("wall_displacement", "m", 1));
        }
        if let Some(a) = &self.armour {
            v.push(SignalSpec::new("armour_force", "N", 3 * a.len()));
        }
        v
    }

    fn outputs(&self) -> Vec<SignalSpec> {
        let mut v = Vec::new();
        if self.wall.is_some() {
            v.push(SignalSpec::new("wall_force", "N", 1));
            v.push(SignalSpec::new("wall_position", "m", 1));
        }
        if self.wave.is_some() {
            v.push(SignalSpec::new("wave_force", "N", 1));
        }
        if self.armour.is_some() {
            v.push(SignalSpec::new("armour_received", "N", 3));
        }
        v
    }

    fn set_input(&mut self, index: usize, input: &WindowInput) -> Result<(), String> {
        let name = self.inputs()[index].name.clone();
        match name.as_str() {
            "wave_elevation" => self.elevation = Some(input.clone()),
            "wave_pressure" => self.pressure = Some(input.clone()),
            "wave_factor" => {
                self.factor = Some(input.clone());
                self.factor_schedule = None;
            }
            "armour_force" => {
                if input
                    .value
                    .iter()
                    .chain(&input.slope)
                    .any(|v| !v.is_finite())
                {
                    return Err("armour_force is not finite".into());
                }
                self.armour_input = Some(input.clone());
            }
            "wall_displacement" => {
                let d = input.value[0];
                if !d.is_finite() {
                    return Err(format!("wall_displacement is not finite ({d})"));
                }
                self.displacement = d;
            }
            _ => unreachable!("inputs() lists only these"),
        }
        Ok(())
    }

    /// Subcycles across the window, the observer (if any) called after every step; once it
    /// returns false it is called no more, the window is finished and
    /// [`DemPartner::ended`] says so.
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        if !crate::engine::reached(self.sim.time(), t) {
            return Err(format!(
                "the engine stands at t = {} s, not at the window's start",
                self.sim.time()
            ));
        }
        if self.wave.is_some() && self.pressure.is_some() {
            self.loads = self.wave_loads(t, h)?;
        }
        if let (Some(particles), Some(input)) = (&self.armour, &self.armour_input) {
            // Held at its mean over the window (the master's course across it at mid-window).
            let f = input.at(0.5 * h);
            let mut forces = vec![[0.0; 3]; self.sim.state().x.len()];
            for (k, &i) in particles.iter().enumerate() {
                forces[i] = [f[3 * k], f[3 * k + 1], f[3 * k + 2]];
            }
            self.armour_loads = SurfaceLoad::held_forces("armour (the fluid's field)", &forces);
        }
        if (self.wave.is_some() && self.pressure.is_some()) || self.armour.is_some() {
            self.install_loads()?;
        }
        if let Some((index, point)) = self.wall_point() {
            let (w, _) = self.wall.expect("a wall point comes from a wall");
            let old = self.sim.wall_points()[index];
            let step: f64 = (0..3).map(|k| (point[k] - old[k]) * w.direction[k]).sum();
            // The wall jumps to its new place at the window's start: a jump of half a
            // particle radius is the whole range of a contact (engine::guard), which no
            // resolved exchange asks for; a partner too stiff for the window, or diverging,
            // does.
            let r_min = self
                .sim
                .state()
                .radius
                .iter()
                .map(|r| r.f64())
                .fold(f64::INFINITY, f64::min);
            if step.abs() > crate::engine::guard::STEP_DISPLACEMENT_LIMIT * r_min {
                return Err(format!(
                    "numerical instability at t = {t:.6e} s: the wall's displacement input moves it by {step:.3e} m in one window, more than {} of the smallest particle radius {r_min:.3e} m (the whole range of a contact); likely cause: a partner too stiff for the window of {h:.3e} s, or its own state diverging (shorten [cosim] window, or check the partner's parameters and internal step)",
                    crate::engine::guard::STEP_DISPLACEMENT_LIMIT
                ));
            }
            if step != 0.0 {
                let f = self.sim.wall_forces()[index];
                let along: f64 = (0..3).map(|k| f[k] * w.direction[k]).sum();
                self.wall_work -= along * step;
                self.sim
                    .set_wall_point(index, point)
                    .map_err(|e| e.to_string())?;
            }
        }
        let end = Until::Time(t + h);
        let observer = match self.observer.as_deref_mut() {
            Some(o) if !self.ended => Some(o),
            _ => None,
        };
        if advance_uninterrupted(&mut *self.sim, end, observer).map_err(|e| e.to_string())?
            == Advanced::Ended
        {
            // The rest of the window unobserved.
            self.ended = true;
            advance_uninterrupted(&mut *self.sim, end, None).map_err(|e| e.to_string())?;
        }
        // The outputs once, at the window's end (booked as the DEM's time, not the master's).
        self.outputs_now = Some(self.outputs_at(t + h));
        Ok(())
    }

    fn output(&self, index: usize) -> Vec<f64> {
        match &self.outputs_now {
            Some(o) => o[index].clone(),
            None => self.outputs_at(self.sim.time())[index].clone(),
        }
    }

    fn set_input_schedule(&mut self, index: usize, schedule: &Schedule) -> Result<bool, String> {
        if self.inputs()[index].name == "wave_factor" {
            self.factor_schedule = Some(schedule.clone());
            return Ok(true);
        }
        Ok(false)
    }

    fn can_save(&self) -> bool {
        true
    }

    fn save(&mut self) -> Result<(), String> {
        self.saved = Some((self.sim.snapshot(), self.displacement, self.wall_work));
        Ok(())
    }

    fn restore(&mut self) -> Result<(), String> {
        let (snap, d, work) = self.saved.clone().ok_or("no saved state")?;
        self.sim.restore(snap).map_err(|e| e.to_string())?;
        self.displacement = d;
        self.wall_work = work;
        self.outputs_now = None;
        if let Some((index, point)) = self.wall_point() {
            self.sim
                .set_wall_point(index, point)
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    }
}

impl<'o, T: Real + 'static> DemPartner<'o, T> {
    /// Lends the run's step observer (a study's) to the partner: it is called after every
    /// engine step of every window, until it asks to end.
    pub fn observe(&mut self, observer: &'o mut (dyn StepObserver<T> + 'o)) {
        self.observer = Some(observer);
    }

    /// Gives the lent observer back (for its [`StepObserver::finish`]).
    pub fn take_observer(&mut self) -> Option<&'o mut (dyn StepObserver<T> + 'o)> {
        self.observer.take()
    }

    /// Whether the observer asked the run to end (at the end of the window it asked in).
    pub fn ended(&self) -> bool {
        self.ended
    }
}

/// The built-in Goda wave as a partner: outputs `elevation` (m, 3: -h, 0, eta*), `pressure`
/// (Pa, 3: s(t) [p2, p1, 0]), `peak_pressure` (Pa, 3: [p2, p1, 0]) and `factor` ("1": s(t),
/// with its schedule) at every window's end.
pub struct GodaPartner {
    name: String,
    pressure: GodaPressure,
    schedule: Schedule,
    time: f64,
    saved: f64,
}

impl GodaPartner {
    /// Goda's `pressure` scaled by `schedule`, from `t0`.
    pub fn new(name: &str, pressure: GodaPressure, schedule: Schedule, t0: f64) -> Self {
        GodaPartner {
            name: name.into(),
            pressure,
            schedule,
            time: t0,
            saved: t0,
        }
    }
}

impl Partner for GodaPartner {
    fn name(&self) -> &str {
        &self.name
    }

    fn inputs(&self) -> Vec<SignalSpec> {
        Vec::new()
    }

    fn outputs(&self) -> Vec<SignalSpec> {
        vec![
            SignalSpec::new("elevation", "m", 3),
            SignalSpec::new("pressure", "Pa", 3),
            SignalSpec::new("peak_pressure", "Pa", 3),
            SignalSpec::new("factor", "1", 1),
        ]
    }

    fn output_schedule(&self, index: usize) -> Option<Schedule> {
        (index == 3).then(|| self.schedule.clone())
    }

    fn set_input(&mut self, _index: usize, _input: &WindowInput) -> Result<(), String> {
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        self.time = t + h;
        Ok(())
    }

    fn output(&self, index: usize) -> Vec<f64> {
        let (z, p) = self.pressure.profile_points();
        let s = self.schedule.eval(self.time);
        match index {
            0 => z.to_vec(),
            1 => p.iter().map(|v| s * v).collect(),
            2 => p.to_vec(),
            _ => vec![s],
        }
    }

    fn can_save(&self) -> bool {
        true
    }

    fn save(&mut self) -> Result<(), String> {
        self.saved = self.time;
        Ok(())
    }

    fn restore(&mut self) -> Result<(), String> {
        self.time = self.saved;
        Ok(())
    }
}

/// `goda = "name"` under `[cosim]`: the built-in Goda wave (the scene's `[wave]`) as a partner
/// of that name, registered in `cosim::registry`.
pub struct GodaModel;

impl super::registry::PartnerModel for GodaModel {
    fn key(&self) -> &'static str {
        "goda"
    }

    fn check(
        &self,
        text: &str,
        ctx: &super::registry::CheckContext,
    ) -> Result<Vec<String>, crate::loads::model::CheckError> {
        use crate::loads::model::{table_at, CheckError};
        let Some(name) = table_at::<String>(text, &["cosim", "goda"]).map_err(CheckError::Parse)?
        else {
            return Ok(Vec::new());
        };
        if !ctx.has_wave {
            return Err(CheckError::Check((
                "goda".into(),
                "needs the scene's [wave] table (which bodies the wave loads, its direction, the still water level)".into(),
            )));
        }
        Ok(vec![name])
    }

    fn build(
        &self,
        table: &toml::Value,
        ctx: &super::registry::BuildContext,
    ) -> Result<Vec<Box<dyn Partner>>, String> {
        let name: String = super::registry::typed(table, "goda")?;
        let w = ctx.wave.ok_or("goda needs [wave]")?;
        Ok(vec![Box::new(GodaPartner::new(
            &name,
            w.pressure.clone(),
            w.schedule.clone(),
            ctx.start_time,
        ))])
    }
}
