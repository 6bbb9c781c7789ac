//! The environments' keyword arguments as one strictly typed struct, and the one place their
//! defaults are written.
//!
//! `gym.make("ultraspine/Bend3D-v0", **kwargs)` hands its kwargs to Rust as one JSON object
//! (`_core.BendTask(model, options_json)`), deserialised here with unknown fields denied and
//! no coercion: `noise="false"` is a type error (not noise ON), `vertebrae=2.5` or `"3"` and
//! `reference_lookahead=(1.7,)` are type errors, `vertebrae=-1` a value error, each naming the
//! argument. The Python side reads the defaults from [`EnvOptions::default`]
//! (`_core.ENV_DEFAULTS`).

use serde::{Deserialize, Serialize};

use crate::bend::{ActionMode, Config};

/// The most moving vertebrae a 3D bending task takes. The reference arc bends the top
/// vertebra to −π/8; from eight vertebrae on, some pose of it has no static equilibrium with
/// every tension ≥ 5 N (the inverse statics is infeasible), which `env/tests` pins.
pub const MAX_TASK_VERTEBRAE: usize = 7;

/// Control timing of the bending task.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Timing {
    /// 0.5 s minimum-jerk bend + 0.1 s hold at 1 ms.
    #[default]
    Default,
    /// The original papers' timing.
    Paper,
}

/// Cable law and integrator family.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Variant {
    /// The physical model.
    #[default]
    Physical,
    /// The original MATLAB code, quirks included (paper timing only).
    Legacy,
}

/// The keyword arguments of `Bend2DEnv`, `Bend3DEnv` and their native vector envs, with their
/// defaults. The docstrings of the Python envs document each one for users.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvOptions {
    /// `"default"` or `"paper"`.
    pub timing: Timing,
    /// `"physical"` or `"legacy"`.
    pub variant: Variant,
    /// The §8 state disturbance after every control period.
    pub noise: bool,
    /// `"normalized"`, `"metres"` or `"residual"`.
    pub action_mode: ActionMode,
    /// Rest-length correction of a full residual action (`action_mode="residual"`), m (> 0).
    pub residual_scale: f64,
    /// Half-width of the rest-length range around the reference inputs' span, m (> 0).
    pub action_margin: f64,
    /// Reference samples ahead of the current step in the observation.
    pub reference_lookahead: Vec<usize>,
    /// Reference inputs (the inverse-statics rest lengths) ahead of the current step in the
    /// observation, e.g. `[0, 1]` for the current and next steps' (default: none).
    pub reference_input_lookahead: Vec<usize>,
    /// Weight of the mean position error in the reward, 1/m (≥ 0).
    pub position_weight: f64,
    /// Weight of the mean bending-angle error, 1/rad (≥ 0).
    pub angle_weight: f64,
    /// Weight of the mean squared change of the normalised action (≥ 0).
    pub action_rate_weight: f64,
    /// Reward subtracted once when an episode terminates (≥ 0).
    pub termination_penalty: f64,
    /// Minimum distance between the legs of two vertebrae, m (≥ 0).
    pub collision_distance: f64,
    /// Standard deviation of the Gaussian perturbation of the initial positions and angles
    /// at a seeded reset (≥ 0; applied by the Python env).
    pub reset_noise_scale: f64,
    /// Moving vertebrae of the 3D tasks (default [`DEFAULT_VERTEBRAE`]); not an argument of
    /// the 2D task, which has one.
    pub vertebrae: Option<usize>,
    /// Playback rate of recorded frames (`metadata["render_fps"]`), frames per second,
    /// 1 to [`MAX_RENDER_FPS`]. One frame is drawn per control step, so a video plays at
    /// `render_fps · control_period` times real time (30 fps: 1/33 at the default 1 ms).
    pub render_fps: u32,
    /// Draw a zoomed inset of the top vertebra and its target on `rgb_array` frames.
    pub render_inset: bool,
}

/// Default playback rate of recorded frames: the common video rate every player and decoder
/// reads. The control rate (1 kHz, or 100 kHz with the 2D paper timing) is not a playable
/// video rate: at 1000 fps players and imageio read the rate of the mp4 as 0.
pub const DEFAULT_RENDER_FPS: u32 = 30;

