//! Learned feed-forward policies (the MLPs that stable-baselines3 and RLlib train) evaluated in
//! Rust, so that a learned policy's benchmark row does not depend on the CPU it ran on.
//!
//! torch evaluates a policy in float32 through a math library (MKL, oneDNN) whose kernels are
//! chosen by the CPU: the same weights give actions that differ in the last bits from one
//! machine to the next, and a 600-step closed loop amplifies that into percent-level changes of
//! the tracking error. Here the network runs in f64 with one fixed summation order (each output
//! is its bias plus the products in input order), no fused multiply-add (Rust never contracts
//! `a * b + c`), and `tanh` from the `libm` crate (a pure-Rust port of musl: the same bits on
//! every CPU; the system libm may pick FMA variants at run time). The result is a function of
//! the exported weights alone.
//!
//! The pipeline, for an observation `o` (the float32 Gymnasium observation, widened):
//! 1. normalisation (optional): `x = clip((o − mean) / divisor, −clip, clip)`, `divisor` as
//!    the exporter computed it (SB3 `VecNormalize`: √(var + ε); RLlib `MeanStdFilter`:
//!    std + ε);
//! 2. dense layers `h ← act(W h + b)` with one activation after every layer but the last;
//! 3. the output map to the action: [`OutputMap`].

use std::fmt;

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::errors::value_error;

/// The activation between hidden layers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Activation {
    /// Hyperbolic tangent (SB3's PPO default, RLlib's default).
    Tanh,
    /// max(0, x) (SB3's SAC and TD3 default).
    Relu,
}

impl Activation {
    /// The names the exporters use.
    pub const NAMES: [&'static str; 2] = ["tanh", "relu"];

    fn parse(s: &str) -> Result<Self, MlpError> {
        match s {
            "tanh" => Ok(Self::Tanh),
            "relu" => Ok(Self::Relu),
            other => Err(MlpError::UnknownName {
                what: "activation",
                got: other.to_string(),
                known: &Self::NAMES,
            }),
        }
    }

    fn name(self) -> &'static str {
        match self {
            Self::Tanh => "tanh",
            Self::Relu => "relu",
        }
    }

    fn apply(self, x: f64) -> f64 {
        match self {
            Self::Tanh => libm::tanh(x),
            // NaN stays NaN (and is refused as an action later).
            Self::Relu => {
                if x < 0.0 {
                    0.0
                } else {
                    x
                }
            }
        }
    }
}

/// How the last layer's output `y` becomes the action, per entry, with the action box
/// `[low, high]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputMap {
    /// `clip(y, low, high)`: SB3's deterministic action of a Gaussian policy (PPO, A2C),
    /// whose `predict` clips the mean into the action space.
    Clip,
    /// `low + 0.5 (tanh(y) + 1)(high − low)`: SB3's squashed policies (SAC's mode
    /// `tanh(mean)`, TD3's tanh output layer), unscaled by `predict`.
    TanhUnscale,
    /// `clip(low + (y + 1)(high − low) / 2, low, high)`: RLlib's deterministic Gaussian mean
    /// through its module-to-env mapping (`normalize_actions=True`, `unsquash_action`).
    UnsquashClip,
}

impl OutputMap {
    /// The names the exporters use.
    pub const NAMES: [&'static str; 3] = ["clip", "tanh-unscale", "unsquash-clip"];

    fn parse(s: &str) -> Result<Self, MlpError> {
        match s {
            "clip" => Ok(Self::Clip),
            "tanh-unscale" => Ok(Self::TanhUnscale),
            "unsquash-clip" => Ok(Self::UnsquashClip),
            other => Err(MlpError::UnknownName {
                what: "output map",
                got: other.to_string(),
                known: &Self::NAMES,
            }),
        }
    }

    fn name(self) -> &'static str {
        match self {
            Self::Clip => "clip",
            Self::TanhUnscale => "tanh-unscale",
            Self::UnsquashClip => "unsquash-clip",
        }
    }

