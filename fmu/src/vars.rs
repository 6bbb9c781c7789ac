//! The variable table: the single source of every variable's name, value reference,
//! causality, variability, type, unit and start value. The model descriptions in
//! `modelDescription/` are generated from it (`cargo run -p xtask -- xml`) and a test parses
//! them back and compares them with it; the FMI layer decodes value references with
//! [`VariableId::from_vr`], the inverse of [`VariableId::vr`].

use ultraspine_core::{Integrator, SpineModel, SpineParams, StateLayout, StaticsOptions, Variant};

/// Which of the two FMUs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ModelId {
    /// `UltraSpine2D`: the planar spine, one moving vertebra.
    Spine2D,
    /// `UltraSpine3D`: the spatial spine with the published three moving vertebrae.
    Spine3D,
}

impl ModelId {
    /// Both models.
    pub const ALL: [ModelId; 2] = [ModelId::Spine2D, ModelId::Spine3D];

    /// The modelIdentifier (and binary name).
    pub fn identifier(self) -> &'static str {
        match self {
            ModelId::Spine2D => "UltraSpine2D",
            ModelId::Spine3D => "UltraSpine3D",
        }
    }

    /// The FMI 2 GUID / FMI 3 instantiation token. It selects the model at instantiation, so
    /// one shared library serves both FMUs.
    pub fn token(self) -> &'static str {
        match self {
            ModelId::Spine2D => "{5b1d6c2e-8f0a-4d3b-9a51-2d0000000002}",
            ModelId::Spine3D => "{5b1d6c2e-8f0a-4d3b-9a51-3d0000000003}",
        }
    }

    /// The model whose token is `token`.
    pub fn from_token(token: &str) -> Option<ModelId> {
        Self::ALL.into_iter().find(|m| m.token() == token)
    }

    /// The physical-variant parameters (every FMU default).
    pub fn physical_params(self) -> SpineParams {
        match self {
            ModelId::Spine2D => SpineParams::spine2d(),
            ModelId::Spine3D => SpineParams::spine3d(3),
        }
    }

    /// The legacy-variant parameters (`tcst2018` / `acc2017`).
    pub fn legacy_params(self) -> SpineParams {
        match self {
            ModelId::Spine2D => SpineParams::tcst2018(),
            ModelId::Spine3D => SpineParams::acc2017(),
        }
    }

    /// Number of states.
    pub fn n_states(self) -> usize {
        self.physical_params().n_states()
    }

    /// Number of cables (= inputs).
    pub fn n_cables(self) -> usize {
        self.physical_params().n_cables()
    }

    /// Where each quantity sits in the state (the core's layout).
    pub fn layout(self) -> StateLayout {
        self.physical_params().layout()
    }

    /// Unit of state entry `i` (0-based).
    pub fn state_unit(self, i: usize) -> &'static str {
        let layout = self.layout();
        match (layout.is_angle(i), layout.is_velocity(i)) {
            (false, false) => "m",
            (true, false) => "rad",
            (false, true) => "m/s",
            (true, true) => "rad/s",
        }
    }

    /// Unit of the derivative of state entry `i`.
    pub fn derivative_unit(self, i: usize) -> &'static str {
        match self.state_unit(i) {
            "m" => "m/s",
            "rad" => "rad/s",
            "m/s" => "m/s2",
            _ => "rad/s2",
        }
    }

    /// Label of state entry `i` (for descriptions): `x`, `dtheta/dt`, ...; in 3D prefixed by
    /// the vertebra (`vertebra 2 G`).
    pub fn state_label(self, i: usize) -> String {
        let layout = self.layout();
        let name = layout.coordinate_names()[layout.coordinate_of(i)];
        let quantity = if layout.is_velocity(i) {
            format!("d{name}/dt")
        } else {
            name.to_string()
        };
        match self {
            ModelId::Spine2D => quantity,
            ModelId::Spine3D => format!("vertebra {} {quantity}", layout.vertebra_of(i) + 1),
        }
    }

    /// Start values of the rest lengths: the inverse-statics rest lengths of the physical
    /// model at the rest pose (every tension at least 5 N, minimum sum of squared tensions),
    /// for both models. Falls back to the nominal r0 if the solver fails (it does not for the
    /// shipped geometry; a test checks that).
    pub fn start_rest_lengths(self) -> Vec<f64> {
        let p = self.physical_params();
        let nominal = p.nominal_rest_lengths();
        match SpineModel::new(p) {
            Ok(m) => m
                .inverse_statics(&m.rest_state(), &StaticsOptions::default())
                .map(|s| s.rest_lengths)
                .unwrap_or(nominal),
            Err(_) => nominal,
        }
    }

    /// Start value of `initial_state`: the rest pose at rest.
    pub fn start_state(self) -> Vec<f64> {
        let p = self.physical_params();
        match SpineModel::new(p) {
            Ok(m) => m.rest_state(),
            Err(_) => vec![0.0; self.n_states()],
        }
    }

    /// Default experiment: (stop time, communication step), s.
    pub fn default_experiment(self) -> (f64, f64) {
        match self {
            ModelId::Spine2D => (1.0, 1e-2),
            ModelId::Spine3D => (0.2, 1e-3),
        }
    }
}

