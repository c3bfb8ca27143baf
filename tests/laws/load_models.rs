//! A load model is one module and one registration line: a model written here (a steady push
//! on one body, its own `[push]` table) is read, checked, built and applied by the scene, the
//! set-up and the run's refresh without any of them knowing it; and a table no model
//! registers is refused with the tables there are.

use breakwater::engine::{self, Backend};
use breakwater::loads::model::{
    table_from_text, ActiveLoad, CheckError, LoadContext, LoadModel, TableError,
};
use breakwater::loads::SurfaceLoad;

/// The `[push]` table: a steady force on one body.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct PushSpec {
    /// The body pushed.
    body: String,
    /// The force \[N\].
    force: [f64; 3],
}

/// The model: its table, its checks, its build.
struct Push;

/// Its runtime: the force shared by the body's particles.
struct ActivePush {
    force: [f64; 3],
    on: Vec<f64>,
}

impl LoadModel for Push {
    fn table(&self) -> &'static str {
        "push"
    }

    fn check(&self, text: &str, bodies: Option<&[String]>) -> Result<(), CheckError> {
        let Some(p) = table_from_text::<PushSpec>(text, "push").map_err(CheckError::Parse)? else {
            return Ok(());
        };
        if p.force.iter().any(|f| !f.is_finite()) {
            return Err(CheckError::Check(("force".into(), "must be finite".into())));
        }
        if bodies.is_some_and(|b| !b.contains(&p.body)) {
            return Err(CheckError::Check((
                "body".into(),
                format!("no body is named \"{}\"", p.body),
            )));
        }
        Ok(())
    }

    fn build(
        &self,
        table: &toml::Value,
        ctx: &LoadContext,
    ) -> Result<Box<dyn ActiveLoad>, TableError> {
        use serde::Deserialize;
        let p = PushSpec::deserialize(table.clone()).map_err(|e| (String::new(), e.to_string()))?;
        let on = ctx
            .body
            .iter()
            .map(|&b| f64::from(u8::from(ctx.body_names[b] == p.body)))
            .collect();
        Ok(Box::new(ActivePush { force: p.force, on }))
    }
}

impl ActiveLoad for ActivePush {
    fn table(&self) -> &'static str {
        "push"
    }

    fn loads(&self, _x: &[[f64; 3]], _radius: &[f64]) -> Vec<SurfaceLoad> {
        vec![SurfaceLoad::constant_force("push", self.force, &self.on)]
    }
}

/// The registration line a new model adds to `loads::MODELS`.
static MODELS: &[&dyn LoadModel] = &[&breakwater::loads::wave::GodaWave, &Push];

const SCENE: &str = r#"
[effects]
gravity = false
contacts = false

[[bodies]]
name = "block"
shape = "tetrapod"
type = "0.5t"
particles = 60

[push]
body = "block"
force = [1000.0, 0.0, 0.0]
"#;

#[test]
fn a_registered_model_is_read_built_and_applied() {
    let s = breakwater::scene::parse_with(SCENE, "push.toml", MODELS).expect("parses");
    assert_eq!(s.loads.len(), 1);
    assert_eq!(s.loads[0].model.table(), "push");
    let b = breakwater::setup::build(&s, "push.toml").expect("builds");
    assert_eq!(b.loads.len(), 1);
    let mut sim = engine::build::<f64>(&b.model, Backend::Cpu).expect("engine");
    let active: Vec<&dyn ActiveLoad> = b.loads.iter().map(|l| &**l).collect();
    breakwater::driver::refresh_loads(&mut *sim, &active).expect("loads");
    let t = 2e-3;
    engine::advance_uninterrupted(&mut *sim, engine::Until::Time(t), None).expect("runs");
    // What the engine applies: the whole force, on the block's particles.
    let f: [f64; 3] = sim
        .applied_forces()
        .iter()
        .fold([0.0; 3], |a, f| [a[0] + f[0], a[1] + f[1], a[2] + f[2]]);
    assert!((f[0] - 1000.0).abs() < 1e-9 * 1000.0, "{f:?}");
    assert!(f[1].abs() < 1e-12 && f[2].abs() < 1e-12, "{f:?}");
    // No gravity, no contact: the momentum is the force's impulse to round-off (the bonds'
    // internal forces cancel in pairs). Leapfrog's velocities are half the last step behind
    // the positions: the impulse is F (t - dt/2).
    let p = sim.momentum().0;
    let impulse = 1000.0 * (t - 0.5 * sim.last_dt().0);
    assert!(
        (p[0] - impulse).abs() < 1e-9 * impulse,
        "{p:?} vs {impulse}"
    );
    assert!(p[1].abs() < 1e-12 && p[2].abs() < 1e-12, "{p:?}");
    // The scene written back carries the model's table, and reads back the same.
    let text = breakwater::scene::to_toml(&s).expect("writes");
    let again = breakwater::scene::parse_with(&text, "again.toml", MODELS).expect("reads back");
    assert_eq!(again.loads[0].value, s.loads[0].value);
}

#[test]
fn a_models_errors_name_the_key_or_the_line() {
    let bad = |extra: &str| {
        let text = SCENE.replace("[push]\n", &format!("[push]\n{extra}"));
        breakwater::scene::parse_with(&text, "push.toml", MODELS)
            .unwrap_err()
            .to_string()
    };
    let e = bad("colour = 1\n");
    assert!(
        e.contains("push.toml: line 13") && e.contains("unknown field `colour`"),
        "{e}"
    );
    let text = SCENE.replace("body = \"block\"", "body = \"nope\"");
    let e = breakwater::scene::parse_with(&text, "push.toml", MODELS)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("push.toml: push.body: no body is named"),
        "{e}"
    );
}

#[test]
fn a_table_no_model_registers_is_refused_with_the_tables_there_are() {
    // Without the registration line the same scene is refused at the table's line, and the
    // message lists the scene's keys and the registered tables.
    let e = breakwater::scene::parse(SCENE, "push.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("push.toml: line 12: unknown field `push`, expected one of"),
        "{e}"
    );
    assert!(e.contains("`bodies`") && e.contains("`wave`"), "{e}");
    let e = breakwater::scene::parse("seed = 1\ncolour = 2\n", "c.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("c.toml: line 2: unknown field `colour`"),
        "{e}"
    );
}
