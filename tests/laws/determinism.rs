//! 1 and 2 threads give bitwise identical trajectories, bond states and time steps, on a case
//! with contacts, failures and breaking; and the same scene run twice gives the same result.

use crate::common;
use breakwater::engine::Engine;
use breakwater::engine::{Query, Step};
use common::scene_above_floor;

const SCENE: &str = r#"
[[bodies]]
shape = "tetrapod"
type = "80t"
position = [0.0, 0.0, {z}]
velocity = [0.5, 0.0, -6.0]
axis = [1.0, 1.0, 0.0]
angle_deg = 20.0
[[planes]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
"#;

/// Positions, velocities, bond status, plastic slip and time after a run.
type Outcome = (Vec<[f64; 3]>, Vec<[f64; 3]>, Vec<u8>, Vec<f64>, f64);

fn run(threads: usize, steps: usize) -> Outcome {
    let (_, b) = scene_above_floor(SCENE, 1e-3);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut e = Engine::<f64>::new(&b.model).unwrap();
        for _ in 0..steps {
            e.step().unwrap();
        }
        let s = e.state();
        (
            s.x.to_vec(),
            s.v.to_vec(),
            e.bond_status().collect(),
            s.bond_state.iter().map(|b| b.q_sp).collect(),
            e.time(),
        )
    })
}

#[test]
fn one_and_two_threads_give_bitwise_identical_trajectories() {
    let a = run(1, 4000);
    let b = run(2, 4000);
    let broken =
        a.2.iter()
            .filter(|s| **s & breakwater::physics::bond::status::BROKEN != 0)
            .count();
    eprintln!("after 4000 steps ({:.4e} s): {broken} bonds broken", a.4);
    assert!(
        broken > 0,
        "the case must break bonds to test the fracture path"
    );
    assert_eq!(a.4.to_bits(), b.4.to_bits(), "time");
    let bits = |v: &Vec<[f64; 3]>| {
        v.iter()
            .flat_map(|x| x.map(f64::to_bits))
            .collect::<Vec<u64>>()
    };
    assert!(bits(&a.0) == bits(&b.0), "positions differ");
    assert!(bits(&a.1) == bits(&b.1), "velocities differ");
    assert_eq!(a.2, b.2, "bond status differs");
    assert!(
        a.3.iter()
            .map(|x| x.to_bits())
            .eq(b.3.iter().map(|x| x.to_bits())),
        "plastic slip differs"
    );
}

#[test]
fn same_scene_twice_gives_the_same_result() {
    let a = run(2, 500);
    let b = run(2, 500);
    assert!(a.0 == b.0 && a.1 == b.1 && a.2 == b.2);
}
