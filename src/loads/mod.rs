//! External loads the engine evaluates inside its step loop, at every step, from the time and
//! the particles' current positions (not held per window by the driver).
//!
//! A [`SurfaceLoad`] is a pressure p(z) times a time factor s(t), acting along a fixed
//! direction on a tributary area per particle: f_i = s(t) p(z_i) A_i d. The areas say which
//! particles the load reaches and how much: [`shadow_areas`] gives each particle the part of the
//! structure's silhouette (seen from upstream, against `d`) where it is the first particle hit,
//! so particles shielded by others get nothing. A constant force on a body is the same load
//! with a constant "pressure" |F| and areas that are the particles' mass shares
//! ([`SurfaceLoad::constant_force`]). The CPU backend evaluates [`SurfaceLoad::force`]; the GPU
//! kernel `apply_loads` evaluates the same piecewise-linear tables operation by operation.
//!
//! The areas are fixed when the load is made: a block that turns far from its start keeps the
//! exposure of its start. A driver that needs the exposure of the current positions makes the
//! load again from the state and replaces it between windows.

pub mod model;
pub mod morison;
pub mod water;
pub mod wave;

/// The load models, each registered by one line (see [`model`] and the README's "Adding a load
/// model"): the scene reads the table each names.
pub static MODELS: &[&dyn model::LoadModel] = &[&wave::GodaWave, &water::Water, &morison::Morison];

/// A piecewise-linear function of one coordinate, constant beyond its first and last points.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Table {
    /// Abscissae, strictly increasing.
    pub x: Vec<f64>,
    /// Values.
    pub y: Vec<f64>,
}

impl Table {
    /// A constant.
    pub fn constant(v: f64) -> Self {
        Table {
            x: vec![0.0],
            y: vec![v],
        }
    }

    /// Checks the table: at least one point, as many values as abscissae, all finite, the
    /// abscissae strictly increasing. `what` names the table in the message.
    pub fn check(&self, what: &str) -> Result<(), String> {
        if self.x.is_empty() || self.x.len() != self.y.len() {
            return Err(format!(
                "{what}: needs at least one point and as many values as abscissae (got {} and {})",
                self.x.len(),
                self.y.len()
            ));
        }
        if self.x.iter().chain(&self.y).any(|v| !v.is_finite()) {
            return Err(format!("{what}: every point must be finite"));
        }
        if self.x.windows(2).any(|w| w[1] <= w[0]) {
            return Err(format!("{what}: abscissae must increase strictly"));
        }
        Ok(())
    }

    /// The value at `s`.
    pub fn eval(&self, s: f64) -> f64 {
        table_eval(&self.x, &self.y, s)
    }
}

/// Piecewise-linear interpolation in (xs, ys), constant beyond the ends. The GPU kernel's
/// `table_eval` is this function operation by operation.
pub fn table_eval(xs: &[f64], ys: &[f64], s: f64) -> f64 {
    let n = xs.len();
    if s <= xs[0] {
        return ys[0];
    }
    if s >= xs[n - 1] {
        return ys[n - 1];
    }
    let mut k = 1;
    while xs[k] < s {
        k += 1;
    }
    let w = (s - xs[k - 1]) / (xs[k] - xs[k - 1]);
    ys[k - 1] + w * (ys[k] - ys[k - 1])
}

/// A time factor s(t): a table over time, repeated with `period` when it is given (t taken
/// modulo the period).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Schedule {
    /// The factor over time.
    pub table: Table,
    /// Repeat period \[s\] (None: not repeated).
    pub period: Option<f64>,
    /// When the load begins \[s\]: before it the factor is 0, from it the table (and a flow
    /// load's wave) is read on the load's own clock, t - `start`. Default 0. (A breakwater's
    /// blocks settle, deformable, under gravity and buoyancy before the wave's loads start.)
    #[serde(default)]
    pub start: f64,
}

impl Schedule {
    /// A factor of one at all times.
    pub fn steady() -> Self {
        Schedule {
            table: Table::constant(1.0),
            period: None,
            start: 0.0,
        }
    }

    /// The load's own time at time `t`: t - `start` (what a flow load's wave is read at).
    pub fn local_time(&self, t: f64) -> f64 {
        t - self.start
    }

