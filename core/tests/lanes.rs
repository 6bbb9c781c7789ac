//! The kernel's four-environment SIMD lanes against the scalar kernel, bit for bit: every
//! lane path ([`LanePath`]), every batch size up to 9 (whole groups, padded groups, a single
//! remainder), slack and taut cables mixed across the lanes of one group, NaN and huge angles,
//! and `Spine::advance_all` against `Spine::advance` one spine at a time.

use ultraspine_core::*;

/// SplitMix64: reproducible numbers for the cases.
struct Cases(u64);

impl Cases {
    /// Uniform in [−a, a].
    fn sym(&mut self, a: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        a * (2.0 * ((z >> 11) as f64 / (1u64 << 53) as f64) - 1.0)
    }

    /// A state off the rest pose (every coordinate and rate disturbed) and rest lengths within
    /// ±8 % of its cable lengths: some cables slack, some pulling, some taut but shortening.
    fn case(&mut self, model: &SpineModel) -> (Vec<f64>, Vec<f64>) {
        let layout = model.layout();
        let mut x = model.rest_state();
        for b in 0..model.n_bodies() {
            for i in layout.positions(b) {
                x[i] += self.sym(0.01);
            }
            for i in layout.angles(b) {
                x[i] += self.sym(0.3);
            }
            for i in layout.velocities(b) {
                x[i] = self.sym(3.0);
            }
        }
        let mut lengths = vec![0.0; model.n_cables()];
        model.cable_lengths(&x, &mut lengths);
        let u = lengths.iter().map(|l| l * (1.0 + self.sym(0.08))).collect();
        (x, u)
    }
}

/// The same bits, or both NaN (a NaN's payload is not specified by Rust).
fn same(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
}

fn models() -> Vec<(&'static str, SpineModel)> {
    let mut coupled = SpineParams::spine3d(3);
    coupled.nodes[0] = vec![0.01, -0.02, 0.03];
    let mut coupled2d = SpineParams::spine2d();
    coupled2d.nodes[0] = vec![0.02, 0.01];
    [
        ("spine2d", SpineParams::spine2d()),
        ("spine3d n=1", SpineParams::spine3d(1)),
        ("spine3d n=3", SpineParams::spine3d(3)),
        ("spine3d n=10", SpineParams::spine3d(10)),
        (
            "spine3d n=3 euler",
            SpineParams {
                integrator: Integrator::Euler,
                ..SpineParams::spine3d(3)
            },
        ),
        ("spine3d n=3 coupled", coupled),
        ("spine2d coupled", coupled2d),
    ]
    .into_iter()
    .map(|(label, p)| (label, SpineModel::new(p).unwrap()))
    .collect()
}

const PATHS: [LanePath; 3] = [LanePath::Dispatched, LanePath::Baseline, LanePath::Scalar];

/// Each environment of the batch on its own through `SpineModel::integrate`.
fn one_by_one(model: &SpineModel, xs: &[f64], us: &[f64], n_steps: usize) -> Vec<f64> {
    let mut out = xs.to_vec();
    for (x, u) in out.chunks_mut(model.n_states()).zip(us.chunks(model.n_cables())) {
        model.integrate(x, u, n_steps);
    }
    out
}

fn check_batch(label: &str, model: &SpineModel, xs: &[f64], us: &[f64], n_steps: usize) {
    let expected = one_by_one(model, xs, us, n_steps);
    for path in PATHS {
        let mut got = xs.to_vec();
        model.integrate_lanes_on(&mut got, us, n_steps, path);
        assert!(
            same(&got, &expected),
            "{label}, {path:?}, {} envs",
            xs.len() / model.n_states()
        );
    }
    let mut got = xs.to_vec();
    model.integrate_lanes(&mut got, us, n_steps);
    assert!(same(&got, &expected), "{label}, integrate_lanes");
}

#[test]
fn every_lane_path_equals_scalar_single_steps_bit_for_bit_for_every_batch_size_up_to_nine() {
    let mut cases = Cases(11);
    for (label, model) in models() {
        let (mut slack, mut taut) = (0, 0);
        for envs in 1..=9 {
            let (mut xs, mut us) = (Vec::new(), Vec::new());
            for _ in 0..envs {
                let (x, u) = cases.case(&model);
                let mut lengths = vec![0.0; model.n_cables()];
                model.cable_lengths(&x, &mut lengths);
                for (l, r) in lengths.iter().zip(&u) {
                    if l <= r {
                        slack += 1;
                    } else {
                        taut += 1;
                    }
                }
                xs.extend(x);
                us.extend(u);
            }
            for n_steps in [1, 7] {
                check_batch(label, &model, &xs, &us, n_steps);
            }
        }
        assert!(slack > 20 && taut > 20, "{label}: {slack} slack, {taut} taut cables");
    }
}

#[test]
fn a_group_with_every_cable_slack_in_one_lane_and_taut_in_another_matches_the_scalar_kernel() {
    let mut cases = Cases(5);
    for (label, model) in models() {
        // A random state, and the rest pose, whose exact zeros give zero (and negative zero)
        // chord components and forces: a slack lane's accumulators must keep their signs.
        let (random, u) = cases.case(&model);
        for x in [random, model.rest_state()] {
            let mut lengths = vec![0.0; model.n_cables()];
            model.cable_lengths(&x, &mut lengths);
            let all_slack: Vec<f64> = lengths.iter().map(|l| l * 1.5).collect();
            let all_taut: Vec<f64> = lengths.iter().map(|l| l * 0.9).collect();
            let xs = [x.clone(), x.clone(), x.clone()].concat();
            let us = [all_slack, all_taut, u.clone()].concat();
            check_batch(label, &model, &xs, &us, 3);
        }
    }
}

