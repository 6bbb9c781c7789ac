//! Controller configuration files: [`SmoothingMpcConfig`] and [`ReferenceMpcConfig`] (with
//! their [`crate::SolverOptions`]) from and to TOML and JSON, named presets, and the policy
//! spec grammar `NAME[@PRESET|@FILE]`.
//!
//! A file is a table of the configuration's fields (the field names of the Rust structs,
//! `solver` a sub-table) plus an optional `preset = "..."`: the file's values override the
//! preset's (default `paper`, today's defaults), so a file names only what it changes:
//!
//! ```toml
//! preset = "acc2017"       # start from the published ACC 2017 controller
//! horizon = 8              # and shorten its horizon
//! [solver]
//! time_limit_s = 2.0
//! ```
//!
//! Unknown keys, wrong types and out-of-range values are errors that name the file, the key
//! and the value ([`ConfigError`]); `validate()` runs on every loaded configuration. Optional
//! fields (`nominal_box`, `taut_min_tension`, `state_weights`) are the string `"none"` when
//! absent (TOML has no null; JSON `null` is accepted too). A saved file lists every field and
//! no preset, and loads back bit for bit (f64s included: TOML and JSON both print the
//! shortest representation that parses back to the same number).
//!
//! Presets ([`PRESETS`]): `paper` (the defaults of this crate), `acc2017` (the smoothing MPC of
//! the published ACC 2017 runs, as coded, §6.2 of the original-model spec) and `tcst2018` (the
//! reference MPC of the published 2018 2D runs, as coded, §6.1). They are defined once, here.

use std::path::Path;

use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::{Map, Value};
use thiserror::Error;

use crate::error::ControlError;
use crate::qp::SolverOptions;
use crate::reference_mpc::{ReferenceFormulation, ReferenceMpcConfig};
use crate::smoothing_mpc::{SmoothingFormulation, SmoothingMpcConfig};

/// The preset names, per controller: (controller, presets).
pub const PRESETS: [(&str, &[&str]); 2] = [
    ("smoothing-mpc", &["paper", "acc2017"]),
    ("reference-mpc", &["paper", "tcst2018"]),
];

/// A configuration that could not be loaded. `origin` is the file's path, or where the text
/// came from (`"config"` for a dict given from Python, `"preset"` for a spec's preset).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigError {
    /// The file could not be read or written.
    #[error("{origin}: {message}")]
    Io {
        /// The file.
        origin: String,
        /// The operating system's message.
        message: String,
    },
    /// Not TOML / JSON, or not a table at the top level.
    #[error("{origin}: {message}")]
    Syntax {
        /// The file.
        origin: String,
        /// The parser's message.
        message: String,
    },
    /// A key the configuration does not have.
    #[error("{origin}: unknown key `{key}` for {controller} (keys: {known})")]
    UnknownKey {
        /// The file.
        origin: String,
        /// The controller.
        controller: &'static str,
        /// The key, dotted (`solver.tolerance`).
        key: String,
        /// The keys of its table.
        known: String,
    },
    /// A value of the wrong type.
    #[error("{origin}: {key} = {value}: {message}")]
    WrongType {
        /// The file.
        origin: String,
        /// The key.
        key: String,
        /// The value as given (JSON).
        value: String,
        /// What was expected.
        message: String,
    },
    /// No preset of this name.
    #[error("{origin}: unknown preset `{preset}` for {controller} (presets: {known})")]
    UnknownPreset {
        /// The file.
        origin: String,
        /// The controller.
        controller: String,
        /// The name given.
        preset: String,
        /// The known presets.
        known: String,
    },
    /// A value out of range (from `validate()`): `key: must be ..., got VALUE`.
    #[error("{origin}: {key}: {message}")]
    Invalid {
        /// The file.
        origin: String,
        /// The key, prefixed by the controller (`smoothing-mpc.horizon`).
        key: String,
        /// What is wrong, ending with the value.
        message: String,
    },
    /// The policy takes no configuration, or is not a built-in.
    #[error("{0}")]
    NotConfigurable(String),
}