    /// The factor at time `t`: 0 before `start`, then the table on the load's own clock.
    pub fn eval(&self, t: f64) -> f64 {
        let tl = self.local_time(t);
        if tl < 0.0 {
            return 0.0;
        }
        self.table
            .eval(schedule_time(tl, self.period.unwrap_or(0.0)))
    }
}

/// The time at which a schedule of `period` is read (t mod period; t itself for period 0).
pub fn schedule_time(t: f64, period: f64) -> f64 {
    if period > 0.0 {
        t - (t / period).floor() * period
    } else {
        t
    }
}

/// A pressure profile over height, scaled in time, acting along a direction on tributary areas.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SurfaceLoad {
    /// A name for reports.
    pub name: String,
    /// The direction the load pushes (unit vector).
    pub direction: [f64; 3],
    /// Pressure \[Pa\] over height z \[m\].
    pub profile: Table,
    /// Time factor.
    pub schedule: Schedule,
    /// Tributary area per particle \[m^2\] (0: not reached by the load). For a flow load, the
    /// drag area.
    pub area: Vec<f64>,
    /// A flow load (the Morison force of a wave's kinematics, [`FlowTerms`]) instead of a
    /// pressure: then `profile` is unused, `direction` is the wave's horizontal direction and
    /// `schedule` a factor on the water's velocity and acceleration (a ramp-in).
    #[serde(default)]
    pub flow: Option<FlowTerms>,
}

/// The terms of a flow load: a linear wave before a wall and the Morison force it exerts on
/// each particle below the water's surface (`physics::waves`).
///
/// For particle i at x_i with velocity v_i at time t: s = x_i . d (d the wave's horizontal
/// direction) and z = z_i - `level`; if z is above the elevation f(t) eta(s, t) the particle is dry
/// and takes nothing. Else the water's velocity u_w = gamma_i f(t) (u d + w e_z) and
/// acceleration a_w = gamma_i f(t) (du/dt d + dw/dt e_z) at (s, z, t) (gamma_i the particle's
/// `attenuation`, f(t) the schedule) give the Morison force
/// 0.5 rho C_D A_i |u_w - v_i| (u_w - v_i) + rho C_M V_i a_w. The hydrostatic part (buoyancy)
/// is `[water]`'s, not this load's. The GPU kernel `apply_loads` evaluates the same operations
/// (sin, cos and exp in software in f64).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FlowTerms {
    /// The wave (its `wall_x` along `direction`): its linear kinematics unless `stream` is
    /// set.
    pub wave: crate::physics::waves::LinearWave,
    /// The same wave by stream function theory (`[morison] theory = "stream_function"`):
    /// where set, its elevation and kinematics are used instead of the linear wave's.
    #[serde(default)]
    pub stream: Option<crate::physics::stream_function::StreamFunctionWave>,
    /// The still water level's z \[m\].
    pub level: f64,
    /// Water density \[kg/m^3\].
    pub rho: f64,
    /// Drag coefficient C_D.
    pub c_d: f64,
    /// Inertia coefficient C_M.
    pub c_m: f64,
    /// Per particle: its volume for the inertia term \[m^3\].
    pub volume: Vec<f64>,
    /// Per particle: the factor on the water's velocity and acceleration where it stands
    /// (the attenuation through the armour; 1 in the free stream).
    pub attenuation: Vec<f64>,
}

