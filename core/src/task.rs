//! The bending tasks of product.md §2 and §5: model, timing, reference, reference input.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::SpineError;
use crate::model::SpineModel;
use crate::params::{ModelKind, SpineParams};
use crate::reference::{Reference, Timing, bending_reference};
use crate::statics::StaticsOptions;

/// The task names users and scripts rely on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum TaskName {
    /// 2D, default timing, physical model.
    #[serde(rename = "bend2d")]
    Bend2d,
    /// 3D, default timing, physical model.
    #[serde(rename = "bend3d")]
    Bend3d,
    /// 2D, paper timing, physical model.
    #[serde(rename = "bend2d-paper")]
    Bend2dPaper,
    /// 3D, paper timing, physical model.
    #[serde(rename = "bend3d-paper")]
    Bend3dPaper,
    /// 2D, paper timing, `tcst2018` legacy model.
    #[serde(rename = "bend2d-legacy")]
    Bend2dLegacy,
    /// 3D, paper timing, `acc2017` legacy model.
    #[serde(rename = "bend3d-legacy")]
    Bend3dLegacy,
}

impl TaskName {
    /// Every task.
    pub const ALL: [TaskName; 6] = [
        Self::Bend2d,
        Self::Bend3d,
        Self::Bend2dPaper,
        Self::Bend3dPaper,
        Self::Bend2dLegacy,
        Self::Bend3dLegacy,
    ];

    /// The name as written on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Bend2d => "bend2d",
            Self::Bend3d => "bend3d",
            Self::Bend2dPaper => "bend2d-paper",
            Self::Bend3dPaper => "bend3d-paper",
            Self::Bend2dLegacy => "bend2d-legacy",
            Self::Bend3dLegacy => "bend3d-legacy",
        }
    }

    /// 2D or 3D.
    pub fn model(self) -> ModelKind {
        match self {
            Self::Bend2d | Self::Bend2dPaper | Self::Bend2dLegacy => ModelKind::Spine2d,
            _ => ModelKind::Spine3d,
        }
    }

    /// Paper or default timing.
    pub fn timing(self) -> Timing {
        match self {
            Self::Bend2d | Self::Bend3d => Timing::Default,
            _ => Timing::Paper,
        }
    }
}

impl fmt::Display for TaskName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for TaskName {
    type Err = SpineError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|t| t.as_str() == s)
            .ok_or_else(|| SpineError::InvalidParameter {
                field: "task".into(),
                message: format!(
                    "unknown task `{s}`; known: {}",
                    Self::ALL.map(|t| t.as_str()).join(", ")
                ),
            })
    }
}

/// A fully specified bending task. Its fields are derived from one another (the reference
/// inputs are the inverse statics of the reference on the plant's parameters, the control
/// period is the reference's sample spacing, the start is the reference's first sample), so
/// they are read through accessors and changed only through the methods below, which keep
/// them consistent.
#[derive(Clone, Debug)]
pub struct Task {
    /// Its name.
    pub(crate) name: TaskName,
    /// The plant's parameters (control period = `control_substeps · internal_step`).
    pub(crate) params: SpineParams,
    /// The reference, one sample per control step (and beyond, for look-ahead).
    pub(crate) reference: Reference,
    /// The inverse-statics rest lengths at every reference sample (the reference input).
    pub(crate) reference_inputs: Vec<Vec<f64>>,
    /// Number of control steps of an episode.
    pub(crate) steps: usize,
    /// Initial state: the first reference sample (the paper's 2D run starts with the
    /// reference velocities, as the original did; the 3D paper tasks start at rest, as the
    /// original 3D runs did).
    pub(crate) initial_state: Vec<f64>,
    /// Rest lengths before the first action (held by `zero-change`): the reference input at
    /// the start for physical tasks; the nominal rest lengths r0 for `bend3d-legacy` (the
    /// original's u = 0 retraction).
    pub(crate) initial_rest_lengths: Vec<f64>,
}

impl TaskName {
    /// The plant parameters [`Task::new`] builds the task on; `vertebrae` applies to 3D tasks.
    fn default_params(self, vertebrae: usize) -> Result<SpineParams, SpineError> {
        Ok(match self {
            TaskName::Bend2d => SpineParams::spine2d(),
            TaskName::Bend2dPaper => SpineParams {
                internal_step: 1e-5,
                control_substeps: 1,
                ..SpineParams::spine2d()
            },
            TaskName::Bend2dLegacy => SpineParams::tcst2018(),
            TaskName::Bend3d => SpineParams::spine3d(vertebrae),
            TaskName::Bend3dPaper => SpineParams::spine3d(vertebrae),
            TaskName::Bend3dLegacy => {
                if vertebrae != 3 {
                    return Err(SpineError::InvalidParameter {
                        field: "vertebrae".into(),
                        message: format!(
                            "bend3d-legacy reproduces the published three-vertebra robot, got {vertebrae}"
                        ),
                    });
                }
                SpineParams::acc2017()
            }
        })
    }

    /// Control steps of one episode, [`Task::steps`] of `Task::new(self, vertebrae)`, from the
    /// reference alone (building the task also solves the inverse statics at every sample,
    /// a few hundred milliseconds).
    pub fn episode_steps(self, vertebrae: usize) -> Result<usize, SpineError> {
        let params = self.default_params(vertebrae)?;
        Ok(episode_steps(
            self,
            &bending_reference(self.model(), params.vertebrae, self.timing()),
        ))
    }
}

/// Episode lengths of the original runs: 2D 399 steps (404 points carry the look-ahead), 3D 79
/// steps; the default timing runs over every sample.
fn episode_steps(name: TaskName, reference: &Reference) -> usize {
    match (name.model(), name.timing()) {
        (ModelKind::Spine2d, Timing::Paper) => 399,
        _ => reference.len() - 1,
    }
}

