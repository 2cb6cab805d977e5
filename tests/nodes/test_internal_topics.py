"""The controller node labels its internals per step exactly as the in-process runner's bag
(auv_eval.bag_writer.controller_internal_series), for every law."""
from __future__ import annotations

import numpy as np
import pytest

from auv_control.controller_factory import make_controller
from auv_control.nodes.internal_topics import INTERNAL_TOPIC_KEYS, internal_vectors
from auv_eval.bag_writer import INTERNAL_TOPIC_KEYS as BAG_KEYS
from auv_eval.bag_writer import controller_internal_series
from auv_sim.vehicle import Vehicle


@pytest.mark.parametrize("name", ["lqr", "mrac", "mrafc"])
def test_internal_vectors_equal_the_bag_writers_series(name: str) -> None:
    vehicle = Vehicle.paper_auv()
    ctl = make_controller(name, vehicle)
    x0 = np.array([2.5, -2.5, 0, 0, 0, np.pi, 0, 0, 0, 0, 0, 0])
    ctl.reset(x0)
    eta_ref = np.array([2.6, -2.4, 0.1, 0, 0, 3.0])
    steps = [ctl.update(0.005 * k, x0 + 0.01 * k, eta_ref, np.zeros(6)).internals for k in range(4)]
    series = controller_internal_series(name, {key: np.array([s[key] for s in steps]) for key in steps[0]})
    for k, internals in enumerate(steps):
        got = internal_vectors(name, internals)
        assert set(got) == set(series)
        for key, (labels, values, frame_id) in got.items():
            assert labels == series[key].labels
            assert frame_id == series[key].frame_id
            assert np.array_equal(values, series[key].values[k])
    assert set(INTERNAL_TOPIC_KEYS) == set(BAG_KEYS)
    if name == "lqr":
        assert internal_vectors(name, steps[0]) == {}
    if name == "mrafc":
        labels = internal_vectors(name, steps[0])["membership_degrees"][0]
        assert labels == ("mu_1", "mu_2", "mu_3", "mu_4", "plant.mu_1", "plant.mu_2", "plant.mu_3", "plant.mu_4")


@pytest.mark.parametrize("name", ["mrac", "mrafc"])
def test_internal_topic_plan_gives_internal_vectors_of_later_steps(name: str) -> None:
    from auv_control.nodes.internal_topics import InternalTopicPlan

    vehicle = Vehicle.paper_auv()
    ctl = make_controller(name, vehicle)
    x0 = np.array([2.5, -2.5, 0, 0, 0, np.pi, 0, 0, 0, 0, 0, 0])
    ctl.reset(x0)
    eta_ref = np.array([2.6, -2.4, 0.1, 0, 0, 3.0])
    steps = [ctl.update(0.005 * k, x0 + 0.01 * k, eta_ref, np.zeros(6)).internals for k in range(5)]
    plan = InternalTopicPlan(name, steps[0])
    for internals in steps[1:]:
        assert plan.matches(name, internals)
        expected = internal_vectors(name, internals)
        got = plan.values(internals)
        assert [key for key, _ in got] == list(expected)
        for key, values in got:
            assert plan.labels[key] == (expected[key][0], expected[key][2])
            assert np.array_equal(np.array(values), expected[key][1])
    shorter = dict(steps[0], mu_plant=np.array(steps[0]["mu_plant"])[:2]) if name == "mrafc" else \
        dict(steps[0], x_m=np.zeros(6))
    assert not plan.matches(name, shorter)  # another shape: the node builds a new plan
    assert not plan.matches("lqr" if name != "lqr" else "mrac", steps[1])