    fn apply(self, y: f64, low: f64, high: f64) -> f64 {
        match self {
            Self::Clip => y.clamp(low, high),
            Self::TanhUnscale => low + 0.5 * (libm::tanh(y) + 1.0) * (high - low),
            Self::UnsquashClip => (low + (y + 1.0) * (high - low) / 2.0).clamp(low, high),
        }
    }
}

/// Why a network cannot be built or evaluated.
#[derive(Clone, Debug, PartialEq)]
pub enum MlpError {
    /// No layer at all.
    NoLayers,
    /// A layer whose input width is not the previous layer's output width (or, for the first
    /// layer, the observation length).
    LayerShape {
        /// Layer index.
        layer: usize,
        /// Input width the layer needs.
        expected: usize,
        /// Input width it has.
        got: usize,
    },
    /// A bias of the wrong length.
    BiasShape {
        /// Layer index.
        layer: usize,
        /// The layer's output width.
        expected: usize,
        /// The bias length.
        got: usize,
    },
    /// A vector (normaliser, action bound) of the wrong length.
    VectorLength {
        /// Its name.
        what: &'static str,
        /// The length it must have.
        expected: usize,
        /// The length it has.
        got: usize,
    },
    /// A NaN or infinite weight, bias, bound or normaliser entry.
    NonFinite {
        /// Where.
        what: String,
    },
    /// A normaliser divisor that is not positive, or a clip bound that is not positive.
    NonPositive {
        /// Where.
        what: String,
        /// The value.
        value: f64,
    },
    /// An action box with low > high.
    EmptyBox {
        /// The action entry.
        entry: usize,
    },
    /// An unknown activation or output-map name.
    UnknownName {
        /// What was named.
        what: &'static str,
        /// The name given.
        got: String,
        /// The names known.
        known: &'static [&'static str],
    },
    /// An observation of the wrong length.
    ObservationLength {
        /// The network's input width.
        expected: usize,
        /// The observation length.
        got: usize,
    },
}

impl fmt::Display for MlpError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoLayers => write!(f, "the network has no layers"),
            Self::LayerShape { layer, expected, got } => write!(
                f,
                "layer {layer} takes {got} inputs, but its input has {expected} entries (shapes do not match)"
            ),
            Self::BiasShape { layer, expected, got } => {
                write!(f, "layer {layer} has {expected} outputs but a bias of length {got}")
            }
            Self::VectorLength { what, expected, got } => {
                write!(f, "{what} has length {got}, expected {expected}")
            }
            Self::NonFinite { what } => write!(f, "{what} is not finite"),
            Self::NonPositive { what, value } => write!(f, "{what} must be > 0, got {value}"),
            Self::EmptyBox { entry } => write!(f, "action_low[{entry}] > action_high[{entry}]"),
            Self::UnknownName { what, got, known } => {
                write!(f, "unknown {what} {got:?} (known: {})", known.join(", "))
            }
            Self::ObservationLength { expected, got } => {
                write!(f, "observation has {got} entries, the network takes {expected}")
            }
        }
    }
}

impl std::error::Error for MlpError {}

/// One dense layer `y = W x + b`.
#[derive(Clone, Debug, PartialEq)]
pub struct Dense {
    inputs: usize,
    outputs: usize,
    /// Row-major, `outputs × inputs` (torch's `nn.Linear.weight` layout).
    weight: Vec<f64>,
    bias: Vec<f64>,
}

impl Dense {
    /// A layer from its row-major `outputs × inputs` weight and its bias.
    pub fn new(outputs: usize, inputs: usize, weight: Vec<f64>, bias: Vec<f64>) -> Self {
        Self {
            inputs,
            outputs,
            weight,
            bias,
        }
    }

    /// `out[i] = b[i] + Σ_j W[i][j] x[j]`, summed in input order.
    fn apply(&self, x: &[f64], out: &mut Vec<f64>) {
        out.clear();
        for (row, &b) in self.weight.chunks_exact(self.inputs).zip(&self.bias) {
            let mut acc = 0.0;
            for (w, v) in row.iter().zip(x) {
                acc += w * v;
            }
            out.push(acc + b);
        }
    }
}

