"""tools/pareto.py: the front of a set whose dominated points are known by construction."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tools"))
from pareto import pareto_front  # noqa: E402


def test_dominated_points_are_left_off():
    points = [(1.0, 10.0, "cheap"), (2.0, 12.0, "dearer and worse"), (3.0, 5.0, "middle"),
              (3.0, 6.0, "same cost, worse"), (10.0, 5.0, "dearer, no better"), (20.0, 0.5, "best")]
    assert [p[2] for p in pareto_front(points)] == ["cheap", "middle", "best"]


def test_every_point_of_a_strict_trade_is_on_the_front():
    points = [(c, 1.0 / c, str(c)) for c in (5.0, 1.0, 3.0, 2.0)]
    assert [p[0] for p in pareto_front(points)] == [1.0, 2.0, 3.0, 5.0]
