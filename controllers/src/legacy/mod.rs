//! The original controllers as they ran (presets `tcst2018` and `acc2017`) and the one table
//! of the published figures they are compared with.
//!
//! * [`tcst2018`]: the 2018 reference-input MPC of the published 2D run, as coded (§6.1 of the
//!   original-model spec), with the original inverse statics (§4.2) as its reference input.
//! * [`acc2017`]: the ACC 2017 smoothing MPC's LP, as coded (§6.2).

pub(crate) mod acc2017;
pub(crate) mod tcst2018;

pub use tcst2018::tcst2018_reference_inputs;

/// One published figure of the original runs (§7 of the original-model spec, computed from
/// the original `.mat` result files), keyed by the [`crate::Metrics`] field it compares with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PublishedFigure {
    /// The task the reproduction runs.
    pub task: &'static str,
    /// The policy spec that reproduces it.
    pub policy: &'static str,
    /// With the §8 noise (disturbance).
    pub noise: bool,
    /// The [`crate::Metrics`] field (`top_rms_position_error_m`), or for per-vertebra fields
    /// the field with the vertebra index (`rms_position_error_m[2]`).
    pub metric: &'static str,
    /// The published value, in the metric's SI unit.
    pub value: f64,
    /// Where it comes from.
    pub source: &'static str,
}

const ACC: &str = "ACC 2017, ultra-spine-mpc_data_23-Feb-2017_15-47-24.mat (no noise) / 15-57-13 (noise)";
const TCST: &str = "T-CST 2018, mpc_2d_tcst_nodisturb_2018-05-18_333pm.mat / _disturb_..._312pm.mat";

/// The published figures, the one place they are written down (the report and the tests
/// read them from here).
pub fn published_figures() -> &'static [PublishedFigure] {
    const fn fig(
        task: &'static str,
        policy: &'static str,
        noise: bool,
        metric: &'static str,
        value: f64,
    ) -> PublishedFigure {
        let source = if task.as_bytes()[4] == b'3' { ACC } else { TCST };
        PublishedFigure {
            task,
            policy,
            noise,
            metric,
            value,
            source,
        }
    }
    const S: &str = "smoothing-mpc@acc2017";
    const R: &str = "reference-mpc@tcst2018";
    const L3: &str = "bend3d-legacy";
    const L2: &str = "bend2d-legacy";
    const TABLE: [PublishedFigure; 22] = [
        // 3D, §7.1: RMS of the position-error norm (m) and of e_x (m), e_G (rad) per vertebra.
        fig(L3, S, false, "top_rms_position_error_m", 4.9e-3),
        fig(L3, S, false, "top_max_position_error_m", 1.16e-2),
        fig(L3, S, false, "rms_position_error_m[0]", 2.3e-4),
        fig(L3, S, false, "rms_position_error_m[1]", 9.8e-4),
        fig(L3, S, false, "rms_position_error_m[2]", 4.9e-3),
        fig(L3, S, false, "rms_ex_m[0]", 0.019e-2),
        fig(L3, S, false, "rms_ex_m[1]", 0.098e-2),
        fig(L3, S, false, "rms_ex_m[2]", 0.486e-2),
        fig(L3, S, false, "rms_eG_rad[0]", 0.878 * DEG),
        fig(L3, S, false, "rms_eG_rad[1]", 0.893 * DEG),
        fig(L3, S, false, "rms_eG_rad[2]", 1.142 * DEG),
        fig(L3, S, true, "top_rms_position_error_m", 6.0e-3),
        fig(L3, S, true, "top_max_position_error_m", 1.35e-2),
        fig(L3, S, true, "rms_ex_m[2]", 0.583e-2),
        fig(L3, S, true, "rms_eG_rad[2]", 1.243 * DEG),
        // 2D, §7.2.
        fig(L2, R, false, "top_rms_position_error_m", 8.9e-4),
        fig(L2, R, false, "rms_ex_m[0]", 0.0885e-2),
        fig(L2, R, false, "rms_ez_m[0]", 0.0119e-2),
        fig(L2, R, false, "rms_etheta_rad[0]", 0.512 * DEG),
        fig(L2, R, false, "final_ex_m[0]", 0.197e-2),
        fig(L2, R, true, "top_rms_position_error_m", 9.2e-4),
        fig(L2, R, true, "rms_ex_m[0]", 0.0909e-2),
    ];
    &TABLE
}

const DEG: f64 = std::f64::consts::PI / 180.0;

/// The published figure for (`task`, `policy` spec, `noise`, `metric`), if any.
pub fn published(task: &str, policy: &str, noise: bool, metric: &str) -> Option<f64> {
    published_figures()
        .iter()
        .find(|f| f.task == task && f.policy == policy && f.noise == noise && f.metric == metric)
        .map(|f| f.value)
}
