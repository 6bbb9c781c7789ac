//! The bending reference of product.md §2 and original-model.md §5.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::layout::StateLayout;
use crate::math;
use crate::params::ModelKind;

/// Timing of a bending reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Timing {
    /// The original timing: 3D 80 points 1 ms apart; 2D 404 points 10 µs apart. Positions
    /// and angles as the original; velocities as forward differences (the original 2D
    /// reference's rule; the original 3D reference left them at zero).
    Paper,
    /// The product's timing: a quintic (minimum-jerk) bend over [`DEFAULT_BEND_DURATION`],
    /// then a hold for [`DEFAULT_HOLD_DURATION`], sampled every [`DEFAULT_CONTROL_PERIOD`],
    /// with exact velocities.
    Default,
}

/// Duration of the bend in the default timing, s.
pub const DEFAULT_BEND_DURATION: f64 = 0.5;
/// Hold at the final pose after the bend in the default timing, s.
pub const DEFAULT_HOLD_DURATION: f64 = 0.1;
/// Control period (reference sample spacing) of the default timing, s.
pub const DEFAULT_CONTROL_PERIOD: f64 = 1e-3;

/// A sampled reference trajectory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// Sample spacing, s.
    pub dt: f64,
    /// One full state per sample (product.md §1 layout).
    pub states: Vec<Vec<f64>>,
}

impl Reference {
    /// Sample `k`, held at the last one beyond the end (for horizons that look ahead).
    pub fn state(&self, k: usize) -> &[f64] {
        &self.states[k.min(self.states.len() - 1)]
    }
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.states.len()
    }
    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }
}

/// Final bending angle of moving vertebra `i` (1-based) of `n`: `−(π/8) / (1 + (n − i)/2)`.
pub fn final_bend_angle(i: usize, n: usize) -> f64 {
    -(PI / 8.0) / (1.0 + (n - i) as f64 / 2.0)
}

/// MATLAB/Octave `linspace(0, end, n)`: `k · end/(n − 1)`, the last point exactly `end`.
fn linspace(end: f64, n: usize) -> Vec<f64> {
    let delta = end / (n - 1) as f64;
    let mut v: Vec<f64> = (0..n).map(|k| k as f64 * delta).collect();
    v[n - 1] = end;
    v
}

/// Minimum-jerk profile s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on [0, 1] and its time derivative.
fn min_jerk(t: f64, duration: f64) -> (f64, f64) {
    let tau = (t / duration).clamp(0.0, 1.0);
    let s = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
    let ds = if t >= duration {
        0.0
    } else {
        30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / duration
    };
    (s, ds)
}

/// The bending reference for `model` with `n` moving vertebrae (2D: n = 1; its vertebra
/// follows the bottom vertebra's arc of the three-vertebra spine, to −π/16).
pub fn bending_reference(model: ModelKind, n: usize, timing: Timing) -> Reference {
    let layout = StateLayout::new(model, n);
    match (model, timing) {
        (ModelKind::Spine2d, Timing::Paper) => {
            let dt = 1e-5;
            let beta = linspace(final_bend_angle(1, 3), 404);
            // The single vertebra's coordinates [x, z, θ] along the arc.
            let pos: Vec<[f64; 3]> = beta
                .iter()
                .map(|&b| [0.1 * math::sin(b), 0.1 * math::cos(b), -b])
                .collect();
            let states = (0..pos.len())
                .map(|k| {
                    let (a, b) = if k + 1 < pos.len() { (k, k + 1) } else { (k - 1, k) };
                    let mut x = vec![0.0; layout.state_len()];
                    for (i, q) in layout.coordinates(0).enumerate() {
                        x[q] = pos[k][i];
                        x[layout.rate_of(q)] = (pos[b][i] - pos[a][i]) / dt;
                    }
                    x
                })
                .collect();
            Reference { dt, states }
        }
        (ModelKind::Spine2d, Timing::Default) => {
            let bf = final_bend_angle(1, 3);
            let states = default_times()
                .map(|t| {
                    let (s, ds) = min_jerk(t, DEFAULT_BEND_DURATION);
                    let (b, db) = (bf * s, bf * ds);
                    let mut x = vec![0.0; layout.state_len()];
                    x[layout.x_position(0)] = 0.1 * math::sin(b);
                    x[layout.height(0)] = 0.1 * math::cos(b);
                    x[layout.bend_angle(0)] = -b;
                    x[layout.rate_of(layout.x_position(0))] = 0.1 * math::cos(b) * db;
                    x[layout.height_rate(0)] = -0.1 * math::sin(b) * db;
                    x[layout.bend_angle_rate(0)] = -db;
                    x
                })
                .collect();
            Reference {
                dt: DEFAULT_CONTROL_PERIOD,
                states,
            }
        }
        (ModelKind::Spine3d, Timing::Paper) => {
            let dt = 1e-3;
            let betas: Vec<Vec<f64>> = (1..=n).map(|i| linspace(final_bend_angle(i, n), 80)).collect();
            let pose = |k: usize| {
                let mut x = vec![0.0; layout.state_len()];
                for i in 0..n {
                    let (r, b) = (0.1 * (i + 1) as f64, betas[i][k]);
                    x[layout.x_position(i)] = r * math::sin(b);
                    x[layout.height(i)] = r * math::cos(b);
                    x[layout.bend_angle(i)] = b;
                }
                x
            };
            let poses: Vec<Vec<f64>> = (0..80).map(pose).collect();
            // The original left every velocity at zero; the product's reference carries the
            // velocities of the same path (forward differences over dt, last one repeated, as
            // the original 2D reference does), so that tracking them is consistent.
            let states = (0..80)
                .map(|k| {
                    let (a, b) = if k + 1 < 80 { (k, k + 1) } else { (k - 1, k) };
                    let mut x = poses[k].clone();
                    for i in 0..n {
                        for q in layout.coordinates(i) {
                            x[layout.rate_of(q)] = (poses[b][q] - poses[a][q]) / dt;
                        }
                    }
                    x
                })
                .collect();
            Reference { dt, states }
        }
        (ModelKind::Spine3d, Timing::Default) => {
            let states = default_times()
                .map(|t| {
                    let (s, ds) = min_jerk(t, DEFAULT_BEND_DURATION);
                    let mut x = vec![0.0; layout.state_len()];
                    for i in 0..n {
                        let bf = final_bend_angle(i + 1, n);
                        let (r, b, db) = (0.1 * (i + 1) as f64, bf * s, bf * ds);
                        x[layout.x_position(i)] = r * math::sin(b);
                        x[layout.height(i)] = r * math::cos(b);
                        x[layout.bend_angle(i)] = b;
                        x[layout.rate_of(layout.x_position(i))] = r * math::cos(b) * db;
                        x[layout.height_rate(i)] = -r * math::sin(b) * db;
                        x[layout.bend_angle_rate(i)] = db;
                    }
                    x
                })
                .collect();
            Reference {
                dt: DEFAULT_CONTROL_PERIOD,
                states,
            }
        }
    }
}

fn default_times() -> impl Iterator<Item = f64> {
    let n = ((DEFAULT_BEND_DURATION + DEFAULT_HOLD_DURATION) / DEFAULT_CONTROL_PERIOD).round() as usize;
    (0..=n).map(|k| k as f64 * DEFAULT_CONTROL_PERIOD)
}
