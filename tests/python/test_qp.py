"""imacatch.DenseQp and imacatch.HierarchicalQp against closed forms solved in numpy."""
import numpy as np
import pytest

import imacatch

S = imacatch.QpStatus


def random_qp(rng, n, m):
    M = rng.standard_normal((n, n))
    H = M @ M.T + n * np.eye(n)
    return np.asfortranarray(H), rng.standard_normal(n), np.asfortranarray(rng.standard_normal((m, n)))


def test_equality_qp_equals_the_kkt_system():
    rng = np.random.default_rng(1)
    n, m = 8, 3
    H, g, A = random_qp(rng, n, m)
    b = rng.standard_normal(m)
    qp = imacatch.DenseQp(n, m)
    assert qp.solve(H, g, A=A, bl=b, bu=b) == S.optimal
    # [H A'; A 0] [x; -y] = [-g; b]  (OSQP sign: H x + g + A' y = 0)
    K = np.block([[H, A.T], [A, np.zeros((m, m))]])
    sol = np.linalg.solve(K, np.concatenate([-g, b]))
    assert np.allclose(qp.x, sol[:n], atol=1e-10)
    assert np.allclose(qp.y_rows, sol[n:], atol=1e-9)
    assert qp.info.objective == pytest.approx(0.5 * sol[:n] @ H @ sol[:n] + g @ sol[:n], rel=1e-12)
    assert all(qp.active(n + i) == imacatch.Active.equality for i in range(m))
    # The certified check's figures: -1 when the exact solve skipped it, else within its tolerances.
    assert qp.info.duality_gap == -1.0 or 0.0 <= qp.info.duality_gap <= 1e-8
    assert qp.info.dual_sign_residual == -1.0 or 0.0 <= qp.info.dual_sign_residual <= 1e-6


def test_bounds_without_rows_equal_the_box_projection_of_a_diagonal_qp():
    # Diagonal H: the problem separates, x_i = clip(-g_i / h_i, lb_i, ub_i).
    h = np.array([1.0, 2.0, 4.0, 0.5])
    g = np.array([3.0, -5.0, 0.4, 1.0])
    lb, ub = np.full(4, -1.0), np.full(4, 1.0)
    qp = imacatch.DenseQp(4)
    assert qp.solve(np.diag(h), g, lb, ub) == S.optimal
    assert np.allclose(qp.x, np.clip(-g / h, lb, ub), atol=1e-12)
    # Multipliers: y = -(h x + g) on the active bounds, positive at the upper side.
    assert np.allclose(qp.y_bounds, -(h * qp.x + g), atol=1e-12)
    assert qp.active(0) == imacatch.Active.lower and qp.active(1) == imacatch.Active.upper


def test_warm_start_gives_the_same_optimum():
    rng = np.random.default_rng(2)
    n, m = 30, 20
    H, g, A = random_qp(rng, n, m)
    bl, bu = -np.ones(m), np.ones(m)
    qp = imacatch.DenseQp(n, m)
    assert qp.solve(H, g, A=A, bl=bl, bu=bu) == S.optimal
    cold = qp.x
    assert qp.solve(H, g, A=A, bl=bl, bu=bu, h_changed=False, a_changed=False) == S.optimal
    assert np.allclose(qp.x, cold, atol=1e-10)
    qp.reset_warm_start()
    assert qp.solve(H, g, A=A, bl=bl, bu=bu) == S.optimal and np.allclose(qp.x, cold, atol=1e-10)


def test_c_ordered_arrays_are_accepted():
    rng = np.random.default_rng(3)
    H, g, A = random_qp(rng, 5, 2)
    qp = imacatch.DenseQp(5, 2)
    qp.solve(np.ascontiguousarray(H), g, A=np.ascontiguousarray(A), bl=-np.ones(2), bu=np.ones(2))
    x_c = qp.x
    qp.reset_warm_start()
    qp.solve(H, g, A=A, bl=-np.ones(2), bu=np.ones(2))
    assert np.array_equal(qp.x, x_c)


def test_statuses():
    qp = imacatch.DenseQp(2, 1)
    I = np.eye(2)
    # x1 + x2 >= 3 with x <= 1: infeasible.
    assert qp.solve(I, np.zeros(2), ub=np.ones(2), A=np.ones((1, 2)), bl=[3.0], bu=[np.inf]) == S.infeasible
    assert qp.solve(-I, np.zeros(2), -np.ones(2), np.ones(2)) == S.non_convex
    assert qp.solve(I, np.array([np.nan, 0.0])) == S.invalid_input
    assert qp.solve(I, np.zeros(2), lb=np.ones(2), ub=np.zeros(2)) == S.invalid_input
    assert qp.status.name == "invalid_input" and qp.info.status == S.invalid_input


def test_shape_errors_name_the_argument():
    qp = imacatch.DenseQp(3, 1)
    with pytest.raises(ValueError, match="g has 2 entries, expected 3"):
        qp.solve(np.eye(3), np.zeros(2))
    with pytest.raises(ValueError, match="capacity n = 3"):
        qp.solve(np.eye(4), np.zeros(4))
    with pytest.raises(ValueError, match="A needs bl and bu"):
        qp.solve(np.eye(3), np.zeros(3), A=np.ones((1, 3)))
    with pytest.raises(ValueError, match="more than the capacity m = 1"):
        qp.solve(np.eye(3), np.zeros(3), A=np.ones((2, 3)), bl=np.zeros(2), bu=np.zeros(2))


