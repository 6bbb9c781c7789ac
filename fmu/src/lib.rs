//! # ultraspine-fmu
//!
//! FMI 2.0 and FMI 3.0 co-simulation FMUs of the ULTRA Spine (`UltraSpine2D`, `UltraSpine3D`)
//! over `ultraspine-core`. One shared library exports both C APIs (`fmi2*` and `fmi3*`); it is
//! copied into each FMU under the model identifier, and the GUID / instantiation token picks
//! the model at instantiation. See `fmu/README.md` for the design.
//!
//! * [`vars`]: the variable table, the single source of the model descriptions.
//! * [`instance`]: the version-independent instance (state machine, dispatch, step, FMU
//!   state, derivatives); [`serial`]: the serialized FMU-state format.
//! * [`fmi2`], [`fmi3`]: the C APIs, thin shims over [`shims`] (the export bodies both share) and
//!   [`ffi`] (guards, handles, checked arguments, the status mapping).
//! * [`xml`]: the model-description generator.

#![deny(clippy::undocumented_unsafe_blocks)]

pub mod ffi;
pub mod fmi2;
pub mod fmi3;
pub mod instance;
pub mod serial;
pub mod shims;
pub mod vars;
pub mod xml;

pub use instance::{FmuError, Instance, Status};
pub use vars::{ModelId, Variable, VariableId, variables};
