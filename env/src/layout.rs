//! `StateLayout`: the core's state layout for Python, so the package, its report and user
//! code read state indices from the one place that defines them.

use pyo3::prelude::*;
use ultraspine_core::{ModelKind, StateLayout, TaskName};

use crate::errors::{to_py, value_error};

/// Where each quantity sits in a state vector of the 2D or 3D spine (the core's layout).
///
/// `StateLayout(model, vertebrae)`: `model` `"2d"` or `"3d"`; or `StateLayout.of_task(task,
/// vertebrae=3)`. Vertebrae are numbered from 0 (the bottom moving vertebra) to
/// `top_vertebra`; each method taking a vertebra raises `IndexError` beyond it. Index lists
/// are plain Python lists, usable for numpy fancy indexing.
#[pyclass(name = "StateLayout", module = "ultraspine._core", frozen, eq)]
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct PyStateLayout(StateLayout);

fn parse_model(model: &str) -> PyResult<ModelKind> {
    match model {
        "2d" => Ok(ModelKind::Spine2d),
        "3d" => Ok(ModelKind::Spine3d),
        other => Err(value_error(format!("model must be \"2d\" or \"3d\", got {other:?}"))),
    }
}

impl From<StateLayout> for PyStateLayout {
    fn from(layout: StateLayout) -> Self {
        Self(layout)
    }
}

impl PyStateLayout {
    fn vertebra(&self, vertebra: usize) -> PyResult<usize> {
        if vertebra < self.0.vertebrae() {
            Ok(vertebra)
        } else {
            Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "vertebra {vertebra} out of range: the spine has {} moving vertebrae (0 to {})",
                self.0.vertebrae(),
                self.0.top_vertebra()
            )))
        }
    }

    fn index(&self, index: usize) -> PyResult<usize> {
        if index < self.0.state_len() {
            Ok(index)
        } else {
            Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "state index {index} beyond the state of length {}",
                self.0.state_len()
            )))
        }
    }
}

#[pymethods]
impl PyStateLayout {
    #[new]
    fn new(model: &str, vertebrae: usize) -> PyResult<Self> {
        let model = parse_model(model)?;
        let max = match model {
            ModelKind::Spine2d => 1,
            ModelKind::Spine3d => ultraspine_core::MAX_VERTEBRAE,
        };
        if !(1..=max).contains(&vertebrae) {
            return Err(value_error(format!(
                "vertebrae must be in 1..={max} for this model, got {vertebrae}"
            )));
        }
        Ok(Self(StateLayout::new(model, vertebrae)))
    }

    /// The layout of a task's spine (`vertebrae` is ignored for 2D tasks).
    #[staticmethod]
    #[pyo3(signature = (task, vertebrae = 3))]
    fn of_task(task: &str, vertebrae: usize) -> PyResult<Self> {
        let name: TaskName = task.parse().map_err(to_py)?;
        match name.model() {
            ModelKind::Spine2d => Self::new("2d", 1),
            ModelKind::Spine3d => Self::new("3d", vertebrae),
        }
    }