/// A controller configuration with presets and files (implemented by [`SmoothingMpcConfig`]
/// and [`ReferenceMpcConfig`]).
pub trait ControllerConfig: Serialize + DeserializeOwned + Default + Clone + PartialEq {
    /// The controller's product name (`smoothing-mpc`), the prefix of its keys in errors.
    const CONTROLLER: &'static str;

    /// The preset `name` (`paper` is [`Default::default`]).
    fn preset(name: &str) -> Option<Self>;

    /// Check every value; the error names the key (`smoothing-mpc.horizon`) and the value.
    fn validate(&self) -> Result<(), ControlError>;

    /// The preset `name`, or [`ConfigError::UnknownPreset`].
    fn named_preset(name: &str, origin: &str) -> Result<Self, ConfigError> {
        Self::preset(name).ok_or_else(|| ConfigError::UnknownPreset {
            origin: origin.into(),
            controller: Self::CONTROLLER.into(),
            preset: name.into(),
            known: preset_names(Self::CONTROLLER).join(", "),
        })
    }

    /// A configuration from a table of overrides (`preset` optional), validated.
    fn from_value(value: Value, origin: &str) -> Result<Self, ConfigError> {
        let Value::Object(mut table) = value else {
            return Err(ConfigError::Syntax {
                origin: origin.into(),
                message: format!("a configuration is a table of keys, got {value}"),
            });
        };
        let base = match table.remove("preset") {
            None => Self::default(),
            Some(Value::String(name)) => Self::named_preset(&name, origin)?,
            Some(other) => {
                return Err(ConfigError::WrongType {
                    origin: origin.into(),
                    key: "preset".into(),
                    value: other.to_string(),
                    message: "expected a preset name (a string)".into(),
                });
            }
        };
        let base = serde_json::to_value(&base).expect("a configuration serialises");
        let mut merged = base.clone();
        let mut leaves = Vec::new();
        merge(&mut merged, table, "", Self::CONTROLLER, origin, &mut leaves)?;
        let config: Self = match serde_json::from_value(merged) {
            Ok(c) => c,
            Err(e) => return Err(locate_type_error::<Self>(&base, &leaves, origin, e)),
        };
        config.validate().map_err(|e| match e {
            ControlError::InvalidConfig { field, message } => ConfigError::Invalid {
                origin: origin.into(),
                key: field,
                message,
            },
            other => ConfigError::Invalid {
                origin: origin.into(),
                key: Self::CONTROLLER.into(),
                message: other.to_string(),
            },
        })?;
        Ok(config)
    }

    /// From TOML text (`origin` names it in errors).
    fn from_toml_str(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let table: toml::Table = toml::from_str(text).map_err(|e| ConfigError::Syntax {
            origin: origin.into(),
            message: format!("not valid TOML: {}", e.message()),
        })?;
        let value = serde_json::to_value(table).map_err(|e| ConfigError::Syntax {
            origin: origin.into(),
            message: e.to_string(),
        })?;
        Self::from_value(value, origin)
    }

    /// From JSON text (`origin` names it in errors).
    fn from_json_str(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let value: Value = serde_json::from_str(text).map_err(|e| ConfigError::Syntax {
            origin: origin.into(),
            message: format!("not valid JSON: {e}"),
        })?;
        Self::from_value(value, origin)
    }

    /// From a `.toml` or `.json` file.
    fn load(path: &Path) -> Result<Self, ConfigError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError::Io {
            origin: origin.clone(),
            message: format!("cannot read the configuration: {e}"),
        })?;
        match extension(path, &origin)? {
            Format::Toml => Self::from_toml_str(&text, &origin),
            Format::Json => Self::from_json_str(&text, &origin),
        }
    }

    /// Every field as TOML (no preset: the file stands alone).
    fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("a configuration serialises to TOML")
    }

    /// Every field as pretty JSON.
    fn to_json_string(&self) -> String {
        serde_json::to_string_pretty(self).expect("a configuration serialises to JSON")
    }

    /// Save to a `.toml` or `.json` file.
    fn save(&self, path: &Path) -> Result<(), ConfigError> {
        let origin = path.display().to_string();
        let text = match extension(path, &origin)? {
            Format::Toml => self.to_toml_string(),
            Format::Json => self.to_json_string(),
        };
        std::fs::write(path, text).map_err(|e| ConfigError::Io {
            origin,
            message: format!("cannot write the configuration: {e}"),
        })
    }
}

