//! The damage curve: a breakwater scene's response over the wave height, times realisations.
//!
//! For each height H the scene's waves are set to it (the Morison load's `height` and Goda's
//! `hd`, the period and depth as the scene has them) and its realisations are packed and run
//! (`studies::breakwater::realisation`). Per height, over all blocks of all realisations, the
//! share of blocks that
//! - **rock**: their rotation about the breakwater's axis swings over at least
//!   `2 rocking_deg` (half its range at least `rocking_deg`, default 0.5 degrees);
//! - are **displaced**: their centre moved at least `displaced_dn` D_n (default 0.1 D_n);
//! - are **cracked**: at least one bond failed under the wave (not in the settling before it);
//! - are **broken**: split into two or more pieces of at least 10 % of their particles;
//!
//! and the caisson wall's failed bonds under the wave (mean) and the share of realisations where
//! it cracked. The paper's section 5 phenomena, counted as `studies::breakwater` puts failures
//! down to their causes: the share of blocks that **drop onto another and crack** (Fig. 10) and
//! the share of realisations in which **the wall cracks while a block strikes it** (a block
//! rocking or thrown against it, Fig. 11), and the impacts per realisation (block on block,
//! block on the wall).
//! On the axis, the stability number N_s = H / (Delta D_n) with Delta = rho_c / rho_w - 1 and
//! D_n = V^(1/3) the block's nominal diameter (Hudson; van der Meer).
//!
//! **The control.** Each realisation is first run without its wave ([`control_scene`]: the
//! same packing, water and settling, no `[wave]` or `[morison]` load), the curve's H = 0 row.
//! A packed slope can slump under its own weight and buoyancy alone (a block displaced,
//! cracked or split in the control after the settling second: [`stands_without_the_wave`]);
//! such a realisation's damage is not the wave's at any height, so it is left out of the curve
//! (and its heights are not run) and counted as excluded, as a physical model test rebuilds a
//! slope that fails before its waves.

use super::breakwater::{BlockRecord, Realisation, CAUSE_DROPPING};
use crate::scene::Scene;

/// The thresholds of the damage classes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thresholds {
    /// Half the range of the rotation about the axis that counts as rocking \[deg\].
    pub rocking_deg: f64,
    /// The displacement that counts as displaced, in D_n.
    pub displaced_dn: f64,
}

impl Thresholds {
    /// Whether a block is displaced: its centre moved at least `displaced_dn` D_n (`dn` \[m\]).
    pub fn displaced(&self, b: &BlockRecord, dn: f64) -> bool {
        b.max_displacement >= self.displaced_dn * dn
    }

    /// Whether a block rocks: half the range of its rotation about the axis at least
    /// `rocking_deg`.
    pub fn rocking(&self, b: &BlockRecord) -> bool {
        b.rocking_deg >= self.rocking_deg
    }
}

impl Default for Thresholds {
    fn default() -> Self {
        Thresholds {
            rocking_deg: 0.5,
            displaced_dn: 0.1,
        }
    }
}

/// One height's row of the curve.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct HeightRow {
    /// Wave height H \[m\].
    pub height: f64,
    /// Stability number H / (Delta D_n).
    pub stability_number: f64,
    /// Realisations in the row (those that stand without the wave, where the controls ran).
    pub realisations: usize,
    /// Realisations left out: their slope did not stand in the control (the same at every
    /// height).
    pub excluded: usize,
    /// Blocks over all realisations.
    pub blocks: usize,
    /// Share of blocks rocking.
    pub rocking: f64,
    /// Share of blocks displaced.
    pub displaced: f64,
    /// Share of blocks cracked.
    pub cracked: f64,
    /// Share of blocks broken.
    pub broken: f64,
    /// The wall's failed bonds, mean over the realisations.
    pub wall_failed_bonds: f64,
    /// Share of realisations in which the wall cracked.
    pub wall_cracked: f64,
    /// Share of blocks with bonds failed while dropping onto a block (Fig. 10).
    pub dropping: f64,
    /// Share of realisations in which the wall's bonds failed while a block struck it (Fig. 11).
    pub wall_cracked_by_block: f64,
    /// Impacts of a block on a block per realisation, mean.
    pub block_impacts: f64,
    /// Impacts of a block on the caisson wall per realisation, mean.
    pub wall_impacts: f64,
    /// The largest block displacement, mean over the realisations \[m\].
    pub max_displacement: f64,
    /// The largest rocking amplitude, mean over the realisations \[deg\].
    pub max_rocking_deg: f64,
}