/// Highest accepted `render_fps`: the fastest rate common displays and players show.
pub const MAX_RENDER_FPS: u32 = 240;

/// Moving vertebrae of a 3D task when `vertebrae` is not given (the published robot).
pub const DEFAULT_VERTEBRAE: usize = 3;

impl Default for EnvOptions {
    fn default() -> Self {
        Self {
            timing: Timing::Default,
            variant: Variant::Physical,
            noise: false,
            action_mode: ActionMode::Normalized,
            residual_scale: 0.02,
            action_margin: 0.02,
            reference_lookahead: vec![1, 10, 50],
            reference_input_lookahead: vec![],
            position_weight: 100.0,
            angle_weight: 10.0,
            action_rate_weight: 0.01,
            termination_penalty: 1000.0,
            collision_distance: 0.005,
            reset_noise_scale: 0.0,
            vertebrae: None,
            render_fps: DEFAULT_RENDER_FPS,
            render_inset: true,
        }
    }
}

/// Why options were refused, naming the argument: a type error (a wrong JSON type, an unknown
/// argument) or a value error.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum OptionsError {
    /// A wrong type or an unknown argument (Python `TypeError`).
    Type(String),
    /// A value out of its range (Python `ValueError`).
    Value(String),
}

impl std::fmt::Display for OptionsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Type(m) | Self::Value(m) => f.write_str(m),
        }
    }
}