enum Format {
    Toml,
    Json,
}

fn extension(path: &Path, origin: &str) -> Result<Format, ConfigError> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("toml") => Ok(Format::Toml),
        Some("json") => Ok(Format::Json),
        _ => Err(ConfigError::Syntax {
            origin: origin.into(),
            message: "a configuration file ends in .toml or .json".into(),
        }),
    }
}

/// The preset names of `controller` (empty for one without presets).
pub fn preset_names(controller: &str) -> &'static [&'static str] {
    PRESETS.iter().find(|(c, _)| *c == controller).map_or(&[], |(_, p)| p)
}

/// Write `overrides` into `base`, refusing keys `base` does not have; the dotted paths of
/// the values written go to `leaves` (to name the key of a type error).
fn merge(
    base: &mut Value,
    overrides: Map<String, Value>,
    prefix: &str,
    controller: &'static str,
    origin: &str,
    leaves: &mut Vec<(String, Value)>,
) -> Result<(), ConfigError> {
    let Value::Object(table) = base else {
        unreachable!("merge is called on tables only")
    };
    for (key, value) in overrides {
        let path = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        let Some(slot) = table.get_mut(&key) else {
            return Err(ConfigError::UnknownKey {
                origin: origin.into(),
                controller,
                key: path,
                known: table.keys().cloned().collect::<Vec<_>>().join(", "),
            });
        };
        match (slot, value) {
            (slot @ Value::Object(_), Value::Object(sub)) => merge(slot, sub, &path, controller, origin, leaves)?,
            (slot, value) => {
                leaves.push((path, value.clone()));
                *slot = value;
            }
        }
    }
    Ok(())
}

/// Which override made deserialisation fail: each alone on the base, the first that fails.
fn locate_type_error<C: ControllerConfig>(
    base: &Value,
    leaves: &[(String, Value)],
    origin: &str,
    fallback: serde_json::Error,
) -> ConfigError {
    for (path, value) in leaves {
        let mut one = base.clone();
        let mut slot = &mut one;
        for part in path.split('.') {
            slot = slot.get_mut(part).expect("merge checked the path");
        }
        *slot = value.clone();
        if let Err(e) = serde_json::from_value::<C>(one) {
            return ConfigError::WrongType {
                origin: origin.into(),
                key: format!("{}.{path}", C::CONTROLLER),
                value: value.to_string(),
                message: strip_position(&e.to_string()),
            };
        }
    }
    ConfigError::WrongType {
        origin: origin.into(),
        key: C::CONTROLLER.into(),
        value: String::new(),
        message: strip_position(&fallback.to_string()),
    }
}

/// serde_json's messages end in " at line 0 column 0" for values: drop it.
fn strip_position(message: &str) -> String {
    message.split(" at line ").next().unwrap_or(message).to_string()
}

/// `Option<T>` fields in files: the value, or the string `"none"` (also JSON `null`).
pub(crate) mod optional {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer, T: Serialize>(v: &Option<T>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(v) => v.serialize(s),
            None => s.serialize_str("none"),
        }
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum OrNone<T> {
        Value(T),
        Word(String),
        Null(()),
    }

    pub fn deserialize<'de, D: Deserializer<'de>, T: Deserialize<'de>>(d: D) -> Result<Option<T>, D::Error> {
        match OrNone::<T>::deserialize(d) {
            Ok(OrNone::Value(v)) => Ok(Some(v)),
            Ok(OrNone::Word(w)) if w == "none" => Ok(None),
            Ok(OrNone::Null(())) => Ok(None),
            _ => Err(serde::de::Error::custom(format!(
                "expected {} or \"none\"",
                std::any::type_name::<T>()
                    .replace("alloc::vec::Vec", "a list of")
                    .replace(['<', '>'], " ")
                    .trim()
            ))),
        }
    }
}