/// The stability number H / (Delta D_n) of a block of density `rho_c` and nominal diameter
/// `dn` in water of density `rho_w`.
pub fn stability_number(height: f64, rho_c: f64, rho_w: f64, dn: f64) -> f64 {
    height / ((rho_c / rho_w - 1.0) * dn)
}

/// The scene with its waves of height `height`: `[morison] height` and `[wave.goda] hd` (the
/// tables it has; an error if it has neither).
pub fn scene_at_height(s: &Scene, height: f64) -> Result<Scene, String> {
    let mut s = s.clone();
    let mut set = 0;
    for t in &mut s.loads {
        let table = t.model.table();
        let v = match (table, &mut t.value) {
            ("morison", toml::Value::Table(m)) => Some(m),
            ("wave", toml::Value::Table(w)) => match w.get_mut("goda") {
                Some(toml::Value::Table(g)) => Some(g),
                _ => None,
            },
            _ => None,
        };
        if let Some(m) = v {
            let key = if table == "morison" { "height" } else { "hd" };
            m.insert(key.into(), toml::Value::Float(height));
            set += 1;
        }
    }
    if set == 0 {
        return Err("the scene has no [morison] or [wave.goda] table to set the height of".into());
    }
    Ok(s)
}

/// The scene without its wave: its `[wave]` and `[morison]` loads taken out (the water, the
/// packing, the settling and the run's length kept); the curve's control, H = 0.
pub fn control_scene(s: &Scene) -> Scene {
    let mut c = s.clone();
    c.loads.retain(|t| {
        let table = t.model.table();
        table != crate::loads::wave::TABLE && table != crate::loads::morison::TABLE
    });
    c.title = format!("control (no wave): {}", s.title);
    c
}

/// Whether a realisation's slope stands without the wave: in its control no block is displaced
/// (at least `th.displaced_dn` D_n), cracked after the settling second, or split. Err says
/// which blocks did not and how.
pub fn stands_without_the_wave(control: &Outcome, dn: f64, th: Thresholds) -> Result<(), String> {
    let mut why: Vec<String> = control
        .blocks
        .iter()
        .filter_map(|b| {
            let mut w = Vec::new();
            if th.displaced(b, dn) {
                w.push(format!("moved {:.3} m", b.max_displacement));
            }
            // The settling's failures are every run's; those after it would be put down to
            // the wave.
            let cracked = b.failed_after_settling();
            if cracked > 0 {
                w.push(format!("{cracked} bonds failed after the settling"));
            }
            (!w.is_empty()).then(|| format!("{} {}", b.name, w.join(", ")))
        })
        .collect();
    let blocks = why.len();
    if control.split > 0 {
        why.push(format!("{} block(s) split", control.split));
    }
    if why.is_empty() {
        return Ok(());
    }
    Err(format!(
        "the slope does not stand without the wave: {blocks} of {} blocks moved at least {} D_n or cracked after the settling ({})",
        control.blocks.len(),
        th.displaced_dn,
        why.join("; ")
    ))
}

/// What the curve reads of one realisation.
#[derive(Clone, Copy, Debug)]
pub struct Outcome<'a> {
    /// Its blocks' records.
    pub blocks: &'a [BlockRecord],
    /// Blocks that split.
    pub split: usize,
    /// The wall's failed bonds under the wave (not those of the settling before it).
    pub wall_failed: u32,
    /// Of them, those that failed while a block struck the wall.
    pub wall_failed_impact: u32,
    /// Impacts block on block, and block on the wall.
    pub impacts: (usize, usize),
}

impl<'a> From<&'a Realisation> for Outcome<'a> {
    fn from(r: &'a Realisation) -> Self {
        Outcome {
            blocks: &r.blocks,
            split: r.split_blocks.len(),
            wall_failed: r.wall_failed - r.wall_failed_settling,
            wall_failed_impact: r.wall_failed_impact,
            impacts: (
                r.impacts.iter().filter(|i| !i.against_caisson).count(),
                r.impacts.iter().filter(|i| i.against_caisson).count(),
            ),
        }
    }
}

