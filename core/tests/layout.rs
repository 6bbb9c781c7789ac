//! The public state layout against the model: the indices it names are the ones the
//! dynamics, the rest pose and the reference use, and they cover the state exactly once.

use ultraspine_core::*;

/// The spines the layout must describe: 2D, and 3D with 1, 3 and 10 vertebrae.
fn spines() -> Vec<SpineModel> {
    [
        SpineParams::spine2d(),
        SpineParams::spine3d(1),
        SpineParams::spine3d(3),
        SpineParams::spine3d(10),
    ]
    .into_iter()
    .map(|p| SpineModel::new(p).unwrap())
    .collect()
}

#[test]
fn sizes_match_the_model_and_the_params() {
    for m in spines() {
        let l = m.layout();
        assert_eq!(l, StateLayout::of(m.params()));
        assert_eq!(l, m.params().layout());
        assert_eq!(l.model(), m.params().model);
        assert_eq!(l.vertebrae(), m.n_bodies());
        assert_eq!(l.state_len(), m.n_states());
        assert_eq!(l.state_len(), m.params().n_states());
        assert_eq!(l.dof_per_vertebra(), m.dof());
        assert_eq!(l.dof_per_vertebra(), m.params().dof_per_body());
        assert_eq!(l.top_vertebra(), m.n_bodies() - 1);
        assert_eq!(l.top_height(), l.height(l.top_vertebra()));
        assert_eq!(l.top_bend_angle(), l.bend_angle(l.top_vertebra()));
    }
}

#[test]
fn the_documented_layout() {
    let l = StateLayout::new(ModelKind::Spine2d, 1);
    assert_eq!((l.positions(0), l.angles(0)), (0..2, 2..3));
    assert_eq!((l.position_rates(0), l.angle_rates(0)), (3..5, 5..6));
    assert_eq!((l.x_position(0), l.height(0), l.bend_angle(0)), (0, 1, 2));
    assert_eq!((l.height_rate(0), l.bend_angle_rate(0)), (4, 5));
    for v in 0..10 {
        let l = StateLayout::new(ModelKind::Spine3d, 10);
        let b = 12 * v;
        assert_eq!(l.block(v), b..b + 12);
        assert_eq!((l.coordinates(v), l.velocities(v)), (b..b + 6, b + 6..b + 12));
        assert_eq!((l.positions(v), l.angles(v)), (b..b + 3, b + 3..b + 6));
        assert_eq!((l.position_rates(v), l.angle_rates(v)), (b + 6..b + 9, b + 9..b + 12));
        assert_eq!((l.x_position(v), l.height(v), l.bend_angle(v)), (b, b + 2, b + 4));
        assert_eq!((l.height_rate(v), l.bend_angle_rate(v)), (b + 8, b + 10));
    }
}

#[test]
fn every_index_is_covered_exactly_once() {
    for m in spines() {
        let l = m.layout();
        let mut seen = vec![0u32; l.state_len()];
        for v in 0..l.vertebrae() {
            for r in [l.positions(v), l.angles(v), l.position_rates(v), l.angle_rates(v)] {
                for i in r {
                    seen[i] += 1;
                    assert_eq!(l.vertebra_of(i), v);
                }
            }
            // The other views agree with that partition.
            let block: Vec<usize> = l.coordinates(v).chain(l.velocities(v)).collect();
            assert_eq!(block, l.block(v).collect::<Vec<_>>());
            assert!(l.positions(v).contains(&l.x_position(v)));
            assert!(l.positions(v).contains(&l.height(v)));
            assert!(l.angles(v).contains(&l.bend_angle(v)));
            assert!(l.position_rates(v).contains(&l.height_rate(v)));
            assert!(l.angle_rates(v).contains(&l.bend_angle_rate(v)));
            for (q, qd) in l.coordinates(v).zip(l.velocities(v)) {
                assert!(!l.is_velocity(q) && l.is_velocity(qd));
                assert_eq!(l.rate_of(q), qd);
            }
        }
        assert!(seen.iter().all(|&c| c == 1), "{:?}: {seen:?}", l.model());
    }
}

/// A state whose positions and angles are distinct, small and non-zero.
fn distinct_pose(l: &StateLayout) -> Vec<f64> {
    let mut x = vec![0.0; l.state_len()];
    for v in 0..l.vertebrae() {
        for (k, i) in l.positions(v).enumerate() {
            x[i] = 0.01 * (k + 1) as f64 + 0.1 * v as f64;
        }
        x[l.height(v)] = 0.1 * (v + 1) as f64;
        for (k, i) in l.angles(v).enumerate() {
            x[i] = 0.05 * (k + 1) as f64 - 0.02 * v as f64;
        }
    }
    x
}

#[test]
fn positions_and_height_are_the_vertebra_centre() {
    for m in spines() {
        let l = m.layout();
        let x = distinct_pose(&l);
        for v in 0..l.vertebrae() {
            // Body v + 1 (body 0 is the fixed base); its frame origin is the vertebra centre.
            let centre = m.node_positions_generic(&x, v + 1, &[0.0; 3]);
            let p = &x[l.positions(v)];
            let expected = if p.len() == 2 {
                [p[0], 0.0, p[1]]
            } else {
                [p[0], p[1], p[2]]
            };
            assert_eq!(centre, expected, "{:?} vertebra {v}", l.model());
            assert_eq!(centre[0], x[l.x_position(v)]);
            assert_eq!(centre[2], x[l.height(v)]);
            // The angles turn the body about its centre; the velocities move nothing.
            let mut still = x.clone();
            for i in l.velocities(v) {
                still[i] = 1.0;
            }
            let t = [0.03, 0.02, 0.04];
            assert_eq!(
                m.node_positions_generic(&x, v + 1, &t),
                m.node_positions_generic(&still, v + 1, &t)
            );
            let mut turned = x.clone();
            for i in l.angles(v) {
                turned[i] += 0.1;
            }
            assert_eq!(m.node_positions_generic(&turned, v + 1, &[0.0; 3]), centre);
            assert_ne!(
                m.node_positions_generic(&turned, v + 1, &t),
                m.node_positions_generic(&x, v + 1, &t)
            );
        }
    }
}