/// What a value reference designates. Indices are 0-based here; names are 1-based.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VariableId {
    /// `time`, the independent variable.
    Time,
    /// `stiffness`, N/m (tunable).
    Stiffness,
    /// `damping`, N s/m (tunable).
    Damping,
    /// `gravity`, m/s².
    Gravity,
    /// `node_mass`, kg.
    NodeMass,
    /// `internal_step`, s.
    InternalStep,
    /// `variant`: 0 physical, 1 legacy.
    Variant,
    /// `integrator`: 0 Euler, 1 RK4, 2 legacy staging.
    Integrator,
    /// `noise_seed`.
    NoiseSeed,
    /// `noise` (Boolean).
    Noise,
    /// `max_internal_steps_per_communication_step`: the most internal steps one
    /// communication step may take (Integer, >= 1).
    MaxSteps,
    /// `rest_length[j]`, input, m.
    RestLength(usize),
    /// `state[i]`, output.
    State(usize),
    /// `tension[j]`, output, N.
    Tension(usize),
    /// `cable_length[j]`, output, m.
    CableLength(usize),
    /// `initial_state[i]`, parameter.
    InitialState(usize),
    /// `der(state[i])`, local: the time derivative of the state (for directional derivatives).
    Derivative(usize),
}

/// FMI causality.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// independent
    Independent,
    /// parameter
    Parameter,
    /// input
    Input,
    /// output
    Output,
    /// local
    Local,
}

/// FMI variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    /// fixed
    Fixed,
    /// tunable
    Tunable,
    /// continuous
    Continuous,
}

/// FMI initial.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    /// exact
    Exact,
    /// calculated
    Calculated,
}

/// Base type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    /// FMI 2 Real / FMI 3 Float64.
    Real,
    /// FMI 2 Integer / FMI 3 Int32.
    Integer,
    /// Boolean.
    Boolean,
}

/// A start value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    /// No start value.
    None,
    /// A real start value.
    Real(f64),
    /// An integer start value.
    Integer(i32),
    /// A Boolean start value.
    Boolean(bool),
}

/// One row of the variable table.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Name (structured naming, indices from 1).
    pub name: String,
    /// Value reference.
    pub vr: u32,
    /// What it designates.
    pub kind: VariableId,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// `initial` attribute, if written.
    pub initial: Option<Initial>,
    /// Type.
    pub ty: VarType,
    /// Start value.
    pub start: Start,
    /// Unit name (one of [`UNITS`]).
    pub unit: Option<&'static str>,
    /// Description.
    pub description: String,
}

/// The unit definitions: name and SI base exponents (kg, m, s, rad).
pub const UNITS: &[(&str, [i32; 4])] = &[
    ("s", [0, 0, 1, 0]),
    ("m", [0, 1, 0, 0]),
    ("rad", [0, 0, 0, 1]),
    ("m/s", [0, 1, -1, 0]),
    ("rad/s", [0, 0, -1, 1]),
    ("m/s2", [0, 1, -2, 0]),
    ("rad/s2", [0, 0, -2, 1]),
    ("kg", [1, 0, 0, 0]),
    ("N", [1, 1, -2, 0]),
    ("N/m", [1, 0, -2, 0]),
    ("N.s/m", [1, 0, -1, 0]),
];