/// Observation normalisation: `clip((o − mean) / divisor, −clip, clip)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Normalizer {
    /// Subtracted first.
    pub mean: Vec<f64>,
    /// Then divided by (> 0).
    pub divisor: Vec<f64>,
    /// Then clipped to ±clip, if given (> 0).
    pub clip: Option<f64>,
}

/// A learned deterministic policy: normaliser, dense layers, output map.
#[derive(Clone, Debug, PartialEq)]
pub struct Mlp {
    normalizer: Option<Normalizer>,
    layers: Vec<Dense>,
    activation: Activation,
    output: OutputMap,
    low: Vec<f64>,
    high: Vec<f64>,
}

fn check_finite(what: impl Fn() -> String, v: &[f64]) -> Result<(), MlpError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(MlpError::NonFinite {
            what: format!("{}[{i}]", what()),
        }),
        None => Ok(()),
    }
}

impl Mlp {
    /// Check the shapes and values and build the policy. The observation length is the first
    /// layer's input width; the action length is the last layer's output width.
    pub fn new(
        layers: Vec<Dense>,
        activation: Activation,
        output: OutputMap,
        low: Vec<f64>,
        high: Vec<f64>,
        normalizer: Option<Normalizer>,
    ) -> Result<Self, MlpError> {
        let first = layers.first().ok_or(MlpError::NoLayers)?;
        let obs_dim = first.inputs;
        let mut width = obs_dim;
        for (l, d) in layers.iter().enumerate() {
            if d.inputs != width || d.weight.len() != d.inputs * d.outputs {
                return Err(MlpError::LayerShape {
                    layer: l,
                    expected: width,
                    got: d.inputs,
                });
            }
            if d.bias.len() != d.outputs {
                return Err(MlpError::BiasShape {
                    layer: l,
                    expected: d.outputs,
                    got: d.bias.len(),
                });
            }
            check_finite(|| format!("layer {l} weight"), &d.weight)?;
            check_finite(|| format!("layer {l} bias"), &d.bias)?;
            width = d.outputs;
        }
        for (what, v) in [("action_low", &low), ("action_high", &high)] {
            if v.len() != width {
                return Err(MlpError::VectorLength {
                    what,
                    expected: width,
                    got: v.len(),
                });
            }
            check_finite(|| what.to_string(), v)?;
        }
        if let Some(j) = (0..width).find(|&j| low[j] > high[j]) {
            return Err(MlpError::EmptyBox { entry: j });
        }
        if let Some(n) = &normalizer {
            for (what, v) in [("observation mean", &n.mean), ("observation divisor", &n.divisor)] {
                if v.len() != obs_dim {
                    return Err(MlpError::VectorLength {
                        what,
                        expected: obs_dim,
                        got: v.len(),
                    });
                }
                check_finite(|| what.to_string(), v)?;
            }
            if let Some(i) = n.divisor.iter().position(|&d| d <= 0.0) {
                return Err(MlpError::NonPositive {
                    what: format!("observation divisor[{i}]"),
                    value: n.divisor[i],
                });
            }
            if let Some(c) = n.clip
                && !(c > 0.0 && c.is_finite())
            {
                return Err(MlpError::NonPositive {
                    what: "observation clip".into(),
                    value: c,
                });
            }
        }
        Ok(Self {
            normalizer,
            layers,
            activation,
            output,
            low,
            high,
        })
    }

    /// Observation length.
    pub fn observation_dim(&self) -> usize {
        self.layers[0].inputs
    }

    /// Action length.
    pub fn action_dim(&self) -> usize {
        self.low.len()
    }