impl ControllerConfig for SmoothingMpcConfig {
    const CONTROLLER: &'static str = "smoothing-mpc";

    fn preset(name: &str) -> Option<Self> {
        match name {
            "paper" => Some(Self::default()),
            "acc2017" => Some(acc2017()),
            _ => None,
        }
    }

    fn validate(&self) -> Result<(), ControlError> {
        SmoothingMpcConfig::validate(self)
    }
}

impl ControllerConfig for ReferenceMpcConfig {
    const CONTROLLER: &'static str = "reference-mpc";

    fn preset(name: &str) -> Option<Self> {
        match name {
            "paper" => Some(Self::default()),
            "tcst2018" => Some(tcst2018()),
            _ => None,
        }
    }

    fn validate(&self) -> Result<(), ControlError> {
        ReferenceMpcConfig::validate(self)
    }
}

/// The smoothing MPC of the published ACC 2017 runs (branch `acc2017`, §6.2 of the
/// original-model spec), for `bend3d-legacy`: the LP with absolute values and power-law
/// weights 25^k, 20^k, 3^k and 1 (`SmoothingFormulation::Acc2017Lp`), constraints C1-C6 with
/// their constants (w1 = w2 = 0.01, w3 = 0.1, C5 0.02/0.03/0.04 as mixed m/rad ∞-norms, C6
/// gap 0.02), retractions in [0, 0.2] (rest lengths r0 − 0.2 ≤ u ≤ r0, which may be
/// negative: the legacy model allows it), no taut-cable bound and no regulariser (the
/// original had neither), shrinking horizons at the end.
pub fn acc2017() -> SmoothingMpcConfig {
    SmoothingMpcConfig {
        formulation: SmoothingFormulation::Acc2017Lp,
        horizon: 10,
        input_step_limit: 0.01,
        input_spread_limit: 0.01,
        final_input_spread_limit: 0.1,
        state_change_limits: [0.02, 0.03, 0.04],
        collision_gap: 0.02,
        input_change_weight: 1.0,
        position_weight: 25.0,
        angle_weight: 20.0,
        state_change_weight: 3.0,
        input_regularization: 0.0,
        u_min: -0.2,
        u_max: 0.3,
        nominal_box: Some((0.2, 0.0)),
        taut_min_tension: None,
        slack_penalty: 0.0,
        cost_scale: 1.0,
        weight_floor: 0.0,
        shrink_at_end: true,
        sqp_iterations: 1,
        // The LP path does not polish (it solves the original's LP as the original did).
        polish: false,
        solver: SolverOptions {
            max_iter: 200,
            time_limit_s: 30.0,
            tolerance: 1e-9,
            iterative_refinement: true,
        },
    }
}

/// The reference-input MPC of the published 2018 2D runs (commit a4c4169, §6.1 of the
/// original-model spec), for `bend2d-legacy`: the as-coded linearisation and shadow state, the
/// symmetric 4×4 input matrix (`ReferenceFormulation::Tcst2018`), Q = P = I, R = 10 I (the
/// code's, not the 2I of earlier commits), z ≥ 0.075 hard, u ≥ 0 and the upper bound 0.3
/// defined but not applied (`enforce_u_max = false`), N = 4.
pub fn tcst2018() -> ReferenceMpcConfig {
    ReferenceMpcConfig {
        formulation: ReferenceFormulation::Tcst2018,
        horizon: 4,
        q: 1.0,
        p: 1.0,
        r: 10.0,
        state_weights: None,
        u_min: 0.0,
        u_max: 0.3,
        enforce_u_max: false,
        min_height: 0.075,
        slack_penalty: 10.0,
        cost_scale: 1e4,
        condensed: true,
        solver: SolverOptions {
            max_iter: 100,
            time_limit_s: 5.0,
            tolerance: 1e-12,
            iterative_refinement: true,
        },
    }
}

