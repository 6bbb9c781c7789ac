"""The report's figures find each quantity through the core's state layout."""

from __future__ import annotations

import pytest
from ultraspine import _core
from ultraspine.report import figure_size, state_layout


def test_the_reports_layout_is_the_cores():
    two = state_layout("bend2d", 6)
    assert (two["position_names"], two["angle_names"]) == (["x", "z"], ["θ"])
    assert two["positions"] == [[0, 1]] and two["angles"] == [[2]]
    assert two["position_rates"] == [[3, 4]] and two["angle_rates"] == [[5]]
    three = state_layout("bend3d", 36)
    core = _core.StateLayout("3d", 3)
    assert three["state_len"] == 36 and three["dof"] == 6
    assert three["positions"][2] == core.positions(2) == [24, 25, 26] and three["angles"][2] == [27, 28, 29]
    assert three["x_position"] == [0, 12, 24] and three["height"] == [2, 14, 26]
    assert three["bend_angle"] == [4, 16, 28]
    assert three["angle_rates"][0] == core.velocities(0)[3:] and three["position_rates"][1] == core.velocities(1)[:3]


def test_the_report_reads_the_vertebra_count_from_the_state_length():
    assert state_layout("bend3d-paper", 24)["vertebrae"] == 2
    assert state_layout("bend2d-legacy", 6)["vertebrae"] == 1
    with pytest.raises(ValueError, match="whole number of vertebrae"):
        state_layout("bend3d", 30)


def test_state_figures_grow_by_a_row_per_vertebra():
    one, seven = figure_size("states", 12, task="bend3d"), figure_size("states", 84, task="bend3d")
    assert one[0] == seven[0] == 6 * 260
    assert seven[1] - one[1] == 6 * 190
    assert figure_size("velocities", 6, task="bend2d") == (3 * 260, 190 + 70)