impl Task {
    /// Build a task; `vertebrae` applies to 3D tasks (the paper tasks are defined for any n,
    /// the legacy 3D task only for the published n = 3).
    pub fn new(name: TaskName, vertebrae: usize) -> Result<Self, SpineError> {
        Self::with_params(name, name.default_params(vertebrae)?)
    }

    /// The task `name` on a robot of other parameters (stiffness, damping, node mass, ...):
    /// the same reference, with the reference inputs and the plant of `params`. `params`
    /// must be of the task's model and pass [`SpineParams::validate`]; its control period is
    /// set to the reference's sample spacing.
    pub fn with_params(name: TaskName, params: SpineParams) -> Result<Self, SpineError> {
        if params.model != name.model() {
            return Err(SpineError::InvalidParameter {
                field: "model".into(),
                message: format!(
                    "task {} needs a {:?} model, got {:?}",
                    name.as_str(),
                    name.model(),
                    params.model
                ),
            });
        }
        params.validate()?;
        let mut params = params;
        let reference = bending_reference(name.model(), params.vertebrae, name.timing());
        // One control step per reference sample: the control period is the sample spacing.
        let substeps = (reference.dt / params.internal_step).round();
        if !(substeps >= 1.0 && (substeps * params.internal_step - reference.dt).abs() < 1e-9 * reference.dt) {
            return Err(SpineError::InvalidParameter {
                field: "internal_step".into(),
                message: format!(
                    "{} s does not divide the reference's sample spacing {} s",
                    params.internal_step, reference.dt
                ),
            });
        }
        params.control_substeps = substeps as u32;
        let model = SpineModel::new(params.clone())?;
        let reference_inputs: Vec<Vec<f64>> = model
            .inverse_statics_along(&reference.states, &StaticsOptions::default())?
            .into_iter()
            .map(|s| s.rest_lengths)
            .collect();
        let steps = episode_steps(name, &reference);
        let mut initial_state = reference.states[0].clone();
        if name.model() == ModelKind::Spine3d && name.timing() == Timing::Paper {
            // The original 3D runs started at rest at the first reference pose.
            let layout = model.layout();
            for b in 0..layout.vertebrae() {
                initial_state[layout.velocities(b)].fill(0.0);
            }
        }
        let initial_rest_lengths = if name == TaskName::Bend3dLegacy {
            params.nominal_rest_lengths()
        } else {
            reference_inputs[0].clone()
        };
        Ok(Self {
            name,
            params,
            reference,
            reference_inputs,
            steps,
            initial_state,
            initial_rest_lengths,
        })
    }

    /// Its name.
    pub fn name(&self) -> TaskName {
        self.name
    }

    /// The plant's parameters (control period = `control_substeps · internal_step`).
    pub fn params(&self) -> &SpineParams {
        &self.params
    }

    /// The reference, one sample per control step (and beyond, for look-ahead).
    pub fn reference(&self) -> &Reference {
        &self.reference
    }

    /// The inverse-statics rest lengths at every reference sample (the reference input).
    pub fn reference_inputs(&self) -> &[Vec<f64>] {
        &self.reference_inputs
    }

    /// Number of control steps of an episode.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Initial state (see the field's documentation for the paper tasks).
    pub fn initial_state(&self) -> &[f64] {
        &self.initial_state
    }

    /// Rest lengths before the first action (held by `zero-change`).
    pub fn initial_rest_lengths(&self) -> &[f64] {
        &self.initial_rest_lengths
    }

    /// The task with the plant's §8 noise switched on or off. Nothing else derives from the
    /// switch (the reference inputs are the noise-free model's inverse statics), so only
    /// `params.noise.enabled` changes.
    pub fn with_noise(mut self, enabled: bool) -> Self {
        self.params.noise.enabled = enabled;
        self
    }

    /// The task started at `state` with `rest_lengths` (a set-point or recovery experiment)
    /// instead of the reference's first sample. Both are checked as the plant checks them
    /// (lengths, finite values, rest lengths the model accepts, no Euler singularity).
    pub fn with_start(mut self, state: Vec<f64>, rest_lengths: Vec<f64>) -> Result<Self, SpineError> {
        let model = SpineModel::new(self.params.clone())?;
        model.check_state(&state)?;
        model.check_input(&rest_lengths)?;
        self.initial_state = state;
        self.initial_rest_lengths = rest_lengths;
        Ok(self)
    }

    /// The task whose reference holds `state` at every sample, with `input` as its
    /// reference input (a regulation task: the same number of samples and steps). Checked as
    /// [`Task::with_start`] checks its arguments; `input` should hold `state` in equilibrium
    /// for the task to be a fair one, which is the caller's to ensure.
    pub fn with_constant_reference(mut self, state: &[f64], input: &[f64]) -> Result<Self, SpineError> {
        let model = SpineModel::new(self.params.clone())?;
        model.check_state(state)?;
        model.check_input(input)?;
        for s in &mut self.reference.states {
            s.clear();
            s.extend_from_slice(state);
        }
        for u in &mut self.reference_inputs {
            u.clear();
            u.extend_from_slice(input);
        }
        Ok(self)
    }

    /// Control period, s.
    pub fn control_period(&self) -> f64 {
        self.params.internal_step * f64::from(self.params.control_substeps)
    }

    /// Reference input at control step `k` (held beyond the end).
    pub fn reference_input(&self, k: usize) -> &[f64] {
        &self.reference_inputs[k.min(self.reference_inputs.len() - 1)]
    }
}
