"""geodesic.Robot and geodesic.Metric against the mathematics of metrics/metric.h: G symmetric
positive definite, the arc-length metric the pullback JᵀJ of the tip position (docs/theory.md
eq T5) with J from finite differences of Robot.position, and its spray the straight task line
(eq T6: the tip's acceleration along a geodesic is zero)."""
import numpy as np
import pytest

import geodesic

# Finite differences of smooth maps of O(1) values: the central step eps^(1/3) balances
# truncation (h²) and round-off (eps/h), leaving errors of about eps^(2/3) ≈ 4e-11.
H = np.finfo(float).eps ** (1 / 3)
FD_TOL = 1e-8

ROBOTS = [{"model": "paper_mobile_3r", "d": 0.0, "h": 0.0}, {"model": "paper_arm"}]


def random_q(robot, rng, count):
    """Configurations away from the arm's singular set (sin θ3 = 0 for the paper's elbow)."""
    out = []
    while len(out) < count:
        q = rng.uniform(-1.5, 1.5, robot.dof)
        if robot.dof == 3 and abs(np.sin(q[2])) < 0.2:
            continue
        out.append(q)
    return out


def fd_jacobian(robot, q):
    n = robot.dof
    columns = []
    for k in range(n):
        e = np.zeros(n)
        e[k] = H
        columns.append((robot.position(q + e) - robot.position(q - e)) / (2 * H))
    return np.column_stack(columns)


@pytest.mark.parametrize("params", ROBOTS, ids=lambda p: p["model"])
def test_arc_length_G_is_symmetric_positive_definite_and_the_pullback(params):
    robot = geodesic.Robot(params)
    metric = geodesic.Metric(robot, {"type": "arc_length"})
    assert metric.dimension == robot.dof == 3
    rng = np.random.default_rng(1)
    for q in random_q(robot, rng, 20):
        G = metric.G(q)
        assert G.shape == (3, 3)
        np.testing.assert_array_equal(G, G.T)
        assert np.linalg.eigvalsh(G).min() > 0
        J = fd_jacobian(robot, q)
        scale = max(1.0, np.abs(G).max())
        assert np.abs(G - J.T @ J).max() < FD_TOL * scale
        # The analytical Jacobian: the same identity to round-off.
        Ja = robot.jacobian(q)
        assert np.abs(Ja - J).max() < FD_TOL
        assert np.abs(G - Ja.T @ Ja).max() < 1e-12 * scale


def test_kinetic_energy_G_is_not_the_arc_length_pullback():
    """A positive control: the comparison above separates metrics."""
    robot = geodesic.Robot({"model": "paper_arm"})
    metric = geodesic.Metric(robot, {"type": "kinetic_energy"})
    q = np.array([0.3, 0.5, 1.0])
    G = metric.G(q)
    np.testing.assert_allclose(G, G.T, rtol=0, atol=1e-12 * np.abs(G).max())
    assert np.linalg.eigvalsh(G).min() > 0
    J = fd_jacobian(robot, q)
    assert np.abs(G - J.T @ J).max() > 1e-3


@pytest.mark.parametrize("params", ROBOTS, ids=lambda p: p["model"])
def test_arc_length_spray_keeps_the_tip_on_a_straight_line(params):
    """p(q(t)) is straight at constant speed, so d²p/dt² = J a + ∂²p(q̇, q̇) = 0, measured by
    central differences of p along q + h q̇ + h²/2 a."""
    robot = geodesic.Robot(params)
    metric = geodesic.Metric(robot, {"type": "arc_length"})
    rng = np.random.default_rng(2)
    h = 1e-4  # second differences: truncation h² |p''''| and round-off eps/h² both ~1e-8
    for q in random_q(robot, rng, 10):
        qd = rng.normal(size=3)
        a = metric.acceleration(q, qd)
        assert a is not None and a.shape == (3,)

        def p(s, acc):
            return robot.position(q + s * qd + 0.5 * s * s * acc)

        def tip_acceleration(acc):
            return (p(h, acc) - 2 * p(0.0, acc) + p(-h, acc)) / (h * h)

        assert np.abs(tip_acceleration(a)).max() < 1e-5 * max(1.0, qd @ qd)
        # Without the spray the tip curves: the check can fail.
        assert np.abs(tip_acceleration(np.zeros(3))).max() > 1e-2
        assert metric.speed(q, qd) == pytest.approx(qd @ metric.G(q) @ qd, rel=1e-14)


def test_inspect_reports_G_and_the_acceleration():
    robot = geodesic.Robot({"model": "paper_arm"})
    metric = geodesic.Metric(robot, {"type": "arc_length"})
    q, qd = np.array([0.1, 0.6, 0.9]), np.array([0.2, -0.1, 0.3])
    out = metric.inspect(q, qd)
    np.testing.assert_array_equal(out["G"], metric.G(q))
    np.testing.assert_array_equal(out["acceleration"], metric.acceleration(q, qd))
    np.testing.assert_allclose(out["frame"]["position"], robot.position(q), rtol=0, atol=0)
    eig = np.linalg.eigvalsh(metric.G(q))
    assert out["condition_number"] == pytest.approx(eig.max() / eig.min(), rel=1e-10)


def test_singular_metric_gives_no_acceleration():
    """At θ3 = 0 the paper arm is stretched out: G = JᵀJ is singular, and the spray is None."""
    robot = geodesic.Robot({"model": "paper_mobile_3r", "d": 0.0, "h": 0.0})
    metric = geodesic.Metric(robot, {"type": "arc_length"})
    q = np.array([0.2, 0.4, 0.0])
    assert np.linalg.eigvalsh(metric.G(q)).min() < 1e-12
    assert metric.acceleration(q, np.array([0.1, 0.2, 0.3])) is None


def test_bad_input_raises_value_error_naming_the_field():
    with pytest.raises(ValueError, match=r"^robot\.model: unknown robot model \"nope\""):
        geodesic.Robot({"model": "nope"})
    with pytest.raises(ValueError, match=r"^robot\.dd: unknown field"):
        geodesic.Robot({"model": "paper_mobile_3r", "dd": 1.0})
    robot = geodesic.Robot({"model": "paper_arm"})
    with pytest.raises(ValueError, match=r"^metric\.type: unknown metric \"nope\""):
        geodesic.Metric(robot, {"type": "nope"})
    metric = geodesic.Metric(robot, {"type": "arc_length"})
    with pytest.raises(ValueError, match=r"^q: expected 3 values, got 2$"):
        metric.G([0.1, 0.2])
    with pytest.raises(ValueError, match=r"^qd: expected 3 values, got 4$"):
        metric.acceleration([0.1, 0.2, 0.3], [1, 2, 3, 4])
    with pytest.raises(ValueError, match=r"^q: expected finite values$"):
        robot.position([0.1, np.nan, 0.3])
    with pytest.raises(ValueError, match=r"^frame: no frame \"nope\""):
        robot.position([0.1, 0.2, 0.3], frame="nope")