/// A built-in policy's configuration, resolved (the result JSON records it).
#[derive(Clone, Debug, PartialEq)]
pub enum ResolvedConfig {
    /// `smoothing-mpc`.
    Smoothing(SmoothingMpcConfig),
    /// `reference-mpc`.
    Reference(ReferenceMpcConfig),
}

impl ResolvedConfig {
    /// Every field as a JSON value.
    pub fn to_value(&self) -> Value {
        match self {
            Self::Smoothing(c) => serde_json::to_value(c),
            Self::Reference(c) => serde_json::to_value(c),
        }
        .expect("a configuration serialises")
    }
}

/// Where a built-in policy's configuration comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum ConfigSource {
    /// The defaults (`paper`).
    Default,
    /// A named preset.
    Preset(String),
    /// A `.toml` / `.json` file.
    File(std::path::PathBuf),
}

/// A built-in policy spec `NAME[@PRESET|@FILE]`: after `@`, a value ending in `.toml` or
/// `.json` (or containing a path separator) is a file, anything else a preset name.
#[derive(Clone, Debug, PartialEq)]
pub struct PolicySpec {
    /// The built-in name (`smoothing-mpc`).
    pub name: String,
    /// Its configuration.
    pub source: ConfigSource,
}

impl PolicySpec {
    /// Split `spec` (no file is read here).
    pub fn parse(spec: &str) -> Self {
        let (name, source) = match spec.split_once('@') {
            None => (spec, ConfigSource::Default),
            Some((name, rest)) => {
                let is_file = rest.ends_with(".toml") || rest.ends_with(".json") || rest.contains(['/', '\\']);
                let source = if is_file {
                    ConfigSource::File(rest.into())
                } else {
                    ConfigSource::Preset(rest.into())
                };
                (name, source)
            }
        };
        Self {
            name: name.into(),
            source,
        }
    }

    /// The resolved configuration (`None` for a policy without one, given without `@`);
    /// `overrides` (a table, e.g. a dict from Python) apply on top of the preset or file.
    pub fn resolve(&self, overrides: Option<Value>) -> Result<Option<ResolvedConfig>, ConfigError> {
        match self.name.as_str() {
            "smoothing-mpc" => Ok(Some(ResolvedConfig::Smoothing(self.load(overrides)?))),
            "reference-mpc" => Ok(Some(ResolvedConfig::Reference(self.load(overrides)?))),
            other => {
                if self.source != ConfigSource::Default || overrides.is_some() {
                    Err(ConfigError::NotConfigurable(format!(
                        "policy `{other}` takes no configuration (configurable: smoothing-mpc, reference-mpc)"
                    )))
                } else {
                    Ok(None)
                }
            }
        }
    }

    fn load<C: ControllerConfig>(&self, overrides: Option<Value>) -> Result<C, ConfigError> {
        let (base, origin) = match &self.source {
            ConfigSource::Default => (C::default(), "config".to_string()),
            ConfigSource::Preset(p) => (
                C::named_preset(p, &format!("policy `{}@{p}`", self.name))?,
                "config".into(),
            ),
            ConfigSource::File(path) => (C::load(path)?, path.display().to_string()),
        };
        match overrides {
            None => Ok(base),
            Some(Value::Object(mut table)) => {
                // The overrides apply to the resolved base: write it as the base table.
                let mut full = serde_json::to_value(&base).expect("a configuration serialises");
                if let Some(Value::String(p)) = table.remove("preset") {
                    full = serde_json::to_value(C::named_preset(&p, "config")?).expect("serialises");
                }
                let mut leaves = Vec::new();
                merge(&mut full, table, "", C::CONTROLLER, "config", &mut leaves)?;
                C::from_value(full, &origin)
            }
            Some(other) => Err(ConfigError::Syntax {
                origin: "config".into(),
                message: format!("a configuration is a table of keys, got {other}"),
            }),
        }
    }
}
