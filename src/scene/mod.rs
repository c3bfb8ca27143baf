//! The scene file (TOML): what is simulated, with which materials, effects and time control.
//!
//! Data only: every table rejects unknown keys; [`load`] parses and validates a file; errors name
//! the file, the key and what is allowed. `crate::setup::build` turns a scene into the
//! engine's [`Model`](crate::engine::Model).

pub mod bodies;
pub mod breakwater;
pub mod cosim;
pub mod plausible;
mod types;
mod validate;

pub use bodies::*;
pub use types::*;
pub use validate::{plane_kind, validate_material};

use crate::loads::model::{CheckError, LoadModel, LoadTable};
use std::path::Path;

/// A scene error: which file, which key, what is wrong and what is allowed.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {key}: {message}")]
pub struct SceneError {
    /// The scene file (or "`<built-in>`").
    pub file: String,
    /// The key, as a dotted path (e.g. `materials.concrete.contact_nu`, `bodies[1].type`).
    pub key: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl SceneError {
    /// An error of `file` at `key`.
    pub fn new(file: &str, key: impl Into<String>, message: impl Into<String>) -> Self {
        SceneError {
            file: file.to_string(),
            key: key.into(),
            message: message.into(),
        }
    }
}

/// Parses and validates scene text; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<Scene, SceneError> {
    parse_with(text, file, crate::loads::MODELS)
}

