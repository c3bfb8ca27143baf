//! Load models: a load model is one module that holds its scene table's schema, its checks,
//! its build and its runtime, and registers itself by its table's name with one line in
//! [`MODELS`](super::MODELS). The scene keeps each registered table it finds as a
//! [`LoadTable`] (the model and the table's TOML); `scene::parse` has the model check it,
//! `setup::build` has the model build it into an [`ActiveLoad`], and the run asks every active
//! load for the engine's loads at the current positions at its start and at every record (so a
//! load's exposure follows the blocks). Nothing outside the model's module knows its table.
//!
//! This module knows no scene and no engine: a model sees plain data ([`LoadContext`]) and
//! reports an error as the key under its table and a message, which the scene turns into an
//! error naming the file and the key.

use super::SurfaceLoad;

/// An error of a load model's table: the key under the table (empty for the table itself) and
/// what is wrong and what is allowed.
pub type TableError = (String, String);

/// What a load model is built against: the scene's particles and bodies, and gravity.
#[derive(Clone, Debug, Default)]
pub struct LoadContext {
    /// Per particle: its radius \[m\].
    pub radius: Vec<f64>,
    /// Per particle: its share of its body's volume \[m^3\] (the body's geometric volume
    /// shared as its mass is: mass over the body's density).
    pub volume: Vec<f64>,
    /// Per particle: whether it is held fixed (a fixed particle takes no load).
    pub fixed: Vec<bool>,
    /// Per particle: its body (an index into `body_names`).
    pub body: Vec<usize>,
    /// The bodies' names.
    pub body_names: Vec<String>,
    /// The name of a breakwater's caisson wall, if the scene has one.
    pub caisson_wall: Option<String>,
    /// The factor on the caisson wall's areas that makes its face the slice's (the slice's
    /// width over the wall plate's; 1 without a breakwater).
    pub caisson_face_scale: f64,
    /// The gravity vector \[m/s^2\] (zero when the scene has no gravity).
    pub gravity: [f64; 3],
}

impl LoadContext {
    /// Per particle: whether a load on the bodies `named` (None: every body, or every body but
    /// the caisson wall when `wall_by_default` is false) acts on it; fixed particles never.
    pub fn acted_on(&self, named: Option<&[String]>, wall_by_default: bool) -> Vec<bool> {
        (0..self.radius.len())
            .map(|i| {
                let name = self.body_names[self.body[i]].as_str();
                !self.fixed[i]
                    && match named {
                        Some(b) => b.iter().any(|b| b == name),
                        None => wall_by_default || self.caisson_wall.as_deref() != Some(name),
                    }
            })
            .collect()
    }
}