const VR_STIFFNESS: u32 = 1;
const VR_DAMPING: u32 = 2;
const VR_GRAVITY: u32 = 3;
const VR_NODE_MASS: u32 = 4;
const VR_INTERNAL_STEP: u32 = 5;
const VR_VARIANT: u32 = 6;
const VR_INTEGRATOR: u32 = 7;
const VR_NOISE_SEED: u32 = 8;
const VR_NOISE: u32 = 9;
const VR_MAX_STEPS: u32 = 10;
/// Default of `max_internal_steps_per_communication_step`: 10^7 internal steps, a few seconds
/// of work for the 3D model (the slowest step, ~0.5 us with RK4), far more than any sensible
/// communication step needs (10^4 s of the 2D model at its default h = 1e-3 s).
pub const DEFAULT_MAX_STEPS: i32 = 10_000_000;

/// The smallest accepted `internal_step`, s. Time is `t0 + n h` with the step count n exact in
/// f64 (n < 9e15), so h = 1e-9 s still covers 9e6 s; below it a second of simulated time would
/// need more than 10^9 internal steps (minutes of CPU even for the 2D model), and the stiffest
/// cable mode of the spine (about 1 ms) is resolved six orders of magnitude before that.
pub const MIN_INTERNAL_STEP: f64 = 1e-9;

/// The largest internal-step count (time `t0 + n h` keeps n exact in f64 below 2^53).
pub const MAX_TOTAL_STEPS: u64 = 9_000_000_000_000_000;

/// Block bases of the indexed variables (block size 1000 > any count).
const BLOCK: u32 = 1000;
const B_REST: u32 = 1000;
const B_STATE: u32 = 2000;
const B_TENSION: u32 = 3000;
const B_LENGTH: u32 = 4000;
const B_INITIAL: u32 = 5000;
const B_DERIVATIVE: u32 = 6000;

impl VariableId {
    /// The value reference.
    pub fn vr(self) -> u32 {
        match self {
            VariableId::Time => 0,
            VariableId::Stiffness => VR_STIFFNESS,
            VariableId::Damping => VR_DAMPING,
            VariableId::Gravity => VR_GRAVITY,
            VariableId::NodeMass => VR_NODE_MASS,
            VariableId::InternalStep => VR_INTERNAL_STEP,
            VariableId::Variant => VR_VARIANT,
            VariableId::Integrator => VR_INTEGRATOR,
            VariableId::NoiseSeed => VR_NOISE_SEED,
            VariableId::Noise => VR_NOISE,
            VariableId::MaxSteps => VR_MAX_STEPS,
            VariableId::RestLength(j) => B_REST + j as u32,
            VariableId::State(i) => B_STATE + i as u32,
            VariableId::Tension(j) => B_TENSION + j as u32,
            VariableId::CableLength(j) => B_LENGTH + j as u32,
            VariableId::InitialState(i) => B_INITIAL + i as u32,
            VariableId::Derivative(i) => B_DERIVATIVE + i as u32,
        }
    }

    /// Decode a value reference of `model` (None if it designates nothing).
    #[inline]
    pub fn from_vr(model: ModelId, vr: u32, n_states: usize, n_cables: usize) -> Option<VariableId> {
        let _ = model;
        let (block, idx) = (vr / BLOCK * BLOCK, (vr % BLOCK) as usize);
        Some(match block {
            0 => match vr {
                0 => VariableId::Time,
                VR_STIFFNESS => VariableId::Stiffness,
                VR_DAMPING => VariableId::Damping,
                VR_GRAVITY => VariableId::Gravity,
                VR_NODE_MASS => VariableId::NodeMass,
                VR_INTERNAL_STEP => VariableId::InternalStep,
                VR_VARIANT => VariableId::Variant,
                VR_INTEGRATOR => VariableId::Integrator,
                VR_NOISE_SEED => VariableId::NoiseSeed,
                VR_NOISE => VariableId::Noise,
                VR_MAX_STEPS => VariableId::MaxSteps,
                _ => return None,
            },
            B_REST if idx < n_cables => VariableId::RestLength(idx),
            B_STATE if idx < n_states => VariableId::State(idx),
            B_TENSION if idx < n_cables => VariableId::Tension(idx),
            B_LENGTH if idx < n_cables => VariableId::CableLength(idx),
            B_INITIAL if idx < n_states => VariableId::InitialState(idx),
            B_DERIVATIVE if idx < n_states => VariableId::Derivative(idx),
            _ => return None,
        })
    }