    /// The deterministic action for `obs`, written into `action` (length
    /// [`Mlp::action_dim`]). A NaN observation gives a NaN action (the caller refuses it).
    pub fn act(&self, obs: &[f64], action: &mut [f64]) -> Result<(), MlpError> {
        if obs.len() != self.observation_dim() {
            return Err(MlpError::ObservationLength {
                expected: self.observation_dim(),
                got: obs.len(),
            });
        }
        let mut h: Vec<f64> = match &self.normalizer {
            Some(n) => obs
                .iter()
                .zip(n.mean.iter().zip(&n.divisor))
                .map(|(&o, (&m, &d))| {
                    let x = (o - m) / d;
                    match n.clip {
                        Some(c) => x.clamp(-c, c),
                        None => x,
                    }
                })
                .collect(),
            None => obs.to_vec(),
        };
        let mut next = Vec::with_capacity(h.len());
        let last = self.layers.len() - 1;
        for (l, layer) in self.layers.iter().enumerate() {
            layer.apply(&h, &mut next);
            if l < last {
                for v in &mut next {
                    *v = self.activation.apply(*v);
                }
            }
            std::mem::swap(&mut h, &mut next);
        }
        for (j, a) in action.iter_mut().enumerate() {
            *a = self.output.apply(h[j], self.low[j], self.high[j]);
        }
        Ok(())
    }
}

/// A learned MLP policy evaluated in Rust (f64, fixed summation order, the same bits on every
/// CPU): `MlpPolicy(layers, activation, output, action_low, action_high, obs_mean=None,
/// obs_divisor=None, obs_clip=None, name="mlp")`.
///
/// `layers`: a list of `(weight, bias)` with `weight` of shape (outputs, inputs) (torch's
/// `nn.Linear` layout); `activation`: `"tanh"` or `"relu"`, applied after every layer but the
/// last; `output`: `"clip"` (SB3 PPO/A2C), `"tanh-unscale"` (SB3 SAC/TD3) or
/// `"unsquash-clip"` (RLlib); the normaliser computes `clip((obs − obs_mean) / obs_divisor,
/// ±obs_clip)`. Shapes that do not chain, NaN weights or an empty action box are a
/// ValueError. `act(obs)` takes one observation (obs_dim,) or a batch (n, obs_dim) and returns
/// float32 actions, the f64 result rounded once. Made by `ultraspine.learned`, which exports
/// SB3 and RLlib models; `ultraspine bench` runs it without calling back into Python.
#[pyclass(name = "MlpPolicy", module = "ultraspine._core", frozen)]
pub struct PyMlpPolicy {
    /// The network.
    pub inner: Mlp,
    /// The name the benchmark reports.
    pub name: String,
}