    /// `"2d"` or `"3d"`.
    #[getter]
    fn model(&self) -> &'static str {
        match self.0.model() {
            ModelKind::Spine2d => "2d",
            ModelKind::Spine3d => "3d",
        }
    }

    /// Number of moving vertebrae.
    #[getter]
    fn vertebrae(&self) -> usize {
        self.0.vertebrae()
    }

    /// The top moving vertebra (`vertebrae - 1`).
    #[getter]
    fn top_vertebra(&self) -> usize {
        self.0.top_vertebra()
    }

    /// Length of the state vector.
    #[getter]
    fn state_len(&self) -> usize {
        self.0.state_len()
    }

    /// Coordinates of one vertebra: 3 (2D) or 6 (3D).
    #[getter]
    fn dof_per_vertebra(&self) -> usize {
        self.0.dof_per_vertebra()
    }

    /// Position coordinates of one vertebra: 2 (2D) or 3 (3D).
    #[getter]
    fn positions_per_vertebra(&self) -> usize {
        self.0.positions_per_vertebra()
    }

    /// Names of one vertebra's coordinates in block order: `["x", "z", "theta"]` or
    /// `["x", "y", "z", "T", "G", "P"]`.
    #[getter]
    fn coordinate_names(&self) -> Vec<&'static str> {
        self.0.coordinate_names().to_vec()
    }

    /// The whole block of a vertebra (coordinates, then velocities).
    fn block(&self, vertebra: usize) -> PyResult<Vec<usize>> {
        Ok(self.0.block(self.vertebra(vertebra)?).collect())
    }

    /// A vertebra's coordinates: positions, then angles.
    fn coordinates(&self, vertebra: usize) -> PyResult<Vec<usize>> {
        Ok(self.0.coordinates(self.vertebra(vertebra)?).collect())
    }

    /// A vertebra's velocities, in the order of `coordinates`.
    fn velocities(&self, vertebra: usize) -> PyResult<Vec<usize>> {
        Ok(self.0.velocities(self.vertebra(vertebra)?).collect())
    }

    /// A vertebra's positions: 2D x, z; 3D x, y, z.
    fn positions(&self, vertebra: usize) -> PyResult<Vec<usize>> {
        Ok(self.0.positions(self.vertebra(vertebra)?).collect())
    }

    /// A vertebra's angles: 2D θ; 3D T, G, P.
    fn angles(&self, vertebra: usize) -> PyResult<Vec<usize>> {
        Ok(self.0.angles(self.vertebra(vertebra)?).collect())
    }

    /// The rates of a vertebra's positions, in the order of `positions`.
    fn position_rates(&self, vertebra: usize) -> PyResult<Vec<usize>> {
        Ok(self.0.position_rates(self.vertebra(vertebra)?).collect())
    }

    /// The rates of a vertebra's angles, in the order of `angles`.
    fn angle_rates(&self, vertebra: usize) -> PyResult<Vec<usize>> {
        Ok(self.0.angle_rates(self.vertebra(vertebra)?).collect())
    }

    /// A vertebra's x position.
    fn x_position(&self, vertebra: usize) -> PyResult<usize> {
        Ok(self.0.x_position(self.vertebra(vertebra)?))
    }

    /// A vertebra's height z.
    fn height(&self, vertebra: usize) -> PyResult<usize> {
        Ok(self.0.height(self.vertebra(vertebra)?))
    }

    /// A vertebra's bending angle (2D θ, 3D G).
    fn bend_angle(&self, vertebra: usize) -> PyResult<usize> {
        Ok(self.0.bend_angle(self.vertebra(vertebra)?))
    }

    /// The vertebra a state index belongs to.
    fn vertebra_of(&self, index: usize) -> PyResult<usize> {
        Ok(self.0.vertebra_of(self.index(index)?))
    }

    /// Which coordinate (position in `coordinate_names`) a state index is, or is the rate of.
    fn coordinate_of(&self, index: usize) -> PyResult<usize> {
        Ok(self.0.coordinate_of(self.index(index)?))
    }

    /// Whether a state index is a velocity.
    fn is_velocity(&self, index: usize) -> PyResult<bool> {
        Ok(self.0.is_velocity(self.index(index)?))
    }

    /// Whether a state index is an angle or an angle's rate.
    fn is_angle(&self, index: usize) -> PyResult<bool> {
        Ok(self.0.is_angle(self.index(index)?))
    }

    /// Pickles as its constructor call (environments holding a layout pickle).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, pyo3::types::PyType>, (&'static str, usize))> {
        let me = slf.get();
        Ok((slf.get_type(), (me.model(), me.0.vertebrae())))
    }

    fn __repr__(&self) -> String {
        format!("StateLayout({:?}, {})", self.model(), self.0.vertebrae())
    }
}
