"""The Python API on a scenario: the same answers as the commands, with the scenario's options."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from linerr.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]


def test_budget_uses_the_scenario_options() -> None:
    from linerr.propagate import error_budget

    sc = load_scenario("thesis")
    traj = sc.trajectory(duration=120.0)
    by_hand = error_budget(
        traj, sc.sensors(), output_rate=sc.analysis.output_rate, vertical=sc.vertical()
    )
    api = sc.budget(trajectory=traj)
    np.testing.assert_array_equal(api.responses.linear, by_hand.responses.linear)
    assert api.model.vertical == by_hand.model.vertical  # the scenario's 100 s baro loop


def test_simulate_uses_the_scenario_options() -> None:
    from linerr.nav import simulate

    sc = load_scenario("thesis")
    traj = sc.trajectory(duration=120.0)
    by_hand = simulate(traj, sc.sensors(), rng=sc.analysis.seed, **sc.simulator_options())
    api = sc.simulate(trajectory=traj)
    for name in ("v_north", "lat", "yaw"):
        np.testing.assert_array_equal(api.errors[name], by_hand.errors[name])


def test_readme_python_example_runs(tmp_path: Path, monkeypatch) -> None:
    """The README's Python example is run as it stands, so it cannot go stale."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "README.md has no python example"
    monkeypatch.chdir(tmp_path)
    namespace: dict[str, object] = {}
    exec(compile(blocks[0], "README.md", "exec"), namespace)
    assert len(blocks[0].strip().splitlines()) <= 12


def test_budget_and_simulate_honour_a_given_alignment(tmp_path: Path) -> None:
    """A ``given`` alignment: its one-sigma values are the budget's initial-condition
    tolerances, and Scenario.simulate starts at +1 sigma of each (the deterministic reading)."""
    p = tmp_path / "given.toml"
    p.write_text(
        '[profile]\npreset = "thesis"\n[sensors]\nset = "ideal"\n[analysis]\nduration = "2 min"\n'
        '[alignment]\nmode = "given"\nheading = "0.1 deg"\nposition = "10 m"\n'
    )
    sc = load_scenario(p)
    b = sc.budget()
    src = b.responses.sources
    assert src.tolerance[src.index("init.attitude.yaw")] == np.radians(0.1)
    assert src.tolerance[src.index("init.position.east")] == 10.0
    assert src.tolerance[src.index("init.velocity.north")] == 0.0
    res = sc.simulate()
    lin = b.responses.combine()
    np.testing.assert_allclose(res.errors["yaw"][0], np.radians(0.1), rtol=1e-9)
    # a 10 m position error at t = 0, ground distance
    np.testing.assert_allclose(
        res.errors["horizontal_position"][0], np.hypot(10.0, 10.0), rtol=1e-6
    )
    np.testing.assert_allclose(lin["horizontal_position"][0], np.hypot(10.0, 10.0), rtol=1e-9)


def test_a_scenario_builds_its_profile_controls_once() -> None:
    """The parse test-builds the profile with the scenario's earth gravity at the start, the
    build its trajectory reuses (a command used to build it twice: about 40 ms)."""
    from linerr.profile import controls

    controls._BUILT.clear()
    sc = load_scenario("thesis")
    sc.trajectory()
    assert len(controls._BUILT) == 1