/// [`parse`] with the load models `models` (`loads::MODELS` in a run; a test adds its own).
pub fn parse_with(
    text: &str,
    file: &str,
    models: &[&'static dyn LoadModel],
) -> Result<Scene, SceneError> {
    let mut scene: Scene = toml::from_str(text).map_err(|e| toml_error(text, file, &e))?;
    scene.loads = load_tables(text, file, models)?;
    expand_breakwater(&mut scene, file)?;
    validate::validate(&scene, file)?;
    check_cosim(text, file, &scene)?;
    let names: Vec<String> = scene
        .bodies
        .iter()
        .enumerate()
        .map(|(k, b)| b.name.clone().unwrap_or_else(|| format!("body{k}")))
        .collect();
    for t in &scene.loads {
        t.model
            .check(text, Some(&names))
            .map_err(|e| check_error(text, file, t.model.table(), e))?;
    }
    plausible::check(&scene, file)?;
    Ok(scene)
}

/// A TOML reader's error as a scene error at its line.
fn toml_error(text: &str, file: &str, e: &toml::de::Error) -> SceneError {
    let msg = e.message().to_string();
    let key = match e.span() {
        Some(span) => {
            let line = text[..span.start].matches('\n').count() + 1;
            format!("line {line}")
        }
        None => "(document)".to_string(),
    };
    SceneError::new(file, key, msg)
}

/// A load model's refusal of its table as a scene error: at its line, or at its key under the
/// table.
fn check_error(text: &str, file: &str, table: &str, e: CheckError) -> SceneError {
    match e {
        CheckError::Parse(e) => toml_error(text, file, &e),
        CheckError::Check((k, m)) if k.is_empty() => SceneError::new(file, table, m),
        CheckError::Check((k, m)) => SceneError::new(file, format!("{table}.{k}"), m),
    }
}

/// The `[cosim]` table's checks: its partner models' (each reads its table from the text, so
/// that an error has its line), then the table's own against the partners they make.
fn check_cosim(text: &str, file: &str, s: &Scene) -> Result<(), SceneError> {
    let Some(c) = &s.cosim else { return Ok(()) };
    let has_wave = s
        .loads
        .iter()
        .any(|l| l.model.table() == crate::loads::wave::TABLE);
    let ctx = crate::cosim::registry::CheckContext {
        window: c.window,
        has_wave,
    };
    let mut names = Vec::new();
    for (model, _) in c
        .partner_tables()
        .map_err(|(k, m)| SceneError::new(file, k, m))?
    {
        names.extend(
            model
                .check(text, &ctx)
                .map_err(|e| check_error(text, file, "cosim", e))?,
        );
    }
    c.check(s.time.end, s.time.output_interval, has_wave, &names)
        .map_err(|(k, m)| SceneError::new(file, k, m))
}

/// The scene's top-level keys that are no field of [`Scene`]: each must be a load model's
/// table, which that model checks (its values; what it names of the scene is checked once a
/// breakwater is expanded). Any other key is refused, as the TOML reader refuses one inside
/// a table.
fn load_tables(
    text: &str,
    file: &str,
    models: &[&'static dyn LoadModel],
) -> Result<Vec<LoadTable>, SceneError> {
    let top: toml::Table = toml::from_str(text).map_err(|e| toml_error(text, file, &e))?;
    let fields = scene_fields();
    let mut tables = Vec::new();
    for (key, value) in top {
        if fields.contains(&key) {
            continue;
        }
        let Some(&model) = models.iter().find(|m| m.table() == key) else {
            let expected = fields
                .iter()
                .map(String::as_str)
                .chain(models.iter().map(|m| m.table()))
                .map(|k| format!("`{k}`"))
                .collect::<Vec<_>>()
                .join(", ");
            let at = top_level_line(text, &key)
                .map(|l| format!("line {l}"))
                .unwrap_or_else(|| "(document)".into());
            return Err(SceneError::new(
                file,
                at,
                format!("unknown field `{key}`, expected one of {expected}"),
            ));
        };
        model
            .check(text, None)
            .map_err(|e| check_error(text, file, model.table(), e))?;
        let value = model
            .complete(value)
            .map_err(|e| check_error(text, file, model.table(), CheckError::Check(e)))?;
        tables.push(LoadTable { model, value });
    }
    Ok(tables)
}

/// The top-level keys of [`Scene`] (what it writes, `None`s included).
fn scene_fields() -> Vec<String> {
    let empty: Scene = toml::from_str("").expect("every field has a default");
    match serde_json::to_value(&empty) {
        Ok(serde_json::Value::Object(m)) => m.keys().cloned().collect(),
        _ => unreachable!("a scene is a table"),
    }
}

/// The first line of `text` that starts the top-level key `key` (`key = ...`, `key.x = ...`,
/// `[key]`, `[key.x]`, `[[key]]`), outside any table.
fn top_level_line(text: &str, key: &str) -> Option<usize> {
    let mut top = true;
    for (k, line) in text.lines().enumerate() {
        let l = line.trim_start();
        let starts = |rest: &str| {
            rest.strip_prefix(key)
                .is_some_and(|r| r.trim_start().starts_with(['=', '.', ']']))
        };
        if let Some(h) = l.strip_prefix('[') {
            let h = h.trim_start_matches('[').trim_start();
            if starts(h) {
                return Some(k + 1);
            }
            top = false;
        } else if top && starts(l) {
            return Some(k + 1);
        }
    }
    None
}

/// The scene as TOML text, its load models' tables included (what [`parse`] reads back).
pub fn to_toml(s: &Scene) -> Result<String, String> {
    let mut text = toml::to_string(s).map_err(|e| e.to_string())?;
    // Each load table after the scene's own: a table (with its sub-tables) may follow any.
    for t in &s.loads {
        let mut one = toml::Table::new();
        one.insert(t.model.table().to_string(), t.value.clone());
        text += "\n";
        text += &toml::to_string(&one).map_err(|e| e.to_string())?;
    }
    Ok(text)
}

/// Reads, parses and validates a scene file.
pub fn load(path: &Path) -> Result<Scene, SceneError> {
    Ok(load_with_text(path)?.0)
}

/// Reads, parses and validates a scene file; also returns its text (kept in the outputs).
pub fn load_with_text(path: &Path) -> Result<(Scene, String), SceneError> {
    let file = path.display().to_string();
    let text = read_text(path, MAX_SCENE_BYTES)
        .map_err(|e| SceneError::new(&file, "(file)", format!("cannot read: {e}")))?;
    Ok((parse(&text, &file)?, text))
}

/// The largest scene file read \[bytes\]: scenes are a few kB; a bigger file is the wrong file
/// (`check /dev/zero` would otherwise read until the memory runs out).
pub const MAX_SCENE_BYTES: u64 = 16 << 20;

/// The largest packed state (`breakwater.packed`) read \[bytes\]: about 300 bytes a block.
pub const MAX_PACKED_BYTES: u64 = 256 << 20;

/// Reads a text file of at most `max` bytes; a longer one (or an endless device) is refused
/// after reading `max + 1` bytes, never read to its end.
pub fn read_text(path: &Path, max: u64) -> Result<String, String> {
    use std::io::Read;
    let f = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let mut bytes = Vec::new();
    f.take(max + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > max {
        return Err(format!(
            "longer than {} MiB, more than such a file can be; is it the right file?",
            max >> 20
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        format!(
            "not UTF-8 text (byte {} is not valid UTF-8)",
            e.utf8_error().valid_up_to()
        )
    })
}

/// The built-in default scene: one 80t tetrapod dropped 0.5 m onto a floor (the README's
/// first command runs it).
pub const DEFAULT_SCENE: &str = include_str!("default.toml");

/// The packed state at `path` (`breakwater.packed` of the scene `file` with seed `seed`):
/// read, parsed, and refused if it was packed from another seed.
pub fn read_packed(
    path: &Path,
    seed: u64,
    file: &str,
) -> Result<breakwater::PackedState, SceneError> {
    let text = read_text(path, MAX_PACKED_BYTES).map_err(|e| {
        SceneError::new(
            file,
            "breakwater.packed",
            format!("cannot read {}: {e}", path.display()),
        )
    })?;
    let packed: breakwater::PackedState = serde_json::from_str(&text).map_err(|e| {
        SceneError::new(
            file,
            "breakwater.packed",
            format!("{} is not a packed state: {e}", path.display()),
        )
    })?;
    if packed.seed != seed {
        return Err(SceneError::new(
            file,
            "breakwater.packed",
            format!(
                "{} was packed from seed {}, this scene has seed {seed}: its poses apply only to the blocks placed from that seed",
                path.display(),
                packed.seed,
            ),
        ));
    }
    Ok(packed)
}

/// Expands a scene's `[breakwater]` into its bodies and planes (appended after any the file
/// lists) and checks its packed state ([`Scene::packed_file`]). `file` locates a relative
/// `packed` path.
pub fn expand_breakwater(s: &mut Scene, file: &str) -> Result<(), SceneError> {
    let Some(bw) = s.breakwater.clone() else {
        return Ok(());
    };
    bw.check()
        .map_err(|(k, m)| SceneError::new(file, format!("breakwater.{k}"), m))?;
    // The Goda wave's caisson, where the scene has one, gives the default heights.
    let wave = crate::loads::wave::spec(&s.loads).map_err(|m| SceneError::new(file, "wave", m))?;
    let mound = bw
        .mound_depth
        .or(wave.as_ref().map(|w| w.goda.h_prime))
        .unwrap_or(10.0);
    let crest = bw.crest.or(wave.as_ref().map(|w| w.goda.hc)).unwrap_or(5.0);
    let (mut bodies, planes) = bw.expand(s.seed, mound, crest);
    if let Some(p) = &bw.packed {
        let path = std::path::Path::new(file)
            .parent()
            .unwrap_or(std::path::Path::new("."))
            .join(p);
        // Checked now, so that a bad file is the scene's error; its poses are read when the
        // scene is built.
        read_packed(&path, s.seed, file)?;
        s.packed_file = Some(path);
    }
    s.bodies.append(&mut bodies);
    s.planes.extend(planes);
    Ok(())
}