#[test]
fn non_finite_and_huge_values_in_one_lane_propagate_as_in_the_scalar_kernel() {
    let mut cases = Cases(3);
    for (label, model) in models() {
        let layout = model.layout();
        let angle = layout.angles(0).start;
        let velocity = layout.velocities(0).start;
        let (x, u) = cases.case(&model);
        let with = |i: usize, v: f64| {
            let mut y = x.clone();
            y[i] = v;
            y
        };
        // A NaN position, a NaN rate, an infinite angle, an angle past the sine's reduction
        // limit (std's sine takes over for that lane), and a NaN rest length.
        let states = [
            with(0, f64::NAN),
            with(velocity, f64::NAN),
            with(angle, f64::INFINITY),
            with(angle, 1e6),
            x.clone(),
        ];
        let mut bad_u = u.clone();
        bad_u[0] = f64::NAN;
        let inputs = [u.clone(), u.clone(), u.clone(), u.clone(), bad_u];
        for n_steps in [1, 2] {
            check_batch(label, &model, &states.concat(), &inputs.concat(), n_steps);
        }
        // Each odd one in a group of otherwise valid lanes, at every lane position.
        for (odd, odd_u) in states.iter().zip(&inputs) {
            for lane in 0..4 {
                let (mut xs, mut us) = (Vec::new(), Vec::new());
                for l in 0..4 {
                    let (xv, uv) = if l == lane { (odd, odd_u) } else { (&x, &u) };
                    xs.extend_from_slice(xv);
                    us.extend_from_slice(uv);
                }
                check_batch(label, &model, &xs, &us, 1);
            }
        }
    }
}

#[test]
fn models_without_the_kernel_integrate_their_batches_one_environment_at_a_time() {
    let model = SpineModel::new(SpineParams::acc2017()).unwrap();
    assert!(!model.uses_kernel());
    let mut cases = Cases(2);
    let (mut xs, mut us) = (Vec::new(), Vec::new());
    for _ in 0..5 {
        let (x, u) = cases.case(&model);
        xs.extend(x);
        us.extend(u);
    }
    check_batch("acc2017", &model, &xs, &us, 2);
}

/// A spine of `params` at a random state, its noise stream reseeded with `seed`.
fn spine_at(params: &SpineParams, cases: &mut Cases, seed: u64) -> (Spine, Vec<f64>) {
    let model = SpineModel::new(params.clone()).unwrap();
    let (x, u) = cases.case(&model);
    let mut spine = Spine::with_state(params.clone(), &x).unwrap();
    if let Some(d) = spine.disturbance_mut() {
        d.reseed(seed);
    }
    (spine, u)
}

/// What a spine's future depends on: state, clock, noise position.
fn snapshot(s: &Spine) -> (Vec<u64>, u64, Option<u128>) {
    (
        s.state().iter().map(|v| v.to_bits()).collect(),
        s.steps(),
        s.disturbance().map(|d| d.stream_position()),
    )
}

#[test]
fn advancing_spines_together_equals_advancing_each_alone_with_noise_refusals_and_divergence() {
    let mut cases = Cases(17);
    for params in [SpineParams::spine2d(), SpineParams::spine3d(3)] {
        let mut noisy = params.clone();
        noisy.noise.enabled = true;
        let substeps = u64::from(params.control_substeps);
        for envs in 1..=9 {
            let mut spines: Vec<Spine> = Vec::new();
            let mut inputs: Vec<Vec<f64>> = Vec::new();
            for e in 0..envs {
                let p = if e % 3 == 1 { &params } else { &noisy };
                let (mut s, mut u) = spine_at(p, &mut cases, e as u64);
                match e {
                    // A refused input: this spine must not change.
                    2 => u[1] = -1.0,
                    // Another clock phase: steps alone.
                    4 => s.set_clock(0.0, 1),
                    // A step that diverges in the lanes (rates that overflow).
                    5 => {
                        let mut x = s.state().to_vec();
                        for i in s.model().layout().velocities(0) {
                            x[i] = 1e300;
                        }
                        s.set_state(&x).unwrap();
                    }
                    _ => {}
                }
                spines.push(s);
                inputs.push(u);
            }
            let n_steps = 2 * substeps + 1;
            let mut alone = spines.clone();
            let expected: Vec<_> = alone
                .iter_mut()
                .zip(&inputs)
                .map(|(s, u)| s.advance(u, n_steps))
                .collect();
            let mut refs: Vec<&mut Spine> = spines.iter_mut().collect();
            let us: Vec<&[f64]> = inputs.iter().map(Vec::as_slice).collect();
            let got = Spine::advance_all(&mut refs, &us, n_steps);
            if envs > 5 {
                assert!(expected[2].is_err() && expected[5].is_err(), "{expected:?}");
            }
            for e in 0..envs {
                assert_eq!(
                    format!("{:?}", got[e]),
                    format!("{:?}", expected[e]),
                    "{:?} env {e} of {envs}",
                    params.model
                );
                assert_eq!(snapshot(&spines[e]), snapshot(&alone[e]), "env {e} of {envs}");
            }
        }
    }
}
