"""``ultraspine/Bend3D-v0``: the spatial spine of n moving vertebrae follows the bending reference."""

from __future__ import annotations

from ._base import BendEnv


class Bend3DEnv(BendEnv):
    r"""
    ## Description
    The 3D ULTRA Spine: ``vertebrae`` (default 3) moving vertebrae stacked on a fixed one, each
    an X of five point masses, every pair joined by eight elastic cables (four vertical, four
    saddle). Moving vertebra i of n follows an arc of radius 0.1·i m about the fixed
    vertebra's centre, bending (and turning, G = β) from 0 to β_i = −(π/8)/(1 + (n − i)/2)
    over 0.5 s (minimum jerk), then holds for 0.1 s. Physical cable law, RK4 at h = 0.1 ms,
    ten internal steps per 1 ms control step, in Rust.

    ## Action Space
    `Box(-1, 1, (8n,), float32)` by default (``action_mode="normalized"``; 24 entries for
    n = 3), each mapped linearly to a rest length in [low_j, high_j] (the span of the
    inverse-statics reference inputs widened by ``action_margin`` = 0.02 m). With
    ``action_mode="metres"`` the action is the rest lengths in metres; with
    ``action_mode="residual"`` it scales a correction of ±``residual_scale`` (0.02 m) around
    the inverse-statics reference input at the current step (zero: the ``feedforward``
    policy), the rest length clipped into [low_j, high_j]. Out-of-box entries
    are clipped and counted in ``info["clipped_actions"]``; NaN/inf raise ``ValueError``
    naming the index, the environment unchanged.

    | Num        | Action (rest length of the cables between vertebrae k−1 and k, k = 1..n) | Unit      |
    |------------|----------------------------------------------------------------------------|-----------|
    | 8(k−1)+0–3 | vertical cables, node j of vertebra k−1 → node j of vertebra k (j = 1..4)  | m (range) |
    | 8(k−1)+4–7 | saddle cables, top nodes 3, 4 of k−1 → bottom nodes 1, 2 of k              | m (range) |

    ## Observation Space
    `Box(low, high, (12n·(1 + L) + 8n,), float32)` (168 for n = 3 and L = 3 look-ahead
    samples) with finite bounds: positions ±1 m, angles ±π rad, velocities ±20 m/s or rad/s (or twice the reference's
    largest velocity where that is larger, as with ``timing="paper"``).

    | Num                | Observation                                                      | Unit   |
    |--------------------|------------------------------------------------------------------|--------|
    | 12(i−1)+0–2        | centre x, y, z of moving vertebra i (bottom first)               | m      |
    | 12(i−1)+3–5        | Euler angles T, G (bending), P of vertebra i                     | rad    |
    | 12(i−1)+6–8        | centre velocities                                                | m/s    |
    | 12(i−1)+9–11       | Euler angle rates                                                | rad/s  |
    | 12n·(1+l) + ...    | reference state ``reference_lookahead[l]`` steps ahead, same layout | SI  |
    | 12n·(1+L) + 8n·r + 0..8n | reference input ``reference_input_lookahead[r]`` steps ahead (action box units; none by default) | as the action |
    | 12n·(1+L) + 8n·R + 0..8n | previous action (action units)                             | as the action |

    ## Rewards
    With e_p the mean over vertebrae of the centre's distance from the reference (m), e_G the
    mean bending-angle error (rad), and Δa the change of the normalised action:

    | Component (``info`` key) | Value                                       | Default weight |
    |--------------------------|---------------------------------------------|----------------|
    | ``reward_position``      | −position_weight · e_p                      | 100 1/m        |
    | ``reward_angle``         | −angle_weight · e_G                         | 10 1/rad       |
    | ``reward_action_rate``   | −action_rate_weight · mean(Δa²)             | 0.01           |
    | ``reward_termination``   | −termination_penalty on a terminating step  | 1000           |

    The reward is exactly the sum of the four components; ``info`` also carries the top
    vertebra's errors (``top_position_error``, ``top_angle_error``).

    ## Starting State
    The first reference sample (rest pose, at rest), rest lengths of the reference input at
    t = 0, positions and angles perturbed by U(−reset_noise_scale, reset_noise_scale)
    (default 0). ``reset(options={"initial_state": x})`` starts from a given state.

    ## Episode End
    ### Termination
    1. ``collision``: legs of two vertebrae closer than ``collision_distance`` (5 mm);
    2. ``euler_singularity``: a vertebra reached |G| = π/2 (the step is refused, state kept);
    3. ``non_finite_state``: the integration diverged (state kept);
    4. ``out_of_bounds``: a state entry outside the observation bounds.

    ### Truncation
    Only through ``max_episode_steps`` = 600 (0.6 s at 1 ms), set by ``gymnasium.make``.

    ## Rendering
    As :class:`~ultraspine.envs.Bend2DEnv` (``render_fps``, ``render_inset``): frames show
    every vertebra, the inset the top one.

    ## Arguments
    As :class:`~ultraspine.envs.Bend2DEnv`, plus ``vertebrae`` (1 to 7, default 3: from 8 on the
    bending reference has poses without a static equilibrium; ``ultraspine._core.MAX_TASK_VERTEBRAE``).
    ``timing="paper"`` is the original 80-point, 1 ms reference (79 steps; pass
    ``max_episode_steps=79``); ``variant="legacy"`` the ``acc2017`` model (n = 3, paper timing).

    ## Version History
    * v0: initial version.
    """

    _model = "3d"

    def __init__(
        self,
        vertebrae: int = 3,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
        **kwargs,
    ):
        super().__init__(vertebrae, render_mode, width, height, kwargs)