#[test]
fn the_bend_angle_turns_the_vertebra_about_y() {
    for m in spines() {
        let l = m.layout();
        let x0 = m.rest_state();
        for v in 0..l.vertebrae() {
            let t = [0.03, 0.02, 0.04];
            let mut x = x0.clone();
            x[l.bend_angle(v)] = 0.3;
            let (r0, r) = (
                m.node_positions_generic(&x0, v + 1, &t),
                m.node_positions_generic(&x, v + 1, &t),
            );
            // A rotation about y keeps every point's y and its distance to the y axis through
            // the centre, and moves it in x–z.
            assert_eq!(r[1], r0[1], "{:?} vertebra {v}", l.model());
            let z0 = x0[l.height(v)];
            let radius = |p: [f64; 3]| (p[0] * p[0] + (p[2] - z0) * (p[2] - z0)).sqrt();
            assert!((radius(r) - radius(r0)).abs() < 1e-15);
            assert!((r[0] - r0[0]).abs() > 1e-3 && (r[2] - r0[2]).abs() > 1e-3);
            // The other angles (3D T and P) do not keep y.
            for i in l.angles(v).filter(|&i| i != l.bend_angle(v)) {
                let mut y = x0.clone();
                y[i] = 0.3;
                assert_ne!(m.node_positions_generic(&y, v + 1, &t)[1], r0[1]);
            }
        }
    }
}

#[test]
fn rates_are_the_derivatives_of_their_coordinates() {
    for m in spines() {
        let l = m.layout();
        let u = m.params().nominal_rest_lengths();
        let mut x = m.rest_state();
        for (k, i) in (0..l.state_len()).filter(|&i| l.is_velocity(i)).enumerate() {
            x[i] = 0.1 + 0.01 * k as f64;
        }
        let mut xdot = vec![0.0; l.state_len()];
        m.derivative(&x, &u, &mut xdot);
        for v in 0..l.vertebrae() {
            for q in l.coordinates(v) {
                assert_eq!(xdot[q], x[l.rate_of(q)]);
            }
            assert_eq!(xdot[l.height(v)], x[l.height_rate(v)]);
            assert_eq!(xdot[l.bend_angle(v)], x[l.bend_angle_rate(v)]);
        }
        // A unit height rate alone is the vertebra's kinetic energy ½ m N (translation).
        let x0 = m.rest_state();
        let n_nodes = m.body_nodes().len() as f64;
        for v in 0..l.vertebrae() {
            let mut moving = x0.clone();
            moving[l.height_rate(v)] = 1.0;
            let kinetic = m.energy(&moving, &u) - m.energy(&x0, &u);
            let expected = 0.5 * m.params().node_mass * n_nodes;
            assert!((kinetic - expected).abs() < 1e-12 * expected, "{kinetic} vs {expected}");
        }
    }
}

#[test]
// std's sine and cosine as the independent check of the reference's arc.
#[allow(clippy::disallowed_methods)]
fn rest_pose_and_reference_read_through_the_layout() {
    for m in spines() {
        let l = m.layout();
        let x = m.rest_state();
        for v in 0..l.vertebrae() {
            assert_eq!(x[l.height(v)], 0.1 * (v + 1) as f64);
            assert!(l.block(v).filter(|&i| i != l.height(v)).all(|i| x[i] == 0.0));
        }
        for timing in [Timing::Paper, Timing::Default] {
            let r = bending_reference(l.model(), l.vertebrae(), timing);
            let last = r.state(r.len() - 1);
            assert_eq!(last.len(), l.state_len());
            for v in 0..l.vertebrae() {
                let radius = 0.1 * (v + 1) as f64;
                // The 2D reference follows the bottom vertebra of the three-vertebra arc.
                let beta = if l.model() == ModelKind::Spine2d {
                    final_bend_angle(1, 3)
                } else {
                    final_bend_angle(v + 1, l.vertebrae())
                };
                assert!((last[l.x_position(v)] - radius * beta.sin()).abs() < 1e-15);
                assert!((last[l.height(v)] - radius * beta.cos()).abs() < 1e-15);
                let sign = if l.model() == ModelKind::Spine2d { -1.0 } else { 1.0 };
                assert!((last[l.bend_angle(v)] - sign * beta).abs() < 1e-15);
            }
        }
    }
}

#[test]
#[should_panic(expected = "out of range")]
fn a_vertebra_beyond_the_top_is_refused() {
    StateLayout::new(ModelKind::Spine3d, 3).height(3);
}

#[test]
fn a_tasks_episode_length_is_known_without_building_the_task() {
    for name in TaskName::ALL {
        let sizes: &[usize] = if name == TaskName::Bend3dLegacy {
            &[3]
        } else {
            &[1, 3, 7]
        };
        for &n in sizes {
            let task = Task::new(name, n).unwrap();
            assert_eq!(
                name.episode_steps(n).unwrap(),
                task.steps(),
                "{} n = {n}",
                name.as_str()
            );
        }
    }
    assert!(TaskName::Bend3dLegacy.episode_steps(2).is_err());
}
