"""geodesic.run and geodesic.solve on the paper's straight line (experiments/configs/paper_3r.json):
the arc-length geodesic is the straight task segment at constant speed (docs/theory.md eq T6), so
every converged run must be the closed form, and solve() must reproduce run()."""
import copy
import json
import os
import threading
import time

import numpy as np
import pytest

import geodesic

SOURCE_DIR = os.environ.get("GEO_SOURCE_DIR",
                            os.path.join(os.path.dirname(__file__), "..", ".."))
CONFIG = os.path.join(SOURCE_DIR, "experiments", "configs", "paper_3r.json")
P1 = np.array([1.1422, 0.0414, 1.4506])
P2 = np.array([0.9327, 0.1968, 1.5304])


@pytest.fixture(scope="module")
def config():
    with open(CONFIG, encoding="utf-8") as f:
        return json.load(f)


@pytest.fixture(scope="module")
def result():
    return geodesic.run(CONFIG)


def test_run_paper_3r_gives_the_closed_form(result, config):
    assert result["name"] == "paper_3r"
    assert result["joint_names"] == ["theta1", "theta2", "theta3"]
    assert [r["label"] for r in result["runs"]] == [r["label"] for r in config["runs"]]
    samples = config["samples"]
    robot = geodesic.Robot(config["robot"])
    for run in result["runs"]:
        assert run["status"] == "converged", run["message"]
        tr = run["trajectory"]
        assert isinstance(tr["q"], np.ndarray) and tr["q"].dtype == np.float64
        assert tr["t"].shape == (samples,)
        for key in ("q", "qd", "qdd", "qddd", "task"):
            assert tr[key].shape == (samples, 3), key
        assert run["measures"]["reference_error"] < 1e-8
        # Independently of the reference: the tip follows P1 + t (P2 - P1).
        line = P1 + tr["t"][:, None] * (P2 - P1)
        tip = np.array([robot.position(q) for q in tr["q"]])
        assert np.abs(tip - line).max() < 1e-8
        np.testing.assert_allclose(tr["task"], tip, rtol=0, atol=1e-14)
        assert run["measures"]["length"] == pytest.approx(np.linalg.norm(P2 - P1), rel=1e-8)


def test_run_accepts_a_dict_with_numpy_values(config):
    cfg = copy.deepcopy(config)
    cfg["start"]["position"] = np.array(cfg["start"]["position"])
    cfg["samples"] = np.int64(21)
    cfg["runs"] = [cfg["runs"][0]]
    cfg["runs"][0]["repeat"] = 1
    out = geodesic.run(cfg)
    assert out["runs"][0]["status"] == "converged"
    assert out["runs"][0]["trajectory"]["q"].shape == (21, 3)
    assert out["config"]["samples"] == 21


def test_solve_agrees_with_run(result, config):
    robot = geodesic.Robot(config["robot"])
    metric = geodesic.Metric(robot, config["metric"])
    q_start, q_goal = np.array(result["q_start"]), np.array(result["q_goal"])
    for i in (0, 3):  # RK4 shooting and collocation
        spec = config["runs"][i]
        out = geodesic.solve(robot, metric, q_start, q_goal, bvp=spec["bvp"],
                             integrator=spec.get("integrator"), samples=config["samples"])
        ran = result["runs"][i]
        assert out["status"] == "converged", out["message"]
        assert out["joint_names"] == result["joint_names"]
        assert out["iterations"] == ran["iterations"]
        for key in ("q", "qd", "qdd"):
            np.testing.assert_allclose(out["trajectory"][key], ran["trajectory"][key], rtol=0,
                                       atol=1e-12)
        np.testing.assert_array_equal(out["trajectory"]["q"][0], q_start)
        np.testing.assert_allclose(out["trajectory"]["q"][-1], q_goal, rtol=0, atol=1e-12)
        assert out["measures"]["length"] == pytest.approx(ran["measures"]["length"], rel=1e-12)


