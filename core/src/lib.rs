//! # ultraspine-core
//!
//! The dynamics of the ULTRA Spine tensegrity robot: rigid vertebrae made of point masses,
//! held apart by elastic cables whose rest lengths are the inputs. This crate is the one
//! place the physics lives; the FMUs, the Gymnasium environment and the controllers are thin
//! adapters over it. It does no I/O, printing or FFI and holds no global state.
//!
//! * [`SpineParams`]: documented parameters with the original defaults, `validate()`, and a
//!   TOML/JSON form. [`SpineModel`]: the validated model, stateless, with the equations of
//!   motion generic over [`Real`]. [`Spine`]: model + state + clock + disturbance.
//! * Variants ([`Variant`]): `physical` (default) and the legacy `tcst2018` (2D) and
//!   `acc2017` (3D) that reproduce the original MATLAB code exactly.
//! * Integrators ([`Integrator`]): forward Euler, classical RK4, the original staging. Plain
//!   `f64` simulation of the physical variant with Euler or RK4 runs on a specialised kernel
//!   built once per model ([`SpineModel::uses_kernel`]); everything else, and every dual-number
//!   evaluation, on the generic code ([`SpineModel::integrate_generic`]).
//! * Exact Jacobians of the continuous and discrete dynamics ([`Linearization`]): for the
//!   kernel's models by its hand-written tangent-linear code chained through the integrator's
//!   stages, for every other model by forward-mode automatic differentiation ([`Dual`]).
//! * Inverse statics on clarabel ([`SpineModel::inverse_statics`]), bending references
//!   ([`bending_reference`]) and tasks ([`Task`]).
//!
//! Units: SI throughout (m, kg, s, rad, N). State per moving vertebra: 2D `[x, z, θ, ẋ, ż, θ̇]`,
//! 3D `[x y z T G P ẋ ẏ ż Ṫ Ġ Ṗ]`, bottom vertebra first ([`StateLayout`] says where
//! each quantity sits). Input: every cable's rest length, m.

mod error;
mod integrator;
mod jacobian;
mod kernel;
mod kernel_jacobian;
mod lanes;
mod layout;
pub mod math;
mod model;
mod noise;
mod params;
mod reference;
mod scalar;
mod sim;
mod statics;
mod task;
mod tracking;
mod trig;

pub use error::{DivergenceCause, SpineError};
pub use jacobian::{Linearization, TangentOutputs, Tangents};
pub use kernel_jacobian::DerivativeTangent;
pub use lanes::{LANES, LanePath};
pub use layout::StateLayout;
pub use model::{MAX_CABLES, MAX_STATES, SpineModel};
pub use noise::Disturbance;
pub use params::{
    CableKind, CableSpec, HALF_HEIGHT, Integrator, LEG_HALF_WIDTH, MAX_NODES, MAX_VERTEBRAE, ModelKind, NodeRef,
    NoiseKind, NoiseParams, SpineParams, Variant,
};
pub use reference::{
    DEFAULT_BEND_DURATION, DEFAULT_CONTROL_PERIOD, DEFAULT_HOLD_DURATION, Reference, Timing, bending_reference,
    final_bend_angle,
};
pub use scalar::{Dual, Real};
pub use sim::Spine;
pub use statics::{StaticSolution, StaticsOptions};
pub use task::{Task, TaskName};
pub use tracking::TrackingError;