def test_resize_and_active_count():
    qp = imacatch.DenseQp(2)
    qp.resize(3, 1)
    assert (qp.n, qp.m) == (3, 1)
    # min |x - (2, 2, 2)|^2 / 2 with x <= 1 and x1 + x2 + x3 = 1.5: bounds inactive, one equality.
    assert qp.solve(np.eye(3), -2.0 * np.ones(3), ub=np.ones(3), A=np.ones((1, 3)), bl=[1.5], bu=[1.5]) == S.optimal
    assert np.allclose(qp.x, 0.5) and qp.active_count == 1


def test_settings_round_trip():
    s = imacatch.DenseQpSettings()
    s.max_iter = 7
    qp = imacatch.DenseQp(2, 0, s)
    assert qp.settings.max_iter == 7 and qp.n == 2 and qp.m == 0


def test_hierarchy_equals_the_null_space_closed_form():
    # Level 0: A1 x = b1 (2 rows, 5 variables, exactly satisfiable); level 1: min |A2 x - b2|
    # within level 0's optimal set; level 2: min |x|^2 within both.
    rng = np.random.default_rng(4)
    n = 5
    A1, b1 = rng.standard_normal((2, n)), rng.standard_normal(2)
    A2, b2 = rng.standard_normal((2, n)), rng.standard_normal(2)
    h = imacatch.HierarchicalQp(n)
    assert h.add_level("first", A=A1, b=b1) == 0
    h.add_level("second", A=A2, b=b2)
    h.add_level("regularisation", regularisation=1.0)
    h.setup()
    assert h.solve() == S.optimal and h.levels == 3 and h.level_name(1) == "second"
    P1 = np.linalg.pinv(A1)
    N1 = np.eye(n) - P1 @ A1
    x1 = P1 @ b1
    x = x1 + N1 @ np.linalg.pinv(A2 @ N1) @ (b2 - A2 @ x1)  # minimum-norm in the remaining null space
    assert np.allclose(h.x, x, atol=1e-7)
    assert np.allclose(h.residual(0), A1 @ x - b1, atol=1e-7)
    assert np.allclose(h.residual(1), A2 @ x - b2, atol=1e-7)
    # Per-tick update: a new b1 moves the solution as the closed form does.
    b1_new = b1 + 0.1
    h.update_level(0, b=b1_new)
    assert h.solve() == S.optimal
    x1 = P1 @ b1_new
    assert np.allclose(h.x, x1 + N1 @ np.linalg.pinv(A2 @ N1) @ (b2 - A2 @ x1), atol=1e-7)


def test_hierarchy_shared_bounds_and_inequality_level():
    # min |x - 2|^2 with x <= 1 shared (2 variables), then regularisation: x = (1, 1).
    h = imacatch.HierarchicalQp(2)
    h.set_bounds(np.full(2, -10.0), np.ones(2))
    h.add_level("target", A=np.eye(2), b=np.full(2, 2.0))
    h.setup()
    assert h.solve() == S.optimal
    assert np.allclose(h.x, [1.0, 1.0], atol=1e-9)
    # An inequality level 0.5 <= x1 + x2 <= 0.8 above it: the target level is then the projection.
    g = imacatch.HierarchicalQp(2)
    g.add_level("band", C=np.ones((1, 2)), lo=[0.5], hi=[0.8])
    g.add_level("target", A=np.eye(2), b=np.full(2, 2.0))
    g.setup()
    assert g.solve() == S.optimal
    assert np.allclose(g.x, [0.4, 0.4], atol=1e-8)
    assert g.slack(0) == pytest.approx([0.0], abs=1e-9)
    # Shared rows: x1 - x2 = 0.2 as cl <= C x <= cu moves the projection to (0.5, 0.3).
    c = imacatch.HierarchicalQp(2, 1)
    c.set_constraints(np.array([[1.0, -1.0]]), [0.2], [0.2])
    c.add_level("band", C=np.ones((1, 2)), lo=[0.5], hi=[0.8])
    c.add_level("target", A=np.eye(2), b=np.full(2, 2.0))
    c.setup()
    assert c.solve() == S.optimal and np.allclose(c.x, [0.5, 0.3], atol=1e-8)
    c.reset_warm_start()
    assert c.solve() == S.optimal and np.allclose(c.x, [0.5, 0.3], atol=1e-8)
    assert c.info.status == S.optimal and c.info.failed_level == -1


def test_hierarchy_errors():
    h = imacatch.HierarchicalQp(3)
    with pytest.raises(ValueError, match="A is 2 x 2, expected 2 x 3"):
        h.add_level("bad", A=np.eye(2), b=np.zeros(2))
    with pytest.raises(ValueError, match="a level needs"):
        h.add_level("empty")
    with pytest.raises(ValueError, match="level 0 out of range"):
        h.update_level(0, b=np.zeros(1))
    with pytest.raises(ValueError, match="n = 0"):
        imacatch.HierarchicalQp(0)
    assert h.solve() == S.invalid_input  # no levels / no setup