def test_solve_is_a_geodesic_of_constant_speed():
    """A kinetic-energy geodesic on the multibody arm: the speed q̇ᵀGq̇ is constant along it."""
    robot = geodesic.Robot({"model": "paper_arm"})
    metric = geodesic.Metric(robot, {"type": "kinetic_energy"})
    out = geodesic.solve(robot, metric, [0.1, 0.4, 0.9], [0.5, 0.2, 1.3],
                         bvp={"type": "shooting", "tol": 1e-12},
                         integrator={"type": "rk4", "steps": 400}, samples=51)
    assert out["status"] == "converged", out["message"]
    tr = out["trajectory"]
    speed = np.array([metric.speed(q, qd) for q, qd in zip(tr["q"], tr["qd"])])
    assert np.ptp(speed) < 1e-9 * speed.mean()
    # The samples satisfy the geodesic equation q̈ = a(q, q̇).
    for q, qd, qdd in zip(tr["q"], tr["qd"], tr["qdd"]):
        np.testing.assert_allclose(qdd, metric.acceleration(q, qd), rtol=0, atol=1e-8)


def test_run_errors_name_the_field(config):
    cfg = copy.deepcopy(config)
    cfg["start"] = {"joints": [0.1, 0.2]}
    with pytest.raises(ValueError, match=r"^start\.joints: expected 3 values, got 2$"):
        geodesic.run(cfg)
    cfg = copy.deepcopy(config)
    cfg["runs"][1]["integrator"]["rtol"] = -1.0
    with pytest.raises(ValueError, match=r"^runs\[1\]\.integrator\.rtol: "):
        geodesic.run(cfg)
    cfg = copy.deepcopy(config)
    cfg["samples"] = object()
    with pytest.raises(ValueError, match=r"^samples: cannot be written as JSON"):
        geodesic.run(cfg)
    with pytest.raises(ValueError, match=r"^runs: "):
        geodesic.run({k: v for k, v in config.items() if k != "runs"})


def test_solve_errors_name_the_argument(config):
    robot = geodesic.Robot(config["robot"])
    metric = geodesic.Metric(robot, config["metric"])
    q = [0.04, 0.5, 0.8]
    with pytest.raises(ValueError, match=r"^q_start: expected 3 values, got 2$"):
        geodesic.solve(robot, metric, [0.1, 0.2], q)
    with pytest.raises(ValueError, match=r"^bvp\.tol: "):
        geodesic.solve(robot, metric, q, q, bvp={"type": "shooting", "tol": -1.0})
    with pytest.raises(ValueError, match=r"^bvp\.type: unknown"):
        geodesic.solve(robot, metric, q, q, bvp={"type": "nope"})
    with pytest.raises(ValueError, match=r"^q_goal: "):  # singular: θ3 = 0
        geodesic.solve(robot, metric, q, [0.1, 0.2, 0.0])
    other = geodesic.Robot(config["robot"])
    with pytest.raises(ValueError, match=r"^metric: built on another Robot$"):
        geodesic.solve(other, metric, q, q)


def test_long_solves_release_the_gil():
    """While a solve runs in another thread this one keeps running Python code."""
    # The 50-link chain's kinetic-energy geodesic by RK4 shooting: about 0.3 s.
    with open(os.path.join(SOURCE_DIR, "experiments", "configs", "chain_scaling_n050.json"),
              encoding="utf-8") as f:
        cfg = json.load(f)
    robot = geodesic.Robot(cfg["robot"])
    metric = geodesic.Metric(robot, cfg["metric"])
    spec = cfg["runs"][0]
    assert spec["integrator"]["type"] == "rk4"
    done = {}

    def work():
        t0 = time.perf_counter()
        done["out"] = geodesic.solve(robot, metric, cfg["start"]["joints"],
                                     cfg["goal"]["joints"], bvp=spec["bvp"],
                                     integrator=spec["integrator"], samples=11)
        done["seconds"] = time.perf_counter() - t0

    worker = threading.Thread(target=work)
    ticks = 0
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    assert done["out"]["status"] == "converged", done["out"]["message"]
    # Held GIL: this loop would wait for the whole solve, a handful of ticks at most.
    # With the GIL held this loop could not run during the solve: a few ticks at most.
    assert done["seconds"] > 0.1, "the solve is too quick to tell"
    assert ticks >= 20
