//! `state_layout(model, vertebrae)`: the core's [`StateLayout`] as a Python dict, so Python
//! (the report's figures) finds each quantity in a state vector without its own index rules.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use ultraspine_core::{MAX_VERTEBRAE, ModelKind, SpineParams, StateLayout};

use crate::errors::{to_py, value_error};

/// Names of a vertebra's positions and angles, in state order (the core's layout table).
fn coordinate_names(model: ModelKind) -> (&'static [&'static str], &'static [&'static str]) {
    match model {
        ModelKind::Spine2d => (&["x", "z"], &["θ"]),
        ModelKind::Spine3d => (&["x", "y", "z"], &["T", "G", "P"]),
    }
}

/// `state_layout(model, vertebrae=1)`: where each quantity sits in the state vector of
/// `vertebrae` moving vertebrae of `model` (`"2d"` or `"3d"`): `state_len`, `dof`, the
/// `position_names` and `angle_names` of one vertebra, and per vertebra (bottom first) the
/// state indices of its `positions`, `angles`, `position_rates` and `angle_rates` and of its
/// `x_position`, `height` and `bend_angle`. A count the model does not take is a ValueError.
#[pyfunction]
#[pyo3(signature = (model, vertebrae = 1))]
pub fn state_layout<'py>(py: Python<'py>, model: &str, vertebrae: usize) -> PyResult<Bound<'py, PyDict>> {
    // The parameters' validation decides which counts the model takes; the 3D spine is built
    // with at most one vertebra too many, so a huge count is refused without allocating.
    let mut params = match model {
        "2d" => SpineParams::spine2d(),
        "3d" => SpineParams::spine3d(vertebrae.min(MAX_VERTEBRAE + 1)),
        _ => return Err(value_error(format!("model must be '2d' or '3d', got {model:?}"))),
    };
    params.vertebrae = vertebrae;
    params.validate().map_err(to_py)?;
    let layout = StateLayout::of(&params);
    let (position_names, angle_names) = coordinate_names(layout.model());
    let per_vertebra = |f: &dyn Fn(usize) -> Vec<usize>| (0..layout.vertebrae()).map(f).collect::<Vec<_>>();
    let d = PyDict::new(py);
    d.set_item("model", model)?;
    d.set_item("vertebrae", layout.vertebrae())?;
    d.set_item("state_len", layout.state_len())?;
    d.set_item("dof", layout.dof_per_vertebra())?;
    d.set_item("position_names", position_names.to_vec())?;
    d.set_item("angle_names", angle_names.to_vec())?;
    d.set_item("positions", per_vertebra(&|v| layout.positions(v).collect()))?;
    d.set_item("angles", per_vertebra(&|v| layout.angles(v).collect()))?;
    d.set_item("position_rates", per_vertebra(&|v| layout.position_rates(v).collect()))?;
    d.set_item("angle_rates", per_vertebra(&|v| layout.angle_rates(v).collect()))?;
    let single = |f: &dyn Fn(usize) -> usize| (0..layout.vertebrae()).map(f).collect::<Vec<_>>();
    d.set_item("x_position", single(&|v| layout.x_position(v)))?;
    d.set_item("height", single(&|v| layout.height(v)))?;
    d.set_item("bend_angle", single(&|v| layout.bend_angle(v)))?;
    Ok(d)
}