/// The row of one height over its realisations; `dn` the blocks' nominal diameter \[m\].
pub fn height_row(
    height: f64,
    stability_number: f64,
    runs: &[Outcome],
    excluded: usize,
    dn: f64,
    th: Thresholds,
) -> HeightRow {
    let blocks: Vec<&BlockRecord> = runs.iter().flat_map(|r| r.blocks.iter()).collect();
    let split: usize = runs.iter().map(|r| r.split).sum();
    let n = blocks.len().max(1) as f64;
    let share =
        |f: &dyn Fn(&BlockRecord) -> bool| blocks.iter().filter(|b| f(b)).count() as f64 / n;
    let m = runs.len().max(1) as f64;
    let mean_max = |f: &dyn Fn(&BlockRecord) -> f64| {
        runs.iter()
            .map(|r| r.blocks.iter().map(f).fold(0.0, f64::max))
            .sum::<f64>()
            / m
    };
    HeightRow {
        height,
        stability_number,
        realisations: runs.len(),
        excluded,
        blocks: blocks.len(),
        rocking: share(&|b| th.rocking(b)),
        displaced: share(&|b| th.displaced(b, dn)),
        // Cracked by the wave: failures of the settling before it are not the wave's.
        cracked: share(&|b| b.failed_after_settling() > 0),
        broken: split as f64 / n,
        wall_failed_bonds: runs.iter().map(|r| r.wall_failed as f64).sum::<f64>() / m,
        wall_cracked: runs.iter().filter(|r| r.wall_failed > 0).count() as f64 / m,
        dropping: share(&|b| b.failures_by_cause[CAUSE_DROPPING] > 0),
        wall_cracked_by_block: runs.iter().filter(|r| r.wall_failed_impact > 0).count() as f64 / m,
        block_impacts: runs.iter().map(|r| r.impacts.0 as f64).sum::<f64>() / m,
        wall_impacts: runs.iter().map(|r| r.impacts.1 as f64).sum::<f64>() / m,
        max_displacement: mean_max(&|b| b.max_displacement),
        max_rocking_deg: mean_max(&|b| b.rocking_deg),
    }
}

/// The columns of `damage_curve.csv`.
pub const CSV_HEADER: &str = "height_m,stability_number,realisations,blocks,rocking_share,displaced_share,cracked_share,broken_share,wall_failed_bonds_mean,wall_cracked_share,max_displacement_m_mean,max_rocking_deg_mean,dropping_share,wall_cracked_by_block_share,block_impacts_mean,wall_impacts_mean,excluded_realisations";

/// The curve as CSV.
pub fn csv(rows: &[HeightRow]) -> String {
    let mut s = format!("{CSV_HEADER}\n");
    for r in rows {
        s.push_str(&format!(
            "{:.3},{:.4},{},{},{:.4},{:.4},{:.4},{:.4},{:.2},{:.4},{:.5},{:.4},{:.4},{:.4},{:.2},{:.2},{}\n",
            r.height,
            r.stability_number,
            r.realisations,
            r.blocks,
            r.rocking,
            r.displaced,
            r.cracked,
            r.broken,
            r.wall_failed_bonds,
            r.wall_cracked,
            r.max_displacement,
            r.max_rocking_deg,
            r.dropping,
            r.wall_cracked_by_block,
            r.block_impacts,
            r.wall_impacts,
            r.excluded
        ));
    }
    s
}