    /// The variable name.
    pub fn name(self) -> String {
        match self {
            VariableId::Time => "time".into(),
            VariableId::Stiffness => "stiffness".into(),
            VariableId::Damping => "damping".into(),
            VariableId::Gravity => "gravity".into(),
            VariableId::NodeMass => "node_mass".into(),
            VariableId::InternalStep => "internal_step".into(),
            VariableId::Variant => "variant".into(),
            VariableId::Integrator => "integrator".into(),
            VariableId::NoiseSeed => "noise_seed".into(),
            VariableId::Noise => "noise".into(),
            VariableId::MaxSteps => "max_internal_steps_per_communication_step".into(),
            VariableId::RestLength(j) => format!("rest_length[{}]", j + 1),
            VariableId::State(i) => format!("state[{}]", i + 1),
            VariableId::Tension(j) => format!("tension[{}]", j + 1),
            VariableId::CableLength(j) => format!("cable_length[{}]", j + 1),
            VariableId::InitialState(i) => format!("initial_state[{}]", i + 1),
            VariableId::Derivative(i) => format!("der(state[{}])", i + 1),
        }
    }

    /// The base type.
    pub fn ty(self) -> VarType {
        match self {
            VariableId::Variant | VariableId::Integrator | VariableId::NoiseSeed | VariableId::MaxSteps => {
                VarType::Integer
            }
            VariableId::Noise => VarType::Boolean,
            _ => VarType::Real,
        }
    }
}

/// Integer code of a variant (the `variant` parameter).
pub fn variant_code(v: Variant) -> i32 {
    match v {
        Variant::Physical => 0,
        _ => 1,
    }
}

/// Integer code of an integrator (the `integrator` parameter).
pub fn integrator_code(i: Integrator) -> i32 {
    match i {
        Integrator::Euler => 0,
        Integrator::Rk4 => 1,
        Integrator::LegacyStaging => 2,
    }
}

/// The integrator of a code.
pub fn integrator_from_code(code: i32) -> Option<Integrator> {
    match code {
        0 => Some(Integrator::Euler),
        1 => Some(Integrator::Rk4),
        2 => Some(Integrator::LegacyStaging),
        _ => None,
    }
}