impl FlowTerms {
    /// The force \[N\] on particle `i` at `x` moving at `v` at time `t`, the water's kinematics
    /// times `factor` (the schedule's value), for the wave's horizontal `direction`.
    // The arguments are the load's and the particle's: the CPU's load pass calls it per
    // particle without building a struct.
    #[allow(clippy::too_many_arguments)]
    pub fn force(
        &self,
        direction: [f64; 3],
        factor: f64,
        area: f64,
        i: usize,
        x: [f64; 3],
        v: [f64; 3],
        t: f64,
    ) -> [f64; 3] {
        let s = x[0] * direction[0] + x[1] * direction[1];
        let z = x[2] - self.level;
        let (eta, k) = match &self.stream {
            Some(w) => w.at(s, z, t),
            None => self.wave.at(s, z, t),
        };
        // The surface rises with the kinematics' ramp: still water (eta = 0) before the wave.
        if z > factor * eta {
            return [0.0; 3];
        }
        let g = self.attenuation[i] * factor;
        let u_w = [g * k.u * direction[0], g * k.u * direction[1], g * k.w];
        let a_w = [
            g * k.du_dt * direction[0],
            g * k.du_dt * direction[1],
            g * k.dw_dt,
        ];
        crate::physics::waves::morison_force(
            self.rho,
            self.c_d,
            self.c_m,
            area,
            self.volume[i],
            [u_w[0] - v[0], u_w[1] - v[1], u_w[2] - v[2]],
            a_w,
        )
    }

    /// Checks the terms against `n` particles; `what` names the load in the message.
    pub fn check(&self, n: usize, what: &str) -> Result<(), String> {
        if self.volume.len() != n || self.attenuation.len() != n {
            return Err(format!(
                "{what}: {} volumes and {} attenuations for {n} particles",
                self.volume.len(),
                self.attenuation.len()
            ));
        }
        if self
            .volume
            .iter()
            .chain(&self.attenuation)
            .any(|v| !v.is_finite() || *v < 0.0)
        {
            return Err(format!(
                "{what}: volumes and attenuations must be finite and not negative"
            ));
        }
        for (name, v) in [("rho", self.rho), ("c_d", self.c_d), ("c_m", self.c_m)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!(
                    "{what}: {name} must be finite and not negative (got {v})"
                ));
            }
        }
        if !self.level.is_finite() {
            return Err(format!("{what}: the level must be finite"));
        }
        Ok(())
    }
}

impl SurfaceLoad {
    /// A constant force `force` \[N\] on the particles with positive `weight`, shared in
    /// proportion to it (a body's masses give a uniform acceleration F / M).
    pub fn constant_force(name: &str, force: [f64; 3], weight: &[f64]) -> Self {
        let mag = (force[0] * force[0] + force[1] * force[1] + force[2] * force[2]).sqrt();
        let total: f64 = weight.iter().filter(|w| **w > 0.0).sum();
        let direction = if mag > 0.0 {
            force.map(|f| f / mag)
        } else {
            [0.0, 0.0, 1.0]
        };
        SurfaceLoad {
            name: name.into(),
            direction,
            profile: Table::constant(mag),
            schedule: Schedule::steady(),
            area: weight
                .iter()
                .map(|&w| {
                    if w > 0.0 && total > 0.0 {
                        w / total
                    } else {
                        0.0
                    }
                })
                .collect(),
            flow: None,
        }
    }

    /// A force per particle held as it is (`forces[i]` \[N\] on particle i): one load per
    /// axis direction that some particle's force has a part along (up to six), each with a
    /// unit "pressure" and the force's part along it as the particle's "area", so both
    /// backends apply it as any load. (A co-simulation partner's force field, held over a
    /// window.)
    pub fn held_forces(name: &str, forces: &[[f64; 3]]) -> Vec<Self> {
        let mut loads = Vec::new();
        for k in 0..3 {
            for sign in [1.0, -1.0] {
                let area: Vec<f64> = forces.iter().map(|f| (sign * f[k]).max(0.0)).collect();
                if area.iter().all(|a| *a == 0.0) {
                    continue;
                }
                let mut direction = [0.0; 3];
                direction[k] = sign;
                loads.push(SurfaceLoad {
                    name: format!(
                        "{name} {}{}",
                        if sign > 0.0 { "+" } else { "-" },
                        ["x", "y", "z"][k]
                    ),
                    direction,
                    profile: Table::constant(1.0),
                    schedule: Schedule::steady(),
                    area,
                    flow: None,
                });
            }
        }
        loads
    }

