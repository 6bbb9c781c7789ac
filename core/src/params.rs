//! Model parameters: documented structs with defaults from the original work, a `validate()`
//! that runs before anything is built, and a serde form for TOML and JSON files.

use serde::{Deserialize, Serialize};

use crate::error::SpineError;
use crate::layout::StateLayout;

/// Which model family.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    /// One moving vertebra above a fixed one, planar; generalised coordinates `(x, z, θ)`.
    Spine2d,
    /// `n` moving vertebrae above a fixed one; coordinates `(x, y, z, T, G, P)` per vertebra.
    Spine3d,
}

/// Cable law and force convention.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Variant {
    /// The physical law (product.md §1): unit directions, tension from both ends' velocities,
    /// a slack cable exerts nothing, Newton's third law on both ends of every cable.
    #[default]
    Physical,
    /// The original 2D code (original-model.md §2.2): force-density convention, the tension
    /// rectified on its total `max(0, k(L − L0) + c L̇)`.
    Tcst2018,
    /// The original 3D code (§3.3-3.4): force density, tension on the slack variable,
    /// damping from the upper vertebra only, saddle reactions on the lower vertebra missing,
    /// the 1e-6 coordinate shift before the tension evaluation, and the generated code's L̇ = 0
    /// on a chord with an exactly zero component (symmetric states only).
    Acc2017,
}

/// Fixed-step integration scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Forward Euler, `x ← x + h f(x)`.
    Euler,
    /// Classical fourth-order Runge-Kutta.
    #[default]
    Rk4,
    /// The original 3D "RK4" (§3.5): tensions lag one stage and stage states accumulate.
    LegacyStaging,
}

/// Role of a cable in the original 3D topology; the `acc2017` variant drops the reaction of
/// saddle cables on the lower vertebra, as the original code did.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CableKind {
    /// A cable between corresponding nodes of adjacent vertebrae.
    Vertical,
    /// A cable from a top node of the lower vertebra to a bottom node of the upper one.
    Saddle,
}

/// A node of a body: `body` 0 is the fixed vertebra, `1..=n` the moving ones (bottom first);
/// `node` indexes [`SpineParams::nodes`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeRef {
    /// Body index, 0 = fixed vertebra.
    pub body: usize,
    /// Node index in the body frame table.
    pub node: usize,
}

/// One cable: from a node on the lower body to a node on the upper body.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CableSpec {
    /// Node on the lower body.
    pub lower: NodeRef,
    /// Node on the upper body (a body with a higher index).
    pub upper: NodeRef,
    /// Vertical or saddle (matters to the `acc2017` variant only).
    pub kind: CableKind,
    /// Nominal rest length r0, m: the original 3D retraction input `u` is the rest length
    /// `r0 − u` (used only to convert the paper's inputs, never inside the physics).
    pub nominal_rest_length: f64,
}

/// Kind of the additive state disturbance of original-model.md §8.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum NoiseKind {
    /// An independent Gaussian sample on every state (the 3D model of §8).
    #[default]
    Independent,
    /// One shared sample for all positions and one for all velocities (the 2D model of §8).
    Shared,
}

/// Additive Gaussian state disturbance applied after every control period.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NoiseParams {
    /// Whether the disturbance is applied. Default: false.
    pub enabled: bool,
    /// Seed of the ChaCha8 generator. Default: 0.
    pub seed: u64,
    /// Independent (3D default) or shared (2D default) samples.
    pub kind: NoiseKind,
    /// Standard deviation on positions and angles, m or rad. 3D default 5e-4, 2D 1.65e-5.
    pub sigma_position: f64,
    /// Standard deviation on velocities, m/s or rad/s. 3D default 2e-4, 2D 6.6e-6.
    pub sigma_velocity: f64,
}

impl Default for NoiseParams {
    fn default() -> Self {
        Self::spine3d()
    }
}

impl NoiseParams {
    /// The 3D disturbance of §8: independent, σ = 5e-4 (positions), 2e-4 (velocities); off.
    pub fn spine3d() -> Self {
        Self {
            enabled: false,
            seed: 0,
            kind: NoiseKind::Independent,
            sigma_position: 5e-4,
            sigma_velocity: 2e-4,
        }
    }
    /// The 2D disturbance of §8: shared samples, σ = 1.65e-5 and 6.6e-6; off.
    pub fn spine2d() -> Self {
        Self {
            enabled: false,
            seed: 0,
            kind: NoiseKind::Shared,
            sigma_position: 1.65e-5,
            sigma_velocity: 6.6e-6,
        }
    }
}