#[pymethods]
impl PyMlpPolicy {
    #[new]
    #[pyo3(signature = (layers, activation, output, action_low, action_high, obs_mean = None,
        obs_divisor = None, obs_clip = None, name = "mlp".to_string()))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        layers: Vec<(PyReadonlyArray2<'_, f64>, PyReadonlyArray1<'_, f64>)>,
        activation: &str,
        output: &str,
        action_low: PyReadonlyArray1<'_, f64>,
        action_high: PyReadonlyArray1<'_, f64>,
        obs_mean: Option<PyReadonlyArray1<'_, f64>>,
        obs_divisor: Option<PyReadonlyArray1<'_, f64>>,
        obs_clip: Option<f64>,
        name: String,
    ) -> PyResult<Self> {
        let dense = layers
            .iter()
            .map(|(w, b)| {
                let w = w.as_array();
                let (rows, cols) = (w.shape()[0], w.shape()[1]);
                Dense::new(rows, cols, w.iter().copied().collect(), b.as_array().to_vec())
            })
            .collect();
        let normalizer = match (
            obs_mean.map(|a| a.as_array().to_vec()),
            obs_divisor.map(|a| a.as_array().to_vec()),
        ) {
            (Some(mean), Some(divisor)) => Some(Normalizer {
                mean,
                divisor,
                clip: obs_clip,
            }),
            (None, None) if obs_clip.is_none() => None,
            _ => {
                return Err(value_error(
                    "MlpPolicy: give obs_mean and obs_divisor together (obs_clip needs them)",
                ));
            }
        };
        let inner = Mlp::new(
            dense,
            Activation::parse(activation).map_err(mlp_to_py)?,
            OutputMap::parse(output).map_err(mlp_to_py)?,
            action_low.as_array().to_vec(),
            action_high.as_array().to_vec(),
            normalizer,
        )
        .map_err(mlp_to_py)?;
        Ok(Self { inner, name })
    }

    /// Observation length.
    #[getter]
    fn observation_dim(&self) -> usize {
        self.inner.observation_dim()
    }

    /// Action length.
    #[getter]
    fn action_dim(&self) -> usize {
        self.inner.action_dim()
    }

    /// The reported name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// `"tanh"` or `"relu"`.
    #[getter]
    fn activation(&self) -> &'static str {
        self.inner.activation.name()
    }

    /// The output map's name.
    #[getter]
    fn output(&self) -> &'static str {
        self.inner.output.name()
    }

    /// (inputs, outputs) of every layer.
    #[getter]
    fn layer_shapes(&self) -> Vec<(usize, usize)> {
        self.inner.layers.iter().map(|d| (d.inputs, d.outputs)).collect()
    }

    /// Pickling (Ray ships policies to its workers): the constructor's arguments, the same
    /// f64 values.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let m = &me.inner;
        let layers: Vec<LayerArrays<'py>> = m
            .layers
            .iter()
            .map(|d| {
                let w = PyArray1::from_slice(py, &d.weight).reshape([d.outputs, d.inputs])?;
                Ok((w, PyArray1::from_slice(py, &d.bias)))
            })
            .collect::<PyResult<_>>()?;
        let (mean, divisor, clip) = match &m.normalizer {
            Some(n) => (
                Some(PyArray1::from_slice(py, &n.mean)),
                Some(PyArray1::from_slice(py, &n.divisor)),
                n.clip,
            ),
            None => (None, None, None),
        };
        let args = (
            layers,
            m.activation.name(),
            m.output.name(),
            PyArray1::from_slice(py, &m.low),
            PyArray1::from_slice(py, &m.high),
            mean,
            divisor,
            clip,
            me.name.clone(),
        )
            .into_pyobject(py)?;
        Ok((slf.get_type().into_any(), args))
    }

    /// Nothing to reset (a feed-forward policy).
    #[pyo3(signature = (seed = None))]
    fn reset(&self, seed: Option<u64>) {
        let _ = seed;
    }

    /// The deterministic action (float32) of one observation or a batch.
    fn act<'py>(&self, py: Python<'py>, obs: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let np = py.import("numpy")?;
        let x = np.call_method1("asarray", (obs, "float64"))?;
        let m = self.inner.action_dim();
        let n = self.inner.observation_dim();
        let mut out = vec![0.0f64; m];
        if let Ok(one) = x.cast::<PyArray1<f64>>() {
            let v = one.readonly().as_array().to_vec();
            self.inner.act(&v, &mut out).map_err(mlp_to_py)?;
            let a: Vec<f32> = out.iter().map(|&v| v as f32).collect();
            return Ok(PyArray1::from_vec(py, a).into_any());
        }
        let Ok(batch) = x.cast::<PyArray2<f64>>() else {
            return Err(value_error(format!(
                "MlpPolicy.act: observations must have shape ({n},) or (batch, {n}), got {}",
                x.getattr("shape")?
            )));
        };
        let batch = batch.readonly();
        let rows = batch.shape()[0];
        let mut all = Vec::with_capacity(rows * m);
        for r in batch.as_array().rows() {
            self.inner.act(&r.to_vec(), &mut out).map_err(mlp_to_py)?;
            all.extend(out.iter().map(|&v| v as f32));
        }
        let flat = PyArray1::from_vec(py, all);
        Ok(flat.reshape([rows, m])?.into_any())
    }
}

/// A layer as the constructor takes it: (weight, bias).
type LayerArrays<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

