//! A run as a co-simulation master: the scene's `[cosim]` table made into partners (the DEM,
//! the built-in Goda wave, FMUs) and a [`Master`], advanced window by window between the
//! run's records, with every exchanged signal recorded per window in the NetCDF output.
//!
//! A run with the DEM, the built-in Goda wave and an OpenFOAM case restarts from a periodic
//! checkpoint (the fluid from its fields at that time, which it writes at every checkpoint's
//! time); one with FMUs does not (their states are not in the checkpoint) and is refused up
//! front. A study's step observer sees every DEM step inside the windows.

use super::RunError;
use crate::cosim::dem::{DemPartner, DemWall, DemWave};
use crate::cosim::registry::BuildContext;
use crate::cosim::{
    ArmourParticle, Connection, Extrapolation, Iteration, Master, Ordering, Partner, Shared,
};
use crate::engine::gpu::GpuReal;
use crate::engine::{guard, Simulator, StepObserver};
use crate::output::netcdf::{ExchangeSignal, NcWriter};
use crate::scene::cosim::{CosimSpec, DEM};
use crate::scene::Scene;
use crate::setup::Built;
use std::cell::{RefCell, RefMut};
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering as AtomicOrdering};

/// The master of a run and its DEM partner (the master steps it through a [`Shared`] handle;
/// the run reads its engine between windows through this one). `'o` is the run's step
/// observer's, lent to the DEM partner.
pub struct CosimRun<'o, T: GpuReal> {
    master: Master<'o>,
    dem: Rc<RefCell<DemPartner<'o, T>>>,
    window: f64,
}

fn setup(m: impl Into<String>) -> RunError {
    RunError::Options(format!("[cosim]: {}", m.into()))
}