/// Everything that defines a spine model. Build one with [`SpineParams::spine2d`] or
/// [`SpineParams::spine3d`] (the original values), change fields, then [`SpineParams::validate`]
/// (the model constructor validates too).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpineParams {
    /// Model family.
    pub model: ModelKind,
    /// Number of moving vertebrae: 1 for `spine2d`, 1 to 10 for `spine3d` (default 3).
    pub vertebrae: usize,
    /// Body-frame node positions of one vertebra, m: `[x, z]` pairs in 2D, `[x, y, z]` in 3D.
    /// Node 0 is the centre. Every vertebra, the fixed one included, has these nodes.
    pub nodes: Vec<Vec<f64>>,
    /// Cables, in input order (the order of the rest-length vector).
    pub cables: Vec<CableSpec>,
    /// Mass of every node, kg. 2D: 0.034; 3D: 0.03408.
    pub node_mass: f64,
    /// Gravitational acceleration along −z, m/s². 2D: 9.8; 3D: 9.81.
    pub gravity: f64,
    /// Cable stiffness k, N/m. Default 2000.
    pub stiffness: f64,
    /// Cable damping c, N s/m. 2D: 50; 3D: 100.
    pub damping: f64,
    /// Cable law. Default: physical.
    pub variant: Variant,
    /// Integration scheme. Default: RK4.
    pub integrator: Integrator,
    /// Fixed internal step h, s. 2D default 1e-3 (RK4 stable below 2.5e-3); 3D default 1e-4
    /// (the physical 3D model's fastest mode is about −8,200 1/s: RK4 needs h < 3.4e-4).
    pub internal_step: f64,
    /// Internal steps per control period (the disturbance is applied at the end of each).
    /// Default: a 1 ms control period, so 1 in 2D (h = 1e-3) and 10 in 3D (h = 1e-4).
    pub control_substeps: u32,
    /// Distance from the Euler singularity |G| = π/2 at which a 3D pose is refused, rad.
    /// Default 1e-3.
    pub euler_margin: f64,
    /// State disturbance. Default: off, with the §8 magnitudes of the model family.
    #[serde(default)]
    pub noise: NoiseParams,
}

/// Half-width of the vertebra legs' footprint, `sqrt(l² − (h/2)²)` with l = h = 0.15 m.
pub const LEG_HALF_WIDTH: f64 = 0.129_903_810_567_665_8;
/// Half height of a vertebra, m.
pub const HALF_HEIGHT: f64 = 0.075;
/// Maximum number of moving vertebrae.
pub const MAX_VERTEBRAE: usize = 10;
/// Maximum number of nodes per body.
pub const MAX_NODES: usize = 8;

impl SpineParams {
    /// The original 2D model (§2): inverted-Y vertebra of 4 nodes, 4 cables, k = 2000, c = 50,
    /// node mass 0.034 kg, g = 9.8, physical variant, RK4 at h = 1e-3 s, 1 ms control period.
    pub fn spine2d() -> Self {
        let b = LEG_HALF_WIDTH;
        let h2 = HALF_HEIGHT;
        let nodes = vec![vec![0.0, 0.0], vec![-b, -h2], vec![b, -h2], vec![0.0, h2]];
        let cable = |lower, upper, kind, r0| CableSpec {
            lower: NodeRef { body: 0, node: lower },
            upper: NodeRef { body: 1, node: upper },
            kind,
            nominal_rest_length: r0,
        };
        let saddle_r0 = ((2.0 * h2 - 0.1f64).powi(2) + b * b).sqrt();
        Self {
            model: ModelKind::Spine2d,
            vertebrae: 1,
            nodes,
            cables: vec![
                cable(1, 1, CableKind::Vertical, 0.1),
                cable(2, 2, CableKind::Vertical, 0.1),
                cable(3, 1, CableKind::Saddle, saddle_r0),
                cable(3, 2, CableKind::Saddle, saddle_r0),
            ],
            node_mass: 0.034,
            gravity: 9.8,
            stiffness: 2000.0,
            damping: 50.0,
            variant: Variant::Physical,
            integrator: Integrator::Rk4,
            internal_step: 1e-3,
            control_substeps: 1,
            euler_margin: 1e-3,
            noise: NoiseParams::spine2d(),
        }
    }

