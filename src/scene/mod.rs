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
    let scene: Scene = toml::from_str(text).map_err(|e| {
        let msg = e.message().to_string();
        let key = match e.span() {
            Some(span) => {
                let line = text[..span.start].matches('\n').count() + 1;
                format!("line {line}")
            }
            None => "(document)".to_string(),
        };
        SceneError::new(file, key, msg)
    })?;
    let mut scene = scene;
    expand_breakwater(&mut scene, file)?;
    validate::validate(&scene, file)?;
    plausible::check(&scene, file)?;
    Ok(scene)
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

/// Expands a scene's `[breakwater]` into its bodies and planes (appended after any the file
/// lists) and applies its packed state. `file` locates a relative `packed` path.
pub fn expand_breakwater(s: &mut Scene, file: &str) -> Result<(), SceneError> {
    let Some(bw) = s.breakwater.clone() else {
        return Ok(());
    };
    bw.check()
        .map_err(|(k, m)| SceneError::new(file, format!("breakwater.{k}"), m))?;
    let mound = bw
        .mound_depth
        .or(s.wave.as_ref().map(|w| w.goda.h_prime))
        .unwrap_or(10.0);
    let crest = bw
        .crest
        .or(s.wave.as_ref().map(|w| w.goda.hc))
        .unwrap_or(5.0);
    let (mut bodies, planes) = bw.expand(s.seed, mound, crest);
    if let Some(p) = &bw.packed {
        let path = std::path::Path::new(file)
            .parent()
            .unwrap_or(std::path::Path::new("."))
            .join(p);
        let text = read_text(&path, MAX_PACKED_BYTES).map_err(|e| {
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
        if packed.seed != s.seed {
            return Err(SceneError::new(
                file,
                "breakwater.packed",
                format!(
                    "{} was packed from seed {}, this scene has seed {}: its poses apply only to the blocks placed from that seed",
                    path.display(),
                    packed.seed,
                    s.seed
                ),
            ));
        }
        s.packed = Some(packed);
    }
    s.bodies.append(&mut bodies);
    s.planes.extend(planes);
    Ok(())
}
