"""The allocator's response table: a ``given`` alignment's initial errors and the gravity field
are fixed variances, bias instability is a decision group."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from linerr.allocate.adapter import response_table_from_budget
from linerr.earth import THESIS_EARTH
from linerr.gravity import GravityDisturbance
from linerr.propagate import error_budget
from linerr.sensors import SensorSet, SourceSpec
from tests.errormodel.synth import stationary


def test_given_initial_errors_are_a_fixed_variance(thesis_trajectory: Any) -> None:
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


def test_bias_instability_is_decided_gravity_is_fixed():
    traj = stationary(THESIS_EARTH, duration=120.0)
    sigma = 0.3 * np.pi / 180 / 3600
    sset = SensorSet(
        "gm",
        (
            SourceSpec("gyro.bias.x", 1e-7),
            SourceSpec("gyro.bias_instability.x", sigma, correlation_time=300.0),
        ),
    )
    grav = GravityDisturbance(deflection=2.4e-5, deflection_distance=37040.0)
    budget = error_budget(traj, sset, gravity=grav)
    table = response_table_from_budget(budget, sset)
    assert table.noise_sources == ("gyro.bias_instability.x",)
    assert table.sources == ("gyro.bias.x",)
    # the decided GM source's variance is per unit sigma^2: at its nominal it gives the budget's
    k = -1
    i_var = budget.covariance.noise_index.index(
        budget.covariance.names.index("gyro.bias_instability.x")
    )
    assert table.noise_unit_variance is not None
    assert table.noise_unit_variance[k, 0, 0] * sigma**2 == pytest.approx(
        budget.covariance.noise_variance[i_var, k, 3], rel=1e-12
    )
    # gravity (at rest: a constant deflection) sits in the fixed variance
    assert np.max(table.noise_variance) > 0.0