    /// The original 3D model (§3) with `n` moving vertebrae: 5 nodes per vertebra, 8 cables per
    /// vertebra pair (bottom pair first), k = 2000, c = 100, node mass 0.03408 kg, g = 9.81,
    /// physical variant, RK4 at h = 1e-4 s, 1 ms control period (10 internal steps).
    pub fn spine3d(n: usize) -> Self {
        let b = LEG_HALF_WIDTH;
        let h2 = HALF_HEIGHT;
        let nodes = vec![
            vec![0.0, 0.0, 0.0],
            vec![b, 0.0, -h2],
            vec![-b, 0.0, -h2],
            vec![0.0, b, h2],
            vec![0.0, -b, h2],
        ];
        // (bottom node on vertebra k−1, top node on vertebra k, kind, r0), §3.3.
        const PATTERN: [(usize, usize, CableKind, f64); 8] = [
            (1, 1, CableKind::Vertical, 0.1),
            (2, 2, CableKind::Vertical, 0.1),
            (3, 3, CableKind::Vertical, 0.1),
            (4, 4, CableKind::Vertical, 0.1),
            (3, 1, CableKind::Saddle, 0.187),
            (4, 1, CableKind::Saddle, 0.187),
            (3, 2, CableKind::Saddle, 0.187),
            (4, 2, CableKind::Saddle, 0.187),
        ];
        let mut cables = Vec::with_capacity(8 * n);
        for k in 1..=n {
            for &(lo, up, kind, r0) in &PATTERN {
                cables.push(CableSpec {
                    lower: NodeRef { body: k - 1, node: lo },
                    upper: NodeRef { body: k, node: up },
                    kind,
                    nominal_rest_length: r0,
                });
            }
        }
        Self {
            model: ModelKind::Spine3d,
            vertebrae: n,
            nodes,
            cables,
            node_mass: 0.03408,
            gravity: 9.81,
            stiffness: 2000.0,
            damping: 100.0,
            variant: Variant::Physical,
            integrator: Integrator::Rk4,
            internal_step: 1e-4,
            control_substeps: 10,
            euler_margin: 1e-3,
            noise: NoiseParams::spine3d(),
        }
    }

    /// The `tcst2018` legacy 2D model: force-density law, forward Euler at h = 1e-5 s,
    /// one internal step per control step (the published 2D MPC plant).
    pub fn tcst2018() -> Self {
        Self {
            variant: Variant::Tcst2018,
            integrator: Integrator::Euler,
            internal_step: 1e-5,
            control_substeps: 1,
            ..Self::spine2d()
        }
    }

    /// The `acc2017` legacy 3D model (three vertebrae): the original staging at h = 1e-3 s,
    /// one internal step per control step (the published 3D MPC plant).
    pub fn acc2017() -> Self {
        Self {
            variant: Variant::Acc2017,
            integrator: Integrator::LegacyStaging,
            internal_step: 1e-3,
            control_substeps: 1,
            ..Self::spine3d(3)
        }
    }

    /// Degrees of freedom of one moving vertebra: 3 (planar) or 6.
    pub fn dof_per_body(&self) -> usize {
        self.layout().dof_per_vertebra()
    }

    /// Length of the state vector: `2 · dof · n`.
    pub fn n_states(&self) -> usize {
        self.layout().state_len()
    }

    /// Where each quantity sits in the state vector of this spine.
    pub fn layout(&self) -> StateLayout {
        StateLayout::of(self)
    }

    /// Number of cables (= inputs).
    pub fn n_cables(&self) -> usize {
        self.cables.len()
    }

    /// The nominal rest lengths r0, in input order.
    pub fn nominal_rest_lengths(&self) -> Vec<f64> {
        self.cables.iter().map(|c| c.nominal_rest_length).collect()
    }

