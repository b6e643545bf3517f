"""toppra pieces keep every velocity and acceleration limit at the dense check times, not
only within the verifier's 0.1 % tolerance: on the iterative planner's MoPICK path (141
rest-to-rest pieces, many of them a few centimetres long) the grid refinement alone left
five pieces up to 0.13 % over, which the exported file then failed verification on. Both
ways of driving the diff-drive bases (stop and turn; smooth runs with wheel-rim limits)."""

from __future__ import annotations

import time

import pytest

from planner.planning.multi_segment import plan_scenario
from planner.scenario import load_scenario
from planner.timing.geometric import build_geometric_path
from planner.timing.limits import default_limits
from planner.timing.report import limit_use
from planner.timing.toppra_param import solve_refined
from planner.timing.trajectory import Trajectory


@pytest.fixture(scope="module", params=["stop", "smooth"])
def pieces(request):
    sc = load_scenario("mopick_iterative")
    path = plan_scenario(sc, "iterative", None, 1)
    assert path.ok, path.reason
    return sc, build_geometric_path(sc, path, drive=request.param), request.param


def test_every_toppra_piece_within_its_limits_at_the_dense_times(pieces):
    sc, geo, drive = pieces
    robot, lim, pay = sc.robot, default_limits(sc.robot), sc.payloads()
    # stop and turn: the many short pieces of the regression; smooth: a few long runs
    assert len(geo.pieces) > 100 if drive == "stop" else len(geo.pieces) < 100
    worst = 0.0
    t0 = time.perf_counter()
    for k, piece in enumerate(geo.pieces):
        tp = solve_refined(robot, piece, lim, pay)
        one = Trajectory(robot, "toppra", [tp], pay, lim)
        v, a, _ = limit_use(robot, lim, one.evaluate(one.dense_times()))
        assert v.ratio <= 1.0 and a.ratio <= 1.0, (k, piece.kind, piece.length, v.ratio, a.ratio)
        worst = max(worst, v.ratio, a.ratio)
    assert worst > 0.99  # the limits are used, not avoided by slowing everything down
    print(f"{len(geo.pieces)} pieces in {time.perf_counter() - t0:.1f} s, largest ratio {worst:.5f}")