/// The curve's plot: the shares against the stability number.
pub fn plot(path: &std::path::Path, rows: &[HeightRow], title: &str) -> Result<(), String> {
    let line = |f: &dyn Fn(&HeightRow) -> f64| -> Vec<(f64, f64)> {
        rows.iter().map(|r| (r.stability_number, f(r))).collect()
    };
    crate::output::plot::series_png(
        path,
        &[
            ("rocking".into(), line(&|r| r.rocking)),
            ("displaced".into(), line(&|r| r.displaced)),
            ("cracked".into(), line(&|r| r.cracked)),
            ("broken".into(), line(&|r| r.broken)),
            (
                "wall cracked (share of runs)".into(),
                line(&|r| r.wall_cracked),
            ),
            (
                "dropped onto a block and cracked".into(),
                line(&|r| r.dropping),
            ),
            (
                "wall cracked by a block (share of runs)".into(),
                line(&|r| r.wall_cracked_by_block),
            ),
        ],
        title,
        "stability number H / (Delta D_n)",
        "share of blocks",
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::studies::breakwater::BlockRecord;

    fn block(rock: f64, moved: f64, failed: u32) -> BlockRecord {
        BlockRecord {
            rocking_deg: rock,
            max_displacement: moved,
            failed,
            ..Default::default()
        }
    }

    fn dropped(failed: u32, settling: u32) -> BlockRecord {
        let mut b = block(0.0, 0.0, failed + settling);
        b.failures_by_cause[CAUSE_DROPPING] = failed;
        b.failures_by_cause[crate::studies::breakwater::CAUSE_SETTLING] = settling;
        b
    }

    #[test]
    fn the_classes_count_blocks_over_their_thresholds() {
        // Two realisations of three blocks, D_n = 3 m (displaced from 0.3 m).
        let a = [block(0.6, 0.05, 0), block(0.4, 0.31, 2), block(0.0, 0.0, 0)];
        let b = [block(0.5, 0.29, 0), block(2.0, 1.0, 40), block(0.1, 0.0, 0)];
        let runs = [
            Outcome {
                blocks: &a,
                split: 0,
                wall_failed: 0,
                wall_failed_impact: 0,
                impacts: (1, 0),
            },
            Outcome {
                blocks: &b,
                split: 1,
                wall_failed: 7,
                wall_failed_impact: 3,
                impacts: (4, 1),
            },
        ];
        let r = height_row(8.0, 2.0, &runs, 0, 3.0, Thresholds::default());
        assert_eq!((r.realisations, r.blocks), (2, 6));
        assert_eq!(r.rocking, 3.0 / 6.0);
        assert_eq!(r.displaced, 2.0 / 6.0);
        assert_eq!(r.cracked, 2.0 / 6.0);
        assert_eq!(r.broken, 1.0 / 6.0);
        assert_eq!((r.wall_failed_bonds, r.wall_cracked), (3.5, 0.5));
        assert_eq!(r.max_displacement, (0.31 + 1.0) / 2.0);
        assert_eq!(r.max_rocking_deg, (0.6 + 2.0) / 2.0);
        assert_eq!((r.dropping, r.wall_cracked_by_block), (0.0, 0.5));
        assert_eq!((r.block_impacts, r.wall_impacts), (2.5, 0.5));
        assert_eq!(csv(&[r]).lines().count(), 2);
    }

    #[test]
    fn a_crack_of_the_settling_is_not_the_waves_and_a_drop_is_counted() {
        // One block cracked only while settling, one dropped onto another and cracked, one
        // intact: one of three cracked by the wave, one of three dropping.
        let a = [dropped(0, 2), dropped(5, 1), block(0.0, 0.0, 0)];
        let runs = [Outcome {
            blocks: &a,
            split: 0,
            wall_failed: 0,
            wall_failed_impact: 0,
            impacts: (0, 0),
        }];
        let r = height_row(8.0, 2.0, &runs, 0, 3.0, Thresholds::default());
        assert_eq!(r.cracked, 1.0 / 3.0);
        assert_eq!(r.dropping, 1.0 / 3.0);
        assert_eq!(r.wall_cracked, 0.0);
    }

    #[test]
    fn a_slope_that_slumps_in_its_control_does_not_stand_and_the_wave_is_taken_out() {
        // D_n = 3 m: displaced from 0.3 m. A block settling 2 bonds and moving 5 cm stands; one
        // moving 0.31 m, or one failing a bond after the settling, does not; nor a split.
        let run = |blocks: &[BlockRecord], split| {
            stands_without_the_wave(
                &Outcome {
                    blocks,
                    split,
                    wall_failed: 0,
                    wall_failed_impact: 0,
                    impacts: (0, 0),
                },
                3.0,
                Thresholds::default(),
            )
        };
        let mut still = dropped(0, 2);
        still.max_displacement = 0.05;
        assert_eq!(run(&[still.clone(), block(0.2, 0.29, 0)], 0), Ok(()));
        let mut slid = block(0.0, 0.31, 0);
        slid.name = "block_t0_c4_r0".into();
        let e = run(&[still.clone(), slid], 0).unwrap_err();
        assert!(
            e.contains("1 of 2") && e.contains("block_t0_c4_r0 moved 0.310 m"),
            "{e}"
        );
        let e = run(&[dropped(1, 2)], 0).unwrap_err();
        assert!(e.contains("1 bonds failed after the settling"), "{e}");
        assert!(run(&[still], 1).unwrap_err().contains("1 block(s) split"));

        let scene = crate::scene::parse(crate::scene::DEFAULT_SCENE, "default").unwrap();
        let tables = |s: &Scene| s.loads.iter().map(|t| t.model.table()).collect::<Vec<_>>();
        assert!(tables(&scene).contains(&"morison") && tables(&scene).contains(&"wave"));
        let c = control_scene(&scene);
        assert_eq!(tables(&c), vec!["water"], "the water stays, the wave goes");
        assert_eq!((c.seed, c.time.end), (scene.seed, scene.time.end));
    }

    #[test]
    fn the_stability_number_of_an_80t_block() {
        // 80 t at 2300 kg/m^3: V = 34.78 m^3, D_n = 3.2643 m; Delta = 2300 / 1030 - 1 = 1.2330;
        // H = 10 m: N_s = 10 / (1.2330 x 3.2643) = 2.4845.
        let dn = (80_000.0f64 / 2300.0).cbrt();
        let ns = stability_number(10.0, 2300.0, 1030.0, dn);
        assert!((dn - 3.26428).abs() < 1e-5, "{dn}");
        assert!((ns - 2.48454).abs() < 1e-5, "{ns}");
    }
}