impl EnvOptions {
    /// Options from a JSON object of keyword arguments (missing ones take their defaults).
    pub fn from_json(text: &str) -> Result<Self, OptionsError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let parsed: Result<Self, _> = serde_path_to_error::deserialize(de);
        parsed.map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner().to_string();
            // serde_json appends " at line L column C": a position in JSON the user never wrote.
            let inner = inner.split(" at line ").next().unwrap_or(&inner).to_string();
            if let Some(rest) = inner.strip_prefix("unknown field ") {
                let name = rest.split(',').next().unwrap_or(rest);
                OptionsError::Type(format!("unknown keyword argument {name}"))
            } else if inner.starts_with("invalid value") {
                OptionsError::Value(format!("{path}: {inner}"))
            } else {
                OptionsError::Type(format!("{path}: {inner}"))
            }
        })
    }

    /// The defaults as JSON (`_core.ENV_DEFAULTS`), `vertebrae` as the 3D tasks' default.
    pub fn defaults_json() -> String {
        let defaults = Self {
            vertebrae: Some(DEFAULT_VERTEBRAE),
            ..Self::default()
        };
        serde_json::to_string(&defaults).unwrap_or_default()
    }

    /// The core's task name for `model` (`"2d"` or `"3d"`).
    pub fn task_name(&self, model: &str) -> Result<String, OptionsError> {
        if model != "2d" && model != "3d" {
            return Err(OptionsError::Value(format!(
                "model must be '2d' or '3d', got {model:?}"
            )));
        }
        Ok(match (self.variant, self.timing) {
            (Variant::Legacy, Timing::Paper) => format!("bend{model}-legacy"),
            (Variant::Legacy, Timing::Default) => {
                return Err(OptionsError::Value(
                    "variant: the legacy variant exists with the paper timing only (timing='paper')".into(),
                ));
            }
            (Variant::Physical, Timing::Paper) => format!("bend{model}-paper"),
            (Variant::Physical, Timing::Default) => format!("bend{model}"),
        })
    }

    /// The Rust environment configuration for `model`; the ranges of the numbers are checked
    /// by `Setup::new`, except those of the Python-side options (`reset_noise_scale`,
    /// `render_fps`), checked here.
    pub fn config(&self, model: &str) -> Result<Config, OptionsError> {
        if !(self.reset_noise_scale.is_finite() && self.reset_noise_scale >= 0.0) {
            return Err(OptionsError::Value(format!(
                "reset_noise_scale: must be finite and >= 0, got {}",
                self.reset_noise_scale
            )));
        }
        if !(1..=MAX_RENDER_FPS).contains(&self.render_fps) {
            return Err(OptionsError::Value(format!(
                "render_fps: must be 1 to {MAX_RENDER_FPS} frames per second, got {}",
                self.render_fps
            )));
        }
        let vertebrae = match (model, self.vertebrae) {
            ("2d", None) => 1,
            ("2d", Some(_)) => {
                return Err(OptionsError::Type(
                    "unknown keyword argument `vertebrae` (the 2D task has one moving vertebra)".into(),
                ));
            }
            (_, None) => DEFAULT_VERTEBRAE,
            (_, Some(n)) if (1..=MAX_TASK_VERTEBRAE).contains(&n) => n,
            (_, Some(n)) => {
                return Err(OptionsError::Value(format!(
                    "vertebrae: the bending task takes 1 to {MAX_TASK_VERTEBRAE} moving vertebrae (from 8 on, its \
                     reference has poses without a static equilibrium), got {n}"
                )));
            }
        };
        Ok(Config {
            task: self.task_name(model)?,
            vertebrae,
            noise: self.noise,
            action_mode: self.action_mode,
            residual_scale: self.residual_scale,
            action_margin: self.action_margin,
            lookahead: self.reference_lookahead.clone(),
            input_lookahead: self.reference_input_lookahead.clone(),
            position_weight: self.position_weight,
            angle_weight: self.angle_weight,
            action_rate_weight: self.action_rate_weight,
            termination_penalty: self.termination_penalty,
            collision_distance: self.collision_distance,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_arguments_take_the_defaults_and_the_defaults_round_trip() {
        assert_eq!(EnvOptions::from_json("{}").unwrap(), EnvOptions::default());
        let explicit = EnvOptions::from_json(&EnvOptions::defaults_json()).unwrap();
        assert_eq!(
            explicit.config("3d").unwrap(),
            EnvOptions::default().config("3d").unwrap()
        );
    }

    #[test]
    fn wrong_types_are_type_errors_naming_the_argument() {
        let cases = [
            (
                r#"{"noise": "false"}"#,
                "noise: invalid type: string \"false\", expected a boolean",
            ),
            (r#"{"vertebrae": 2.5}"#, "vertebrae: invalid type: floating point `2.5`"),
            (r#"{"vertebrae": "3"}"#, "vertebrae: invalid type: string \"3\""),
            (
                r#"{"reference_lookahead": [1.7]}"#,
                "reference_lookahead[0]: invalid type: floating point",
            ),
            (
                r#"{"timing": "fast"}"#,
                "timing: unknown variant `fast`, expected `default` or `paper`",
            ),
            (r#"{"noise_level": 1}"#, "unknown keyword argument `noise_level`"),
        ];
        for (json, want) in cases {
            match EnvOptions::from_json(json) {
                Err(OptionsError::Type(m)) => assert!(m.starts_with(want), "{json}: {m}"),
                other => panic!("{json}: {other:?}"),
            }
        }
    }

    #[test]
    fn out_of_range_integers_are_value_errors_naming_the_argument() {
        match EnvOptions::from_json(r#"{"vertebrae": -1}"#) {
            Err(OptionsError::Value(m)) => {
                assert!(m.starts_with("vertebrae: invalid value: integer `-1`"), "{m}")
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn render_fps_outside_its_range_is_a_value_error_naming_it() {
        for fps in [0, MAX_RENDER_FPS + 1, 1000] {
            let options = EnvOptions {
                render_fps: fps,
                ..EnvOptions::default()
            };
            match options.config("2d") {
                Err(OptionsError::Value(m)) => assert!(m.starts_with("render_fps: must be 1 to 240"), "{m}"),
                other => panic!("{fps}: {other:?}"),
            }
        }
        match EnvOptions::from_json(r#"{"render_fps": 29.97}"#) {
            Err(OptionsError::Type(m)) => assert!(m.starts_with("render_fps: invalid type: floating point"), "{m}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn the_task_name_follows_timing_and_variant() {
        let paper = EnvOptions {
            timing: Timing::Paper,
            ..EnvOptions::default()
        };
        assert_eq!(paper.task_name("3d").unwrap(), "bend3d-paper");
        let legacy = EnvOptions {
            variant: Variant::Legacy,
            ..paper.clone()
        };
        assert_eq!(legacy.task_name("2d").unwrap(), "bend2d-legacy");
        let bad = EnvOptions {
            variant: Variant::Legacy,
            ..EnvOptions::default()
        };
        assert!(matches!(bad.task_name("2d"), Err(OptionsError::Value(m)) if m.contains("paper timing only")));
    }
}