/// Every name of a table's `bodies` key (`named`) is one of the scene's `bodies` (when the
/// scene's names are known); else the error names the key and lists the bodies there are.
pub fn check_body_names(
    named: Option<&[String]>,
    bodies: Option<&[String]>,
) -> Result<(), CheckError> {
    for name in named.into_iter().flatten() {
        if let Some(names) = bodies.filter(|b| !b.contains(name)) {
            return Err(CheckError::Check((
                "bodies".into(),
                format!(
                    "no body is named \"{name}\"; the bodies are {}",
                    names
                        .iter()
                        .map(|n| format!("\"{n}\""))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )));
        }
    }
    Ok(())
}

/// A (checked) table read as its model's schema `S`.
pub fn spec_of<S: serde::de::DeserializeOwned>(table: &toml::Value) -> Result<S, TableError> {
    S::deserialize(table.clone()).map_err(|e| (String::new(), e.to_string()))
}

/// The table with every default written out: read as `S` and written back (what
/// [`LoadModel::complete`] gives for a serde schema).
pub fn complete_as<S: serde::de::DeserializeOwned + serde::Serialize>(
    table: toml::Value,
) -> Result<toml::Value, TableError> {
    toml::Value::try_from(spec_of::<S>(&table)?).map_err(|e| (String::new(), e.to_string()))
}

/// The scene's table `name` among its load tables, read as `S`, if it has one (for what
/// reads a load's table beyond its load: a breakwater's default heights, the co-simulation's
/// DEM partner, the study's wave start).
pub fn table_spec<S: serde::de::DeserializeOwned>(
    tables: &[LoadTable],
    name: &str,
) -> Result<Option<S>, String> {
    tables
        .iter()
        .find(|t| t.model.table() == name)
        .map(|t| spec_of(&t.value).map_err(|(_, m)| m))
        .transpose()
}

/// A load model built for a scene: the engine's loads it applies at given positions.
pub trait ActiveLoad: Send + Sync {
    /// The scene table it was built from (`"wave"`).
    fn table(&self) -> &'static str;
    /// The engine's loads for particles at `x` with radii `radius` (what a load's tributary
    /// areas are made from; the engine evaluates the loads inside every step).
    fn loads(&self, x: &[[f64; 3]], radius: &[f64]) -> Vec<SurfaceLoad>;
}

/// A load model: its scene table's name, its checks and its build.
pub trait LoadModel: Sync {
    /// The scene's top-level table the model reads (`[wave]`: `"wave"`).
    fn table(&self) -> &'static str;
    /// Parses the table from the scene text (so that an error has its line) and checks its
    /// values, and with `bodies` (the scene's body names, once a breakwater is expanded) what
    /// it names of the scene. The parse error is returned as it comes from the TOML reader; a
    /// check's as a [`TableError`].
    fn check(&self, text: &str, bodies: Option<&[String]>) -> Result<(), CheckError>;
    /// The (checked) table with every default written out, as the scene keeps it and writes
    /// it back (a realisation's own scene file then holds every value it ran with). The table
    /// as given by default.
    fn complete(&self, table: toml::Value) -> Result<toml::Value, TableError> {
        Ok(table)
    }
    /// Builds the model for the scene's particles from its (checked) table.
    fn build(
        &self,
        table: &toml::Value,
        ctx: &LoadContext,
    ) -> Result<Box<dyn ActiveLoad>, TableError>;
}

/// Why a load model's table was refused.
#[derive(Debug)]
pub enum CheckError {
    /// The TOML does not fit the table's schema (the reader's error, with its span).
    Parse(toml::de::Error),
    /// A value is out of range or names what the scene does not have.
    Check(TableError),
}

/// A registered model's table as the scene gives it.
#[derive(Clone)]
pub struct LoadTable {
    /// The model.
    pub model: &'static dyn LoadModel,
    /// The table's TOML.
    pub value: toml::Value,
}

impl std::fmt::Debug for LoadTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "[{}] {}", self.model.table(), self.value)
    }
}

/// The table `name` of the TOML document `text`, read as `T` (`None` if the document has no
/// such table). Reading from the text, not from a parsed value, keeps the line of an error.
pub fn table_from_text<T: serde::de::DeserializeOwned>(
    text: &str,
    name: &str,
) -> Result<Option<T>, toml::de::Error> {
    table_at(text, &[name])
}

/// The value at the key path `path` of the TOML document `text` (`["cosim", "openfoam"]`:
/// `[cosim.openfoam]`), read as `T`; `None` if the document has no such key. As
/// [`table_from_text`], errors keep their line.
pub fn table_at<T: serde::de::DeserializeOwned>(
    text: &str,
    path: &[&str],
) -> Result<Option<T>, toml::de::Error> {
    use serde::de::{DeserializeSeed, Deserializer, IgnoredAny, MapAccess, Visitor};
    struct Only<'n, T>(&'n [&'n str], std::marker::PhantomData<T>);
    impl<'de, T: serde::de::DeserializeOwned> Visitor<'de> for Only<'_, T> {
        type Value = Option<T>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            write!(f, "a TOML table")
        }
        fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Option<T>, A::Error> {
            let mut found = None;
            while let Some(key) = map.next_key::<String>()? {
                if key == self.0[0] {
                    found = if self.0.len() == 1 {
                        Some(map.next_value::<T>()?)
                    } else {
                        map.next_value_seed(Only::<T>(&self.0[1..], std::marker::PhantomData))?
                    };
                } else {
                    map.next_value::<IgnoredAny>()?;
                }
            }
            Ok(found)
        }
    }
    impl<'de, T: serde::de::DeserializeOwned> DeserializeSeed<'de> for Only<'_, T> {
        type Value = Option<T>;
        fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Option<T>, D::Error> {
            d.deserialize_map(self)
        }
    }
    Only::<T>(path, std::marker::PhantomData).deserialize(toml::Deserializer::new(text))
}