/// Makes the partners and the master of `spec`, moving the engine and the run's step observer
/// (if any) into the DEM partner. FMU files are relative to the folder of `scene_file`.
pub fn build<'o, T: GpuReal>(
    scene: &Scene,
    built: &Built,
    spec: &CosimSpec,
    opts: &super::RunOptions,
    resumed: bool,
    sim: Box<dyn Simulator<T>>,
    observer: Option<&'o mut (dyn StepObserver<T> + 'o)>,
) -> Result<CosimRun<'o, T>, RunError> {
    let (scene_file, out, checkpoint_every) = (
        opts.scene_file.as_str(),
        opts.out.as_deref(),
        opts.checkpoint_every,
    );
    // A restart starts at its checkpoint's time.
    let t0 = sim.time();
    let wave_load = crate::loads::wave::wave_load(&scene.loads, &built.load_context())
        .map_err(|m| setup(format!("wave: {m}")))?;
    let wave_spec =
        crate::loads::wave::spec(&scene.loads).map_err(|m| setup(format!("wave: {m}")))?;
    let wave = match (wave_load, wave_spec) {
        (Some(w), Some(ws)) => Some((w, ws.swl)),
        _ => None,
    };
    let dem_wave = if spec.dem.wave {
        let (exposure, swl) = wave.clone().ok_or_else(|| setup("dem.wave needs [wave]"))?;
        Some(DemWave {
            exposure,
            swl,
            points: spec.dem.wave_points.unwrap_or(3),
            factor: spec.dem.wave_factor,
        })
    } else {
        None
    };
    let dem_wall = match &spec.dem.wall {
        Some(name) => {
            let index = scene
                .planes
                .iter()
                .position(|p| p.name.as_deref() == Some(name.as_str()))
                .ok_or_else(|| setup(format!("dem.wall: no plane is named \"{name}\"")))?;
            let n = scene.planes[index].normal;
            Some(DemWall {
                index,
                direction: spec.dem.wall_direction.unwrap_or([-n[0], -n[1], -n[2]]),
            })
        }
        None => None,
    };
    // The armour particles a fluid partner's field acts on: every loose body's but the
    // caisson wall's, at their positions now, z against the still water level.
    let armour = if spec.dem.armour {
        let lc = built.load_context();
        let level = wave
            .as_ref()
            .map(|(_, swl)| *swl)
            .or_else(|| {
                crate::loads::water::spec(&scene.loads)
                    .ok()
                    .flatten()
                    .map(|w| w.level)
            })
            .unwrap_or(0.0);
        let mut body_volume = vec![0.0; lc.body_names.len()];
        for (i, v) in lc.volume.iter().enumerate() {
            body_volume[lc.body[i]] += v;
        }
        let on = lc.acted_on(None, false);
        let st = sim.state();
        let particles: Vec<(usize, ArmourParticle)> = (0..on.len())
            .filter(|&i| on[i])
            .map(|i| {
                let x = st.x[i].map(|c| c.f64());
                (
                    i,
                    ArmourParticle {
                        x: [x[0], x[1], x[2] - level],
                        radius: lc.radius[i],
                        volume: lc.volume[i],
                        nominal_diameter: body_volume[lc.body[i]].cbrt(),
                    },
                )
            })
            .collect();
        Some(particles)
    } else {
        None
    };
    let mut dem = DemPartner::new(DEM, sim, dem_wave, dem_wall).map_err(setup)?;
    if let Some(a) = &armour {
        dem.take_armour_force(a.iter().map(|(i, _)| *i).collect());
    }
    let armour: Option<Vec<ArmourParticle>> =
        armour.map(|a| a.into_iter().map(|(_, p)| p).collect());
    if let Some(o) = observer {
        dem.observe(o);
    }
    let dem = Rc::new(RefCell::new(dem));
    let mut connections = Vec::new();
    for (k, c) in spec.connect.iter().enumerate() {
        let ((a, x), (b, y)) = c.ends().map_err(|m| setup(format!("connect[{k}]: {m}")))?;
        connections.push(Connection::new(&a, &x, &b, &y));
    }
    let folder = std::path::Path::new(scene_file)
        .parent()
        .map(|p| p.to_path_buf())
        .unwrap_or_default();
    let ctx = BuildContext {
        folder: &folder,
        out,
        window: spec.window,
        start_time: t0,
        end_time: scene.time.end,
        checkpoint_every,
        resumed,
        connections: &connections,
        wave: wave.as_ref().map(|(w, _)| w),
        armour: armour.as_deref(),
    };
    // The registered partner models' partners in their order (the fluid before the FMUs:
    // under Gauss-Seidel the DEM steps on their new outputs), the DEM last.
    let mut partners: Vec<Box<dyn Partner + 'o>> = Vec::new();
    for (model, table) in spec.partner_tables().map_err(|(_, m)| setup(m))? {
        for p in model.build(table, &ctx).map_err(setup)? {
            partners.push(p);
        }
    }
    partners.push(Box::new(Shared::new(&dem)));
    let ordering = match spec.ordering.as_str() {
        "jacobi" => Ordering::Jacobi,
        _ => Ordering::GaussSeidel,
    };
    let extrapolation = match spec.extrapolation.as_str() {
        "constant" => Extrapolation::Constant,
        _ => Extrapolation::Linear,
    };
    let mut master = Master::new(partners, &connections, spec.window, ordering, extrapolation)
        .map_err(|e| setup(e.to_string()))?;
    master.start_at(t0);
    if let Some(it) = &spec.iterate {
        master
            .iterate(Iteration {
                max: it.max,
                tol: it.tol,
                aitken: it.aitken,
                omega: it.omega,
            })
            .map_err(|e| setup(e.to_string()))?;
    }
    Ok(CosimRun {
        master,
        dem,
        window: spec.window,
    })
}