    /// Checks the load against a model of `n` particles; `what` names it in the message.
    pub fn check(&self, n: usize, what: &str) -> Result<(), String> {
        if self.area.len() != n {
            return Err(format!(
                "{what}: {} areas for {n} particles (one per particle needed)",
                self.area.len()
            ));
        }
        if self.area.iter().any(|a| !a.is_finite() || *a < 0.0) {
            return Err(format!("{what}: areas must be finite and not negative"));
        }
        let d = self.direction;
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if !len.is_finite() || (len - 1.0).abs() > 1e-9 {
            return Err(format!(
                "{what}: direction must be a unit vector (length {len})"
            ));
        }
        if let Some(f) = &self.flow {
            f.check(n, what)?;
            if d[2] != 0.0 {
                return Err(format!(
                    "{what}: a flow load's direction must be horizontal"
                ));
            }
        } else {
            self.profile.check(&format!("{what}: profile"))?;
        }
        self.schedule.table.check(&format!("{what}: schedule"))?;
        if let Some(p) = self.schedule.period {
            if !(p.is_finite() && p > 0.0) {
                return Err(format!(
                    "{what}: schedule period must be positive (got {p})"
                ));
            }
        }
        Ok(())
    }

    /// The force \[N\] on a particle of tributary area `area` at height `z` at time `t` (a
    /// pressure load; a flow load's is [`FlowTerms::force`]).
    pub fn force(&self, t: f64, z: f64, area: f64) -> [f64; 3] {
        let p = self.schedule.eval(t) * self.profile.eval(z) * area;
        self.direction.map(|d| d * p)
    }
}

/// Tributary areas of a pressure arriving along `direction` (unit vector): the plane
/// perpendicular to it is divided into square cells of side `cell`; each cell whose centre lies
/// inside a particle's projected disc goes to the particle whose surface it meets first coming
/// from upstream (smallest x . d - sqrt(r^2 - rho^2)), and adds cell^2 to that particle's area if
/// `loaded` says the load reaches it. Particles behind others, and unloaded particles that
/// shield loaded ones, take nothing. The areas add up to the silhouette of all particles (loaded
/// ones' share), to within the cells cut by its outline.
pub fn shadow_areas(
    x: &[[f64; 3]],
    radius: &[f64],
    loaded: &[bool],
    direction: [f64; 3],
    cell: f64,
) -> Vec<f64> {
    shadow_areas_in_groups(x, radius, loaded, &vec![0; x.len()], direction, cell)
}

