"""The allocator's response table honours a ``given`` alignment's initial errors."""

from __future__ import annotations

from typing import Any

import numpy as np

from linerr.allocate.adapter import response_table_from_budget


def test_given_initial_errors_are_a_fixed_variance(thesis_trajectory: Any) -> None:
    from linerr.propagate import error_budget
    from linerr.sensors import load_sensor_set

    ss = load_sensor_set("thesis-laser")
    sigma = 1e-3  # rad, heading one sigma
    base = error_budget(thesis_trajectory, ss)
    given = error_budget(thesis_trajectory, ss, init_tolerances={"init.attitude.yaw": sigma})
    t0 = response_table_from_budget(base, ss)
    t1 = response_table_from_budget(given, ss)
    assert t1.sources == t0.sources  # an initial error is not a decision variable
    r = given.responses
    y = r.per_unit("east", "init.attitude.yaw") * sigma
    # the outputs' order: v_north, v_east, pos_north, pos_east
    np.testing.assert_allclose(t1.noise_variance[:, 3] - t0.noise_variance[:, 3], y**2, rtol=1e-12)
    assert np.max(y**2) > 0.0
