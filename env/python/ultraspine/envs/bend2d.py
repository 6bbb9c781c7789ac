"""``ultraspine/Bend2D-v0``: the planar one-vertebra spine follows the bending reference."""

from __future__ import annotations

from ._base import BendEnv


class Bend2DEnv(BendEnv):
    r"""
    ## Description
    The planar ULTRA Spine: one moving vertebra (an inverted Y of four point masses) held above
    a fixed one by four elastic cables (two vertical, two saddle). The goal is to follow the
    counter-clockwise bend of the original work: the vertebra's centre moves along an arc of
    radius 0.1 m about the fixed vertebra's centre while it turns with the arc, from 0 to
    β = −π/16 over 0.5 s (minimum-jerk profile), then holds the pose for 0.1 s. The dynamics
    (physical cable law, RK4 at h = 1 ms, one internal step per 1 ms control step) run in Rust.

    ## Action Space
    `Box(-1, 1, (4,), float32)` by default (``action_mode="normalized"``): each entry is
    mapped linearly to a cable rest length in [low_j, high_j], the span of the task's
    inverse-statics reference inputs widened by ``action_margin`` (0.02 m) on both sides.
    With ``action_mode="metres"`` the action *is* the rest lengths, `Box(low, high, (4,),
    float32)` in metres (what the MPC policies produce). With ``action_mode="residual"`` the
    action in [-1, 1] scales a correction of ±``residual_scale`` (0.02 m) around the task's
    inverse-statics reference input at the current step, so a zero action is the
    ``feedforward`` policy and a policy only learns the feedback; the rest length is then
    clipped into [low_j, high_j]. Entries outside the box (either stage) are clipped
    and counted in ``info["clipped_actions"]``; NaN or infinite entries raise ``ValueError``
    naming the index and leave the environment unchanged.

    | Num | Action (cable rest length)                          | Min (normalised) | Max | Unit      |
    |-----|-----------------------------------------------------|------------------|-----|-----------|
    | 0   | vertical cable, left leg tip → left leg tip         | -1               | 1   | m (range) |
    | 1   | vertical cable, right leg tip → right leg tip       | -1               | 1   | m (range) |
    | 2   | saddle cable, fixed top node → moving left leg tip  | -1               | 1   | m (range) |
    | 3   | saddle cable, fixed top node → moving right leg tip | -1               | 1   | m (range) |

    ## Observation Space
    `Box(low, high, (28,), float32)` with finite bounds: positions ±1 m, angles ±π rad,
    velocities ±20 m/s or rad/s (or twice the reference's
    largest velocity where that is larger, as with ``timing="paper"``), the previous action within the action box.

    | Num   | Observation                                                   | Unit            |
    |-------|---------------------------------------------------------------|-----------------|
    | 0–1   | centre x, z of the moving vertebra                            | m               |
    | 2     | rotation θ of the moving vertebra                             | rad             |
    | 3–4   | centre velocities ẋ, ż                                        | m/s             |
    | 5     | angular velocity θ̇                                            | rad/s           |
    | 6–11  | reference state 1 step ahead (same layout as 0–5)             | m, rad, m/s ... |
    | 12–17 | reference state 10 steps ahead                                | m, rad, m/s ... |
    | 18–23 | reference state 50 steps ahead                                | m, rad, m/s ... |
    | 24–27 | previous action (action units; at reset: the initial rest lengths) | as the action |

    The look-ahead offsets are ``reference_lookahead`` (default (1, 10, 50)); the observation
    length is 6·(1 + len(reference_lookahead)) + 4·(1 + len(reference_input_lookahead)). The
    reference is held beyond its end. With ``reference_input_lookahead`` (default none; e.g.
    (0, 1) for the current and next steps'), the inverse-statics reference inputs that many
    steps ahead come before the previous action, 4 entries each, in the action box's units
    (normalised to [-1, 1] across [low_j, high_j]; metres with ``action_mode="metres"``), so a
    policy need not learn the statics.

    ## Rewards
    With e_p the centre's distance from the reference (m) and e_θ the rotation error (rad) after
    the step, and Δa the change of the normalised action:

    | Component (``info`` key) | Value                                       | Default weight |
    |--------------------------|---------------------------------------------|----------------|
    | ``reward_position``      | −position_weight · e_p                      | 100 1/m        |
    | ``reward_angle``         | −angle_weight · e_θ                         | 10 1/rad       |
    | ``reward_action_rate``   | −action_rate_weight · mean(Δa²)             | 0.01           |
    | ``reward_termination``   | −termination_penalty on a terminating step  | 1000           |

    The reward is exactly the sum of the four components.

    ## Starting State
    The first reference sample (the rest pose, at rest) with the rest lengths of the reference
    input at t = 0, perturbed on positions and angles by U(−reset_noise_scale,
    reset_noise_scale) (default 0: deterministic start). ``reset(options={"initial_state": x})``
    starts from a given state instead.

    ## Episode End
    ### Termination
    1. ``collision``: legs of the two vertebrae closer than ``collision_distance`` (5 mm);
    2. ``non_finite_state``: the integration diverged (the state is left as it was);
    3. ``out_of_bounds``: a state entry outside the observation bounds.

    The reason is ``info["termination_reason"]`` ("" while running).

    ### Truncation
    Only through ``max_episode_steps`` = 600 (the task's length: 0.6 s at 1 ms), set by
    ``gymnasium.make``.

    ## Arguments
    | Parameter | Default | Description |
    |---|---|---|
    | ``timing`` | ``"default"`` | ``"paper"``: the original 404-point, 10 µs reference (episode 399 steps; pass ``max_episode_steps=399``) |
    | ``variant`` | ``"physical"`` | ``"legacy"``: the ``tcst2018`` model (requires ``timing="paper"``) |
    | ``noise`` | ``False`` | the seeded §8 state disturbance, reseeded by ``reset(seed=...)`` |
    | ``action_mode`` | ``"normalized"`` | or ``"metres"``, or ``"residual"`` (around the reference input) |
    | ``residual_scale`` | 0.02 | rest-length correction of a full residual action, m |
    | ``action_margin`` | 0.02 | widening of the rest-length range, m |
    | ``reference_lookahead`` | (1, 10, 50) | reference samples in the observation |
    | ``reference_input_lookahead`` | () | reference inputs (inverse-statics rest lengths) in the observation, steps ahead |
    | ``position_weight``, ``angle_weight``, ``action_rate_weight``, ``termination_penalty`` | 100, 10, 0.01, 1000 | reward weights |
    | ``collision_distance`` | 0.005 | m; 0 disables the collision check |
    | ``reset_noise_scale`` | 0.0 | m and rad |
    | ``render_mode`` | ``None`` | ``"rgb_array"``: side view drawn in Rust; ``"human"``: the same frames in a matplotlib window (none when headless) |
    | ``width``, ``height`` | 480, 480 | frame size, pixels |
    | ``render_fps`` | 30 | playback rate of the frames, ``metadata["render_fps"]`` (an integer, 1 to 240; see Rendering) |
    | ``render_inset`` | ``True`` | draw the zoomed inset of the top vertebra |

    ## Rendering
    An ``rgb_array`` frame is the side view (x–z plane): the vertebrae (legs and nodes), the
    cables coloured by tension from blue (slack) to red (≥ ``_core.TENSION_SCALE`` = 50 N),
    the reference paths of the vertebra centres and their current targets (green). Written on
    it: the simulated time and the top vertebra's position error in mm (top left) and the
    tension colour scale with its end values (top right); with ``render_inset`` (default), a
    square under the scale magnifies the top vertebra around its target, 24 mm across with a
    5 mm scale bar, so a 1 mm error is visible. Frames are deterministic: the same state gives
    the same pixels.

    Recorded videos (``gymnasium.wrappers.RecordVideo``) hold one frame per control step,
    played at ``render_fps``: slow motion, at ``render_fps`` × control period of real time
    (1/33 at the default 1 ms period: the 0.6 s episode lasts 20 s; 1/3333 with
    ``timing="paper"``, whose period is 10 µs). Playing at the control rate instead would need
    1000 (or 100 000) fps, which players and decoders read as 0 fps. Frames are drawn for every
    step rather than every k-th so no step's motion is lost, and the 79-step 3D paper run still
    makes a 2.6 s video.

    ## Version History
    * v0: initial version.
    """

    _model = "2d"

    def __init__(self, render_mode: str | None = None, width: int = 480, height: int = 480, **kwargs):
        super().__init__(1, render_mode, width, height, kwargs)