/// The full variable table of `model`, in ModelVariables order.
pub fn variables(model: ModelId) -> Vec<Variable> {
    let p = model.physical_params();
    let (ns, nc) = (p.n_states(), p.n_cables());
    let rest = model.start_rest_lengths();
    let x0 = model.start_state();
    let mut v = Vec::new();
    let mut push = |kind: VariableId,
                    causality: Causality,
                    variability: Variability,
                    initial: Option<Initial>,
                    start: Start,
                    unit: Option<&'static str>,
                    description: String| {
        v.push(Variable {
            name: kind.name(),
            vr: kind.vr(),
            kind,
            causality,
            variability,
            initial,
            ty: kind.ty(),
            start,
            unit,
            description,
        })
    };
    use Causality::*;
    use Variability::*;
    let par = Some(Initial::Exact);
    let calc = Some(Initial::Calculated);
    push(
        VariableId::Time,
        Independent,
        Continuous,
        None,
        Start::None,
        Some("s"),
        "Simulation time".into(),
    );
    push(
        VariableId::Stiffness,
        Parameter,
        Tunable,
        par,
        Start::Real(p.stiffness),
        Some("N/m"),
        "Cable stiffness k".into(),
    );
    push(
        VariableId::Damping,
        Parameter,
        Tunable,
        par,
        Start::Real(p.damping),
        Some("N.s/m"),
        "Cable damping c".into(),
    );
    push(
        VariableId::Gravity,
        Parameter,
        Fixed,
        par,
        Start::Real(p.gravity),
        Some("m/s2"),
        "Gravitational acceleration along -z".into(),
    );
    push(
        VariableId::NodeMass,
        Parameter,
        Fixed,
        par,
        Start::Real(p.node_mass),
        Some("kg"),
        "Mass of every node".into(),
    );
    push(
        VariableId::InternalStep,
        Parameter,
        Fixed,
        par,
        Start::Real(p.internal_step),
        Some("s"),
        "Fixed internal integration step h (>= 1e-9 s); a communication step that is not a whole number \
         of h ends at the grid point t0 + n h nearest its end (a Warning is logged once per run)"
            .into(),
    );
    push(
        VariableId::Variant,
        Parameter,
        Fixed,
        par,
        Start::Integer(variant_code(p.variant)),
        None,
        format!(
            "Cable law: 0 physical, 1 legacy ({})",
            match model {
                ModelId::Spine2D => "tcst2018",
                ModelId::Spine3D => "acc2017",
            }
        ),
    );
    push(
        VariableId::Integrator,
        Parameter,
        Fixed,
        par,
        Start::Integer(integrator_code(p.integrator)),
        None,
        "Integrator: 0 forward Euler, 1 RK4, 2 legacy staging".into(),
    );
    push(
        VariableId::Noise,
        Parameter,
        Fixed,
        par,
        Start::Boolean(p.noise.enabled),
        None,
        "Additive seeded state disturbance after every control period".into(),
    );
    push(
        VariableId::NoiseSeed,
        Parameter,
        Fixed,
        par,
        Start::Integer(p.noise.seed as i32),
        None,
        "Seed of the disturbance (>= 0)".into(),
    );
    push(
        VariableId::MaxSteps,
        Parameter,
        Fixed,
        par,
        Start::Integer(DEFAULT_MAX_STEPS),
        None,
        format!(
            "Most internal steps one communication step may take (>= 1); a longer step is refused \
             with Error instead of running unbounded (default {DEFAULT_MAX_STEPS})"
        ),
    );
    for j in 0..nc {
        push(
            VariableId::RestLength(j),
            Input,
            Continuous,
            None,
            Start::Real(rest[j]),
            Some("m"),
            format!("Rest length of cable {}", j + 1),
        );
    }
    for i in 0..ns {
        push(
            VariableId::State(i),
            Output,
            Continuous,
            calc,
            Start::None,
            Some(model.state_unit(i)),
            format!("State: {}", model.state_label(i)),
        );
    }
    for j in 0..nc {
        push(
            VariableId::Tension(j),
            Output,
            Continuous,
            calc,
            Start::None,
            Some("N"),
            format!("Tension of cable {}", j + 1),
        );
    }
    for j in 0..nc {
        push(
            VariableId::CableLength(j),
            Output,
            Continuous,
            calc,
            Start::None,
            Some("m"),
            format!("Length of cable {}", j + 1),
        );
    }
    for i in 0..ns {
        push(
            VariableId::InitialState(i),
            Parameter,
            Fixed,
            par,
            Start::Real(x0[i]),
            Some(model.state_unit(i)),
            format!("Initial state: {}", model.state_label(i)),
        );
    }
    for i in 0..ns {
        push(
            VariableId::Derivative(i),
            Local,
            Continuous,
            calc,
            Start::None,
            Some(model.derivative_unit(i)),
            format!("Time derivative of state[{}]", i + 1),
        );
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vr_decoding_inverts_the_table() {
        for m in ModelId::ALL {
            let (ns, nc) = (m.n_states(), m.n_cables());
            let table = variables(m);
            assert_eq!(table.len(), 11 + 3 * nc + 3 * ns);
            for v in &table {
                assert_eq!(VariableId::from_vr(m, v.vr, ns, nc), Some(v.kind), "{}", v.name);
            }
            let known: std::collections::HashSet<u32> = table.iter().map(|v| v.vr).collect();
            assert_eq!(known.len(), table.len(), "value references are unique");
            for vr in 0..8000 {
                if !known.contains(&vr) {
                    assert_eq!(VariableId::from_vr(m, vr, ns, nc), None, "vr {vr}");
                }
            }
        }
    }

    #[test]
    fn start_rest_lengths_come_from_inverse_statics() {
        for m in ModelId::ALL {
            let p = m.physical_params();
            let model = SpineModel::new(p.clone()).unwrap();
            let s = model
                .inverse_statics(&model.rest_state(), &StaticsOptions::default())
                .unwrap();
            assert_eq!(m.start_rest_lengths(), s.rest_lengths);
            assert!(s.rest_lengths.iter().all(|&r| r > 0.0));
        }
    }

    #[test]
    fn tokens_select_models() {
        for m in ModelId::ALL {
            assert_eq!(ModelId::from_token(m.token()), Some(m));
        }
        assert_eq!(ModelId::from_token("{nope}"), None);
    }
}