/// The one place an [`MlpError`] becomes a Python exception (ValueError).
pub fn mlp_to_py(e: MlpError) -> PyErr {
    value_error(format!("MlpPolicy: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn net(output: OutputMap, normalizer: Option<Normalizer>) -> Mlp {
        let l0 = Dense::new(2, 2, vec![1.0, -2.0, 0.5, 0.25], vec![0.1, -0.1]);
        let l1 = Dense::new(1, 2, vec![2.0, 1.0], vec![0.0]);
        Mlp::new(
            vec![l0, l1],
            Activation::Tanh,
            output,
            vec![-1.0],
            vec![1.0],
            normalizer,
        )
        .unwrap()
    }

    #[test]
    fn a_two_layer_tanh_network_computes_the_textbook_formula() {
        let p = net(OutputMap::Clip, None);
        let mut a = [0.0];
        p.act(&[0.3, -0.2], &mut a).unwrap();
        let h0 = libm::tanh(0.1 + 0.3 - 2.0 * -0.2);
        let h1 = libm::tanh(-0.1 + 0.5 * 0.3 + 0.25 * -0.2);
        assert_eq!(a[0], (2.0 * h0 + h1).clamp(-1.0, 1.0));
    }

    #[test]
    fn the_normaliser_shifts_divides_and_clips_before_the_first_layer() {
        let n = Normalizer {
            mean: vec![1.0, 0.0],
            divisor: vec![2.0, 4.0],
            clip: Some(0.5),
        };
        let p = net(OutputMap::UnsquashClip, Some(n));
        let q = net(OutputMap::UnsquashClip, None);
        let (mut a, mut b) = ([0.0], [0.0]);
        p.act(&[2.0, 100.0], &mut a).unwrap();
        q.act(&[0.5, 0.5], &mut b).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn squashed_outputs_stay_inside_the_box() {
        let p = Mlp::new(
            vec![Dense::new(1, 1, vec![1e6], vec![0.0])],
            Activation::Relu,
            OutputMap::TanhUnscale,
            vec![2.0],
            vec![4.0],
            None,
        )
        .unwrap();
        let mut a = [0.0];
        p.act(&[1.0], &mut a).unwrap();
        assert_eq!(a[0], 4.0);
        p.act(&[0.0], &mut a).unwrap();
        assert_eq!(a[0], 3.0);
    }

    #[test]
    fn layers_that_do_not_chain_are_refused_with_their_index() {
        let l0 = Dense::new(3, 2, vec![0.0; 6], vec![0.0; 3]);
        let l1 = Dense::new(1, 2, vec![0.0; 2], vec![0.0]);
        let e = Mlp::new(
            vec![l0, l1],
            Activation::Tanh,
            OutputMap::Clip,
            vec![-1.0],
            vec![1.0],
            None,
        )
        .unwrap_err();
        assert_eq!(
            e,
            MlpError::LayerShape {
                layer: 1,
                expected: 3,
                got: 2
            }
        );
        assert!(e.to_string().contains("shapes do not match"), "{e}");
    }

    #[test]
    fn bad_values_and_lengths_are_refused() {
        let l = || vec![Dense::new(1, 1, vec![1.0], vec![0.0])];
        let nan = Mlp::new(
            vec![Dense::new(1, 1, vec![f64::NAN], vec![0.0])],
            Activation::Tanh,
            OutputMap::Clip,
            vec![-1.0],
            vec![1.0],
            None,
        );
        assert!(matches!(nan, Err(MlpError::NonFinite { .. })));
        let bounds = Mlp::new(
            l(),
            Activation::Tanh,
            OutputMap::Clip,
            vec![-1.0, 0.0],
            vec![1.0, 1.0],
            None,
        );
        assert!(matches!(bounds, Err(MlpError::VectorLength { what: "action_low", .. })));
        let empty = Mlp::new(l(), Activation::Tanh, OutputMap::Clip, vec![1.0], vec![-1.0], None);
        assert_eq!(empty, Err(MlpError::EmptyBox { entry: 0 }));
        let zero = Normalizer {
            mean: vec![0.0],
            divisor: vec![0.0],
            clip: None,
        };
        let div = Mlp::new(
            l(),
            Activation::Tanh,
            OutputMap::Clip,
            vec![-1.0],
            vec![1.0],
            Some(zero),
        );
        assert!(matches!(div, Err(MlpError::NonPositive { .. })));
        let p = Mlp::new(l(), Activation::Tanh, OutputMap::Clip, vec![-1.0], vec![1.0], None).unwrap();
        assert_eq!(
            p.act(&[1.0, 2.0], &mut [0.0]),
            Err(MlpError::ObservationLength { expected: 1, got: 2 })
        );
        assert!(
            Activation::parse("gelu")
                .unwrap_err()
                .to_string()
                .contains("tanh, relu")
        );
    }
}