/// [`shadow_areas`] with the particles in `group`s that do not shield each other: each group
/// has its own silhouette (a porous layer in front of a wall: the layer's particles share one
/// group, the wall's another, and the wall's pressure reaches it through the layer).
pub fn shadow_areas_in_groups(
    x: &[[f64; 3]],
    radius: &[f64],
    loaded: &[bool],
    group: &[usize],
    direction: [f64; 3],
    cell: f64,
) -> Vec<f64> {
    let d = direction;
    // An orthonormal frame (e1, e2) of the plane perpendicular to d.
    let a = if d[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let e1 = normalise(crate::real::cross(d, a));
    let e2 = crate::real::cross(d, e1);
    let dot = |u: [f64; 3], v: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let mut first: std::collections::HashMap<(usize, i64, i64), (f64, usize)> = Default::default();
    for (i, (&xi, &r)) in x.iter().zip(radius).enumerate() {
        let (u, v, s) = (dot(xi, e1), dot(xi, e2), dot(xi, d));
        let (u0, u1) = (
            ((u - r) / cell).floor() as i64,
            ((u + r) / cell).ceil() as i64,
        );
        let (v0, v1) = (
            ((v - r) / cell).floor() as i64,
            ((v + r) / cell).ceil() as i64,
        );
        for cu in u0..=u1 {
            for cv in v0..=v1 {
                let (pu, pv) = ((cu as f64 + 0.5) * cell - u, (cv as f64 + 0.5) * cell - v);
                let rho2 = pu * pu + pv * pv;
                if rho2 >= r * r {
                    continue;
                }
                let depth = s - (r * r - rho2).sqrt();
                let e = first
                    .entry((group[i], cu, cv))
                    .or_insert((f64::INFINITY, usize::MAX));
                // Ties go to the lower index, so the result never depends on hash order.
                if depth < e.0 || (depth == e.0 && i < e.1) {
                    *e = (depth, i);
                }
            }
        }
    }
    let mut area = vec![0.0; x.len()];
    for (_, (_, i)) in first {
        if loaded[i] {
            area[i] += cell * cell;
        }
    }
    area
}

fn normalise(v: [f64; 3]) -> [f64; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|c| c / l)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_interpolates_and_holds_its_ends() {
        let t = Table {
            x: vec![0.0, 1.0, 3.0],
            y: vec![2.0, 4.0, 0.0],
        };
        assert_eq!(t.eval(-1.0), 2.0);
        assert_eq!(t.eval(0.5), 3.0);
        assert_eq!(t.eval(2.0), 2.0);
        assert_eq!(t.eval(9.0), 0.0);
        assert!(t.check("t").is_ok());
        let bad = Table {
            x: vec![0.0, 0.0],
            y: vec![1.0, 2.0],
        };
        assert!(bad.check("t").unwrap_err().contains("increase"));
    }

    #[test]
    fn periodic_schedule_repeats() {
        let s = Schedule {
            table: Table {
                x: vec![0.0, 1.0, 5.0],
                y: vec![0.0, 1.0, 0.0],
            },
            period: Some(5.0),
            start: 0.0,
        };
        assert_eq!(s.eval(0.5), 0.5);
        assert!((s.eval(10.5) - 0.5).abs() < 1e-12);
        assert!((s.eval(8.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn a_schedule_with_a_start_is_off_before_it_and_shifted_after() {
        let s0 = Schedule {
            table: Table {
                x: vec![0.0, 1.0, 5.0],
                y: vec![0.5, 1.0, 0.0],
            },
            period: Some(5.0),
            start: 0.0,
        };
        let s = Schedule {
            start: 2.0,
            ..s0.clone()
        };
        // Off before the start, even where the table's first value is not 0.
        assert_eq!(s.eval(1.999), 0.0);
        assert_eq!(s.eval(-3.0), 0.0);
        for t in [2.0, 2.5, 3.0, 6.9, 13.25] {
            assert_eq!(s.eval(t), s0.eval(t - 2.0), "t = {t}");
        }
        assert_eq!(s.local_time(2.5), 0.5);
    }

    #[test]
    fn a_particle_behind_another_is_shielded() {
        // Two equal spheres in a row along x, the load pushing along +x: the front one (smaller
        // x) takes the whole disc, the one behind nothing; a third beside them takes its own.
        let x = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 3.0, 0.0]];
        let r = [0.5; 3];
        let a = shadow_areas(&x, &r, &[true; 3], [1.0, 0.0, 0.0], 0.01);
        let disc = std::f64::consts::PI * 0.25;
        assert!((a[0] - disc).abs() < 0.01 * disc, "{a:?}");
        assert_eq!(a[1], 0.0);
        assert!((a[2] - disc).abs() < 0.01 * disc, "{a:?}");
        // An unloaded particle still shields.
        let a = shadow_areas(&x, &r, &[false, true, true], [1.0, 0.0, 0.0], 0.01);
        assert_eq!(a[0], 0.0);
        assert_eq!(a[1], 0.0);
    }

    #[test]
    fn held_forces_apply_each_particles_own_force() {
        let f = [[3.0, 0.0, -4.0], [-1.0, 0.0, 0.0], [0.0; 3]];
        let loads = SurfaceLoad::held_forces("f", &f);
        assert_eq!(loads.len(), 3, "+x, -x, -z");
        for (i, want) in f.iter().enumerate() {
            let mut got = [0.0; 3];
            for l in &loads {
                assert!(l.check(3, "f").is_ok());
                let p = l.force(5.0, 17.0, l.area[i]);
                for k in 0..3 {
                    got[k] += p[k];
                }
            }
            assert_eq!(got, *want);
        }
    }

    #[test]
    fn constant_force_shares_by_weight() {
        let l = SurfaceLoad::constant_force("f", [3.0, 0.0, 4.0], &[1.0, 3.0, 0.0]);
        assert!(l.check(3, "f").is_ok());
        let f = l.force(7.0, -2.0, l.area[1]);
        assert!((f[0] - 2.25).abs() < 1e-12 && (f[2] - 3.0).abs() < 1e-12);
        assert_eq!(l.area[2], 0.0);
    }
}
