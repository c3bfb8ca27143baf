//! The CPU engine's snapshot: its arrays copied into [`Snapshot`] and restored from it, with
//! every length checked (a damaged or edited checkpoint is an error, not a panic).

use super::super::snapshot::{BondSnap, Snapshot};
use super::super::state::BondState;
use super::grid::NeighbourList;
use super::Engine;
use crate::real::Real;

impl<T: Real> Engine<T> {
    /// The complete mutable state (the loads included).
    pub(crate) fn cpu_snapshot(&self) -> Snapshot<T> {
        let b = &self.bonds.state;
        let g = &self.grid;
        let c = &self.clumps;
        Snapshot {
            precision: T::NAME.to_string(),
            x: self.p.x.clone(),
            v: self.p.v.clone(),
            w: self.p.w.clone(),
            f_ext: self.p.f_ext.clone(),
            loads: self.loads.clone(),
            bonds: BondSnap {
                q_e: b.iter().map(|s| s.q_e).collect(),
                q_sp: b.iter().map(|s| s.q_sp).collect(),
                q_sy: b.iter().map(|s| s.q_sy).collect(),
                q_tmax: b.iter().map(|s| s.q_tmax).collect(),
                rate_max: b.iter().map(|s| s.rate_max).collect(),
                status: b.iter().map(|s| s.status).collect(),
            },
            grid_pairs: g.pairs.clone(),
            grid_xi: g.xi.clone(),
            grid_x_ref: g.x_ref.clone(),
            grid_skin: g.skin,
            grid_max_disp2: g.max_disp2,
            grid_built: g.is_built(),
            wall_xi: self.wall_xi.clone(),
            clump_x: c.x.clone(),
            clump_v: c.v.clone(),
            clump_q: c.q.clone(),
            clump_l: c.l.clone(),
            clump_w: c.w.clone(),
            clump_released_at: c.released_at.clone(),
            time: self.time,
            dt_drift: self.dt_drift,
            dt_last: self.dt_last,
            dt_limit: self.dt_limit,
            external_work: self.external_work,
            external_forces_set: self.external_forces_set,
            stats: self.stats.clone(),
            topology_changed: self.topology_changed,
            n_failed: self.n_failed,
            n_broken: self.n_broken,
            v_max: self.v_max,
        }
    }

    /// Restores a snapshot taken from an engine built from the same model.
    pub(crate) fn cpu_restore(&mut self, s: Snapshot<T>) -> Result<(), String> {
        if s.precision != T::NAME {
            return Err(format!(
                "the checkpoint is {}, the engine {}",
                s.precision,
                T::NAME
            ));
        }
        if s.x.len() != self.p.len()
            || s.bonds.status.len() != self.bonds.len()
            || s.clump_x.len() != self.clumps.len()
        {
            return Err(
                "the checkpoint does not match the scene (particle, bond or clump counts differ)"
                    .into(),
            );
        }
        // Every array its length (a damaged or edited checkpoint is an error, not a panic).
        let (n, nb, nc) = (self.p.len(), self.bonds.len(), self.clumps.len());
        let b = &s.bonds;
        let lengths = [
            ("v", s.v.len(), n),
            ("w", s.w.len(), n),
            ("f_ext", s.f_ext.len(), n),
            ("bonds.q_e", b.q_e.len(), nb),
            ("bonds.q_sp", b.q_sp.len(), nb),
            ("bonds.q_sy", b.q_sy.len(), nb),
            ("bonds.q_tmax", b.q_tmax.len(), nb),
            ("bonds.rate_max", b.rate_max.len(), nb),
            ("grid_xi", s.grid_xi.len(), s.grid_pairs.len()),
            ("wall_xi", s.wall_xi.len(), self.wall_xi.len()),
            ("clump_v", s.clump_v.len(), nc),
            ("clump_q", s.clump_q.len(), nc),
            ("clump_l", s.clump_l.len(), nc),
            ("clump_w", s.clump_w.len(), nc),
        ];
        for (name, got, want) in lengths {
            if got != want {
                return Err(format!(
                    "the checkpoint's {name} has {got} entries, the scene needs {want}"
                ));
            }
        }
        if !(s.grid_x_ref.is_empty() || s.grid_x_ref.len() == n) {
            return Err(format!(
                "the checkpoint's grid_x_ref has {} entries, the scene needs {n} (or none)",
                s.grid_x_ref.len()
            ));
        }
        if let Some(&(i, j)) = s
            .grid_pairs
            .iter()
            .find(|&&(i, j)| i as usize >= n || j as usize >= n)
        {
            return Err(format!(
                "the checkpoint's neighbour list names particle {} of {n}",
                i.max(j)
            ));
        }
        if s.clump_released_at.len() > nc {
            return Err("the checkpoint has release times of more clumps than the scene".into());
        }
        if !(s.time.is_finite() && s.time >= 0.0 && s.dt_drift.f64().is_finite()) {
            return Err(format!(
                "the checkpoint's time ({}) or last step is not a finite time",
                s.time
            ));
        }
        self.p.x = s.x;
        self.p.v = s.v;
        self.p.w = s.w;
        self.p.f_ext = s.f_ext;
        self.loads = s.loads;
        // The applied force is recomputed every step when loads exist, else it is f_ext.
        self.p.f_app = self.p.f_ext.clone();
        for (k, st) in self.bonds.state.iter_mut().enumerate() {
            *st = BondState {
                q_e: s.bonds.q_e[k],
                q_sp: s.bonds.q_sp[k],
                q_sy: s.bonds.q_sy[k],
                q_tmax: s.bonds.q_tmax[k],
                rate_max: s.bonds.rate_max[k],
                status: s.bonds.status[k],
            };
        }
        let mut g = NeighbourList::new(self.grid.skin_factor);
        g.restore(
            s.grid_pairs,
            s.grid_xi,
            s.grid_x_ref,
            s.grid_skin,
            s.grid_max_disp2,
            s.grid_built,
            self.p.len(),
        );
        self.grid = g;
        self.wall_xi = s.wall_xi;
        self.clumps.x = s.clump_x;
        self.clumps.v = s.clump_v;
        self.clumps.q = s.clump_q;
        self.clumps.l = s.clump_l;
        self.clumps.w = s.clump_w;
        // The members' mass and clump index follow the checkpoint's release state (the bonds'
        // dormant bits came with their status above).
        let mut released = s.clump_released_at;
        released.resize(self.clumps.len(), None);
        let mut changed = false;
        for (k, at) in released.into_iter().enumerate() {
            match (self.clumps.released_at[k].is_some(), at.is_some()) {
                (false, true) => super::release::make_deformable(self, k, false),
                (true, false) => super::release::make_rigid(self, k),
                _ => continue,
            }
            self.clumps.released_at[k] = at;
            changed = true;
        }
        if changed {
            // The checkpoint's own topology flag stands (a rebuild here would part the runs).
            super::release::update_hertz_time(self);
        }
        self.time = s.time;
        self.dt_drift = s.dt_drift;
        self.dt_last = s.dt_last;
        self.dt_limit = s.dt_limit;
        self.external_work = s.external_work;
        self.external_forces_set = s.external_forces_set;
        self.stats = s.stats;
        self.topology_changed = s.topology_changed;
        self.n_failed = s.n_failed;
        self.n_broken = s.n_broken;
        self.v_max = s.v_max;
        Ok(())
    }
}