impl<'o, T: GpuReal> CosimRun<'o, T> {
    /// The engine inside the DEM partner, to read or change between windows.
    pub fn sim_mut(&mut self) -> RefMut<'_, dyn Simulator<T>> {
        RefMut::map(self.dem.borrow_mut(), |d| d.sim_mut())
    }

    /// Replaces the scene's own loads on the DEM partner's engine (the run's refresh at a
    /// record), keeping the partner's wave loads.
    pub fn set_scene_loads(
        &mut self,
        loads: Vec<crate::loads::SurfaceLoad>,
    ) -> Result<(), RunError> {
        self.dem
            .borrow_mut()
            .set_scene_loads(loads)
            .map_err(|m| RunError::Options(format!("the scene's loads: {m}")))
    }

    /// The work the partners did on the particles so far (the moved wall's) \[J\].
    pub fn coupled_work(&self) -> f64 {
        self.dem.borrow().wall_work()
    }

    /// The recorded signals for the NetCDF output: one per connection, then every partner
    /// output no connection takes (such as the DEM's `wave_force` or OpenFOAM's
    /// `patch_force`, for checks), with `to` "(not connected)".
    pub fn signals(&self) -> Vec<ExchangeSignal> {
        let mut v: Vec<ExchangeSignal> = self
            .master
            .links()
            .into_iter()
            .map(|(c, s)| ExchangeSignal {
                from: c.from,
                output: c.output,
                to: c.to,
                input: c.input,
                unit: s.unit,
                len: s.len,
            })
            .collect();
        for (p, s) in self.unconnected() {
            let partner = &self.master.partners()[p];
            let spec = &partner.outputs()[s];
            v.push(ExchangeSignal {
                from: partner.name().to_string(),
                output: spec.name.clone(),
                to: "(not connected)".into(),
                input: String::new(),
                unit: spec.unit.clone(),
                len: spec.len,
            });
        }
        v
    }

    /// The partners' outputs no connection takes, as (partner, output) indices.
    fn unconnected(&self) -> Vec<(usize, usize)> {
        let links = self.master.links();
        let mut v = Vec::new();
        for (p, partner) in self.master.partners().iter().enumerate() {
            for (s, spec) in partner.outputs().iter().enumerate() {
                if !links
                    .iter()
                    .any(|(c, _)| c.from == partner.name() && c.output == spec.name)
                {
                    v.push((p, s));
                }
            }
        }
        v
    }

    /// The recorded signals' values now, in the order of [`CosimRun::signals`] (before the
    /// first window: the partners' initial outputs).
    pub fn exchanged_now(&self) -> Vec<Vec<f64>> {
        let mut v = self.master.exchanged();
        for (p, s) in self.unconnected() {
            v.push(self.master.partners()[p].output(s));
        }
        v
    }

    /// Advances window by window to `t`, recording each window's exchanged values in `nc`
    /// (the observer, if lent, called after every DEM step); returns `Ok(false)` at the first
    /// window end after `stop` is set.
    pub fn advance_to(
        &mut self,
        t: f64,
        stop: &AtomicBool,
        nc: &mut Option<NcWriter>,
    ) -> Result<bool, RunError> {
        while !crate::engine::reached(self.master.time(), t) {
            if stop.load(AtomicOrdering::Relaxed) {
                return Ok(false);
            }
            let next = (self.master.time() + self.window).min(t);
            // A sliver left by rounding joins the window before it.
            let next = if t - next < 1e-9 * self.window {
                t
            } else {
                next
            };
            let r = self.master.run_to(next);
            r.map_err(|e| {
                let m = e.to_string();
                // A partner's instability (the DEM's detector, or an input it cannot resolve)
                // stops the run as one: outputs kept, its own exit status.
                if guard::is_instability_message(&m) {
                    RunError::PartnerUnstable(m)
                } else {
                    RunError::Options(m)
                }
            })?;
            if let Some(w) = nc.as_mut() {
                w.exchange(self.master.time(), self.exchanged_now())?;
            }
        }
        Ok(true)
    }

    /// Gives the step observer lent to the DEM partner back.
    pub fn take_observer(&mut self) -> Option<&'o mut (dyn StepObserver<T> + 'o)> {
        self.dem.borrow_mut().take_observer()
    }

    /// Whether a step observer asked the run to end (it ends at that window's end).
    pub fn ended(&self) -> bool {
        self.dem.borrow().ended()
    }

    /// Where the wall time went, the windows and (iterated coupling) the passes.
    pub fn cost(&self) -> crate::output::summary::CouplingCost {
        let (p, m) = self.master.cost();
        let names = self.master.partners().iter().map(|q| q.name().to_string());
        crate::output::summary::CouplingCost {
            windows: self.master.windows(),
            passes: self.master.iterations(),
            partner_seconds: names.zip(p).collect(),
            master_seconds: m,
        }
    }
}
