//! Tracking error of a vertebra against a reference state: the one definition every face
//! (the benchmark's runner, the environments' rewards and infos, the report) uses.

use crate::layout::StateLayout;

/// How far one vertebra is from where the reference puts it, at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackingError {
    /// Euclidean distance of the vertebra's centre from the reference's (2D: in x–z; 3D: in
    /// x–y–z), m.
    pub position_m: f64,
    /// Absolute error of the bending angle (2D θ, 3D G), rad.
    pub angle_rad: f64,
}

impl StateLayout {
    /// The tracking error of `vertebra` in `state` against `reference` (both full states of
    /// this layout). The positions' squares are summed in coordinate order, so every caller
    /// gets the same rounding.
    pub fn tracking_error(&self, vertebra: usize, state: &[f64], reference: &[f64]) -> TrackingError {
        let position_m = self
            .positions(vertebra)
            .map(|i| (state[i] - reference[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        let a = self.bend_angle(vertebra);
        TrackingError {
            position_m,
            angle_rad: (state[a] - reference[a]).abs(),
        }
    }
}