    /// Check every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), SpineError> {
        let bad = |field: String, message: String| Err(SpineError::InvalidParameter { field, message });
        let (coords, max_n) = match self.model {
            ModelKind::Spine2d => (2, 1),
            ModelKind::Spine3d => (3, MAX_VERTEBRAE),
        };
        if self.vertebrae < 1 || self.vertebrae > max_n {
            return bad(
                "vertebrae".into(),
                format!("must be 1 to {max_n} for this model, got {}", self.vertebrae),
            );
        }
        if self.nodes.is_empty() || self.nodes.len() > MAX_NODES {
            return bad(
                "nodes".into(),
                format!("must list 1 to {MAX_NODES} nodes, got {}", self.nodes.len()),
            );
        }
        for (i, node) in self.nodes.iter().enumerate() {
            if node.len() != coords {
                return bad(
                    format!("nodes[{i}]"),
                    format!("must have {coords} coordinates, got {}", node.len()),
                );
            }
            if let Some(v) = node.iter().find(|v| !v.is_finite()) {
                return bad(format!("nodes[{i}]"), format!("coordinate {v} is not finite"));
            }
        }
        if self.cables.is_empty() {
            return bad("cables".into(), "at least one cable is needed".into());
        }
        let mut supported = vec![false; self.vertebrae + 1];
        for (i, c) in self.cables.iter().enumerate() {
            for (end, r) in [("lower", c.lower), ("upper", c.upper)] {
                if r.body > self.vertebrae {
                    return bad(
                        format!("cables[{i}].{end}.body"),
                        format!("body {} does not exist (0 to {})", r.body, self.vertebrae),
                    );
                }
                if r.node >= self.nodes.len() {
                    return bad(
                        format!("cables[{i}].{end}.node"),
                        format!("node {} does not exist (0 to {})", r.node, self.nodes.len() - 1),
                    );
                }
            }
            if c.lower.body >= c.upper.body {
                return bad(
                    format!("cables[{i}]"),
                    "the lower body must have a smaller index than the upper body".into(),
                );
            }
            if !(c.nominal_rest_length.is_finite() && c.nominal_rest_length > 0.0) {
                return bad(
                    format!("cables[{i}].nominal_rest_length"),
                    format!("must be finite and > 0, got {}", c.nominal_rest_length),
                );
            }
            supported[c.upper.body] = true;
        }
        if let Some(b) = (1..=self.vertebrae).find(|&b| !supported[b]) {
            return bad("cables".into(), format!("vertebra {b} has no cable from below"));
        }
        let positive = [("node_mass", self.node_mass), ("internal_step", self.internal_step)];
        for (field, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return bad(field.into(), format!("must be finite and > 0, got {v}"));
            }
        }
        let non_negative = [
            ("stiffness", self.stiffness),
            ("damping", self.damping),
            ("euler_margin", self.euler_margin),
        ];
        for (field, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return bad(field.into(), format!("must be finite and >= 0, got {v}"));
            }
        }
        if !self.gravity.is_finite() {
            return bad("gravity".into(), format!("must be finite, got {}", self.gravity));
        }
        if self.control_substeps == 0 {
            return bad("control_substeps".into(), "must be at least 1".into());
        }
        match (self.model, self.variant) {
            (ModelKind::Spine2d, Variant::Acc2017) => {
                return bad(
                    "variant".into(),
                    "acc2017 is the legacy variant of spine3d; spine2d's is tcst2018".into(),
                );
            }
            (ModelKind::Spine3d, Variant::Tcst2018) => {
                return bad(
                    "variant".into(),
                    "tcst2018 is the legacy variant of spine2d; spine3d's is acc2017".into(),
                );
            }
            _ => {}
        }
        for (field, v) in [
            ("noise.sigma_position", self.noise.sigma_position),
            ("noise.sigma_velocity", self.noise.sigma_velocity),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(field.into(), format!("must be finite and >= 0, got {v}"));
            }
        }
        Ok(())
    }

    /// Parse and validate a TOML model file.
    pub fn from_toml_str(text: &str) -> Result<Self, SpineError> {
        let p: Self = toml::from_str(text).map_err(|e| SpineError::Config {
            format: "TOML",
            message: e.to_string(),
        })?;
        p.validate()?;
        Ok(p)
    }

    /// Parse and validate a JSON model file.
    pub fn from_json_str(text: &str) -> Result<Self, SpineError> {
        let p: Self = serde_json::from_str(text).map_err(|e| SpineError::Config {
            format: "JSON",
            message: e.to_string(),
        })?;
        p.validate()?;
        Ok(p)
    }

    /// The TOML form of these parameters.
    pub fn to_toml_string(&self) -> String {
        toml::to_string_pretty(self).expect("SpineParams has a TOML form")
    }

    /// The JSON form of these parameters.
    pub fn to_json_string(&self) -> String {
        serde_json::to_string_pretty(self).expect("SpineParams has a JSON form")
    }
}
