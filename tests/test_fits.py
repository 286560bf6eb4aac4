"""lang/fits.py against geometry, Monte Carlo and the Cramér–Rao bound (bench/fit_theory.py,
an independent model of how the points arise), not against itself."""
import math

import numpy as np
import pytest

from bench import fit_theory as T
from pointing.lang import fits
from pointing.lang.values import Vector, construct as memo_construct


def _rot(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _angle(Ra, Rb):
    return math.degrees(np.linalg.norm(fits.rotvec(Ra.T @ Rb)))


# -- construct AB ---------------------------------------------------------------------------
@pytest.mark.parametrize("axes", fits.AXES)
def test_construct_every_axis_choice(axes):
    rng = np.random.default_rng(hash(axes) % 1000)
    R, o = _rot(rng), rng.normal(size=3) * 10
    a, b = "xyz".index(axes[0]), "xyz".index(axes[1])
    pa = o + 3.0 * R[:, a]
    pb = o + 2.0 * R[:, b] + 1.5 * R[:, a]      # in the AB-plane, on the +B side
    f = fits.construct([o, pa, pb], axes)
    assert np.allclose(f.R, R, atol=1e-12) and np.allclose(f.p, o)
    assert abs(np.linalg.det(f.R) - 1) < 1e-12
    assert f.dof == 0 and f.origin_err is None


def test_construct_zx_is_the_memos():
    rng = np.random.default_rng(5)
    P = rng.normal(size=(3, 3)) * 5
    m = memo_construct(*(Vector(p) for p in P))
    f = fits.construct(P, "zx")
    assert np.allclose(f.R, m.R, atol=1e-14) and np.allclose(f.p, m.p)


def test_construct_xy_is_the_industrial_user_frame():
    f = fits.construct([[1, 1, 0], [3, 1, 0], [2, 5, 0]], "xy")   # origin, +X, XY-plane
    assert np.allclose(f.R, np.eye(3)) and np.allclose(f.p, [1, 1, 0])


@pytest.mark.parametrize("pts, words", [
    ([[0, 0, 0], [0, 0, 0], [1, 0, 0]], "coincide"),
    ([[0, 0, 0], [0, 0, 1], [0, 0, 2]], "collinear")])
def test_construct_degenerate(pts, words):
    with pytest.raises(fits.FitError, match=words):
        fits.construct(pts, "xy")


def test_construct_bad_axes():
    with pytest.raises(fits.FitError, match="two different letters"):
        fits.construct([[0, 0, 0], [1, 0, 0], [0, 1, 0]], "xx")


# -- exact points give the exact geometry ----------------------------------------------------
def _circle(c, R, r, phis):
    return c + r * (np.outer(np.cos(phis), R[:, 0]) + np.outer(np.sin(phis), R[:, 1]))


def test_exact_circle_any_orientation():
    rng = np.random.default_rng(2)
    for _ in range(20):
        R, c, r = _rot(rng), rng.normal(size=3) * 20, rng.uniform(0.2, 5)
        if R[2, 2] < 0:
            R = R @ np.diag([1, -1, -1])
        phis = np.sort(rng.uniform(0, 2 * np.pi, rng.integers(3, 12)))
        f = fits.fit("circle", _circle(c, R, r, phis))
        assert np.allclose(f.p, c, atol=1e-9 * max(1, r)) and abs(f.radius - r) < 1e-9
        assert np.allclose(f.R[:, 2], R[:, 2], atol=1e-9) and f.rms < 1e-9


def test_exact_circle_on_a_short_arc():
    R, c = np.eye(3), np.array([1.0, 2.0, 3.0])
    f = fits.fit("circle", _circle(c, R, 2.0, np.linspace(0.1, 0.9, 5)))
    assert np.allclose(f.p, c, atol=1e-8) and abs(f.radius - 2.0) < 1e-8


def test_circle_x_toward_the_oldest_point_with_three():
    c = np.array([5.0, 0, 0])
    f = fits.fit("circle", _circle(c, np.eye(3), 1.0, [2.0, 3.0, 4.5]))
    assert np.allclose(f.R[:, 0], [math.cos(2.0), math.sin(2.0), 0], atol=1e-12)


def test_sides_and_reference_axes():
    P = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0]])
    f = fits.fit("plane", P)
    assert np.allclose(f.R, np.eye(3)) and np.allclose(f.p, [0.5, 0.5, 0])
    down = np.diag([1.0, -1.0, -1.0])               # R: upside down: +z is −z of WORLD
    f = fits.fit("plane", P, Rref=down)
    assert np.allclose(f.R, down)
    f = fits.fit("line", [[0, 0, 0], [0, 0, 1], [0, 0, 3]])
    assert np.allclose(f.R, np.eye(3)) and np.allclose(f.p, [0, 0, 4 / 3])
    f = fits.fit("line", [[0, 0, 3], [0, 0, 1], [0, 0, 0]])   # oldest → newest is −z
    assert np.allclose(f.R[:, 2], [0, 0, -1])
    f = fits.fit("point", [[1, 2, 3], [3, 2, 1]])
    assert np.allclose(f.p, [2, 2, 2]) and np.allclose(f.R, np.eye(3))


def test_frame_groups():
    o, pz, px = np.array([1.0, 2, 3]), np.array([1.0, 2, 5]), np.array([4.0, 2, 3])
    P = [o + [0.01, 0, 0], o - [0.01, 0, 0], pz, pz, px + [0, 0, .1], px - [0, 0, .1]]
    f = fits.fit("frame", P, counts=(2, 2, 2))
    assert np.allclose(f.R, np.eye(3)) and np.allclose(f.p, o)
    g = fits.fit("frame", [o, px, pz + [0, 1, 0]], counts=(1, 1, 1), axes="xy")
    assert np.allclose(g.R[:, 0], [1, 0, 0]) and g.dof == 0


@pytest.mark.parametrize("kind, pts, words", [
    ("line", [[1, 1, 1]], "at least 2"),
    ("line", [[1, 1, 1], [1, 1, 1]], "coincide"),
    ("plane", [[0, 0, 0], [1, 1, 1], [2, 2, 2], [3, 3, 3]], "collinear"),
    ("plane", [[0, 0, 0], [1, 0, 0]], "at least 3"),
    ("circle", [[0, 0, 0], [1, 1, 1], [2, 2, 2]], "collinear"),
    ("circle", [[5, 5, 5]] * 4, "coincide"),
    ("point", np.zeros((0, 3)), "at least 1"),
    ("frame", [[0, 0, 0], [0, 0, 1], [1, 0, 0]], "group sizes"),
])
def test_degenerate_input_is_a_clear_error(kind, pts, words):
    counts = None if words == "group sizes" else (1, 1, len(pts) - 2) if kind == "frame" else None
    with pytest.raises(fits.FitError, match=words):
        fits.fit(kind, pts, counts=counts)


# -- noise: Monte Carlo against the Cramér–Rao bound and the predicted error -----------------
def _mc(kind, truth, sigma, trials, rng, predicted=200, **kw):
    """rms origin and angle errors over ``trials`` fits, and the rms predicted errors over
    the first ``predicted`` of them (the prediction costs 6N fits; its spread is small)."""
    P0, c_true, R_true = truth
    pos, ang, pred_o, pred_a = [], [], [], []
    for i in range(trials):
        f = fits.fit(kind, P0 + rng.normal(0, sigma, P0.shape), predict=i < predicted, **kw)
        pos.append(np.sum((f.p - c_true) ** 2))
        ang.append(_angle(R_true, f.R) ** 2)
        if i < predicted:
            pred_o.append(f.origin_err ** 2)
            pred_a.append(f.axes_err_deg ** 2)
    return tuple(math.sqrt(np.mean(x)) for x in (pos, ang, pred_o, pred_a))


def test_circle_meets_the_cramer_rao_bound():
    rng = np.random.default_rng(11)
    phis = np.arange(8) * np.pi / 4 + 0.2
    c, r, sigma = np.array([20.0, 40.0, 0.5]), 1.0, 0.03
    P0 = _circle(c, np.eye(3), r, phis)
    pos, ang, po, pa = _mc("circle", (P0, c, np.eye(3)), sigma, 1500, rng)
    b_pos, b_ang = T.circle_crb(c, [0, 0, 1], r, phis, sigma)
    assert abs(pos / b_pos - 1) < 0.06 and abs(ang / b_ang - 1) < 0.06, (pos, b_pos, ang, b_ang)
    assert abs(po / pos - 1) < 0.12 and abs(pa / ang - 1) < 0.12, (po, pos, pa, ang)


def test_circle_bound_of_the_points_themselves():
    """circle_crb_of takes the points' angles in the model's own basis (the bench's rim is
    tilted and offset out of the bore) and refuses points that are not on the circle."""
    phis = np.arange(8) * np.pi / 4 + 0.2
    c, r, sigma = np.array([20.0, 40.0, 0.5]), 1.0, 0.03
    R = _rot(np.random.default_rng(8))
    P0 = _circle(c, R, r, phis)
    assert np.allclose(T.circle_crb_of(P0, c, R[:, 2], sigma),
                       T.circle_crb(c, R[:, 2], r, np.arctan2((P0 - c) @ T._basis(R[:, 2])[1],
                                                              (P0 - c) @ T._basis(R[:, 2])[0]),
                                    sigma))
    assert np.allclose(T.circle_crb_of(_circle(c, np.eye(3), r, phis), c, [0, 0, 1], sigma),
                       T.circle_crb(c, [0, 0, 1], r, phis, sigma))
    bad = P0.copy()
    bad[0] += 0.01 * R[:, 2]
    with pytest.raises(ValueError, match="plane"):
        T.circle_crb_of(bad, c, R[:, 2], sigma)
    bad = P0.copy()
    bad[0] = c + 1.1 * (P0[0] - c)
    with pytest.raises(ValueError, match="one circle"):
        T.circle_crb_of(bad, c, R[:, 2], sigma)


def test_circle_centre_is_unbiased_where_kasa_is_not():
    # points on a 90° arc: Kåsa's fit pulls the centre toward the arc; this fit does not
    rng = np.random.default_rng(3)
    phis = np.linspace(0, np.pi / 2, 8)
    c, sigma = np.zeros(3), 0.05
    P0 = _circle(c, np.eye(3), 1.0, phis)
    ours, kasa = [], []
    for _ in range(3000):
        P = P0 + rng.normal(0, sigma, P0.shape)
        ours.append(fits.fit("circle", P, predict=False).p)
        x, y = P[:, 0], P[:, 1]
        A = np.column_stack([x, y, np.ones_like(x)])
        sol, *_ = np.linalg.lstsq(A, x * x + y * y, rcond=None)
        kasa.append([sol[0] / 2, sol[1] / 2, 0])
    ours, kasa = np.mean(ours, axis=0), np.mean(kasa, axis=0)
    arc_dir = np.array([1, 1, 0]) / math.sqrt(2)
    se = sigma / math.sqrt(3000) * 3
    assert abs(ours @ arc_dir) < 4 * se, ours
    assert kasa @ arc_dir > 10 * se, kasa


def test_plane_meets_the_cramer_rao_bound():
    rng = np.random.default_rng(12)
    R = _rot(np.random.default_rng(4))
    if R[2, 2] < 0:
        R = R @ np.diag([1, -1, -1])
    st = rng.uniform(-2, 2, (6, 2))
    c = np.array([10.0, 5.0, 1.0])
    P0 = c + np.outer(st[:, 0], R[:, 0]) + np.outer(st[:, 1], R[:, 1])
    sigma = 0.03
    F = fits.fit("plane", P0)
    pos, ang, po, pa = _mc("plane", (P0, P0.mean(axis=0), F.R), sigma, 1500, rng)
    b_pos, b_ang = T.plane_crb(P0, sigma)
    assert abs(pos / b_pos - 1) < 0.06 and abs(ang / b_ang - 1) < 0.06, (pos, b_pos, ang, b_ang)
    assert abs(po / pos - 1) < 0.15 and abs(pa / ang - 1) < 0.15, (po, pos, pa, ang)


def test_frame_meets_the_cramer_rao_bound():
    rng = np.random.default_rng(13)
    o, pz, px = np.zeros(3), np.array([0, 0, 2.0]), np.array([2.0, 0, 0])
    counts = (3, 3, 3)
    P0 = np.array([o] * 3 + [pz] * 3 + [px] * 3)
    sigma = 0.03
    pos, ang, po, pa = _mc("frame", (P0, o, np.eye(3)), sigma, 1500, rng, counts=counts)
    b_pos, b_ang = T.frame_crb(o, pz, px, counts, sigma)
    assert abs(pos / b_pos - 1) < 0.06 and abs(ang / b_ang - 1) < 0.06, (pos, b_pos, ang, b_ang)
    assert abs(po / pos - 1) < 0.12 and abs(pa / ang - 1) < 0.12, (po, pos, pa, ang)


def test_line_predicted_error_matches_monte_carlo():
    rng = np.random.default_rng(14)
    P0 = np.column_stack([np.zeros(6), np.zeros(6), np.linspace(0, 5, 6)])
    sigma = 0.02
    pos, ang, po, pa = _mc("line", (P0, P0.mean(axis=0), np.eye(3)), sigma, 1500, rng)
    # theory: centroid error 3σ²/N; direction tilt variance 2σ²/Σ(zᵢ − z̄)²
    zz = np.sum((P0[:, 2] - P0[:, 2].mean()) ** 2)
    assert abs(pos / (sigma * math.sqrt(3 / 6)) - 1) < 0.06
    assert abs(ang / math.degrees(sigma * math.sqrt(2 / zz)) - 1) < 0.06
    assert abs(po / pos - 1) < 0.12 and abs(pa / ang - 1) < 0.12


def test_noise_estimate_from_the_residuals():
    rng = np.random.default_rng(15)
    P0 = _circle(np.zeros(3), np.eye(3), 1.0, np.arange(8) * np.pi / 4)
    s = [fits.fit("circle", P0 + rng.normal(0, 0.01, P0.shape)).sigma ** 2 for _ in range(300)]
    assert abs(math.sqrt(np.mean(s)) / 0.01 - 1) < 0.06


# -- the 4-point TCP method ------------------------------------------------------------------
def _tcp_poses(tip, point, tilts, rng, sigma=0.0):
    poses = []
    for k, tilt in enumerate(tilts):
        a = 2 * np.pi * k / len(tilts)
        d = np.array([math.sin(tilt) * math.cos(a), math.sin(tilt) * math.sin(a), -math.cos(tilt)])
        # a rotation taking ARM's +z to d, then a turn about d
        z = np.array([0, 0, 1.0])
        v = np.cross(z, d)
        s, c = np.linalg.norm(v), z @ d
        K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
        R = np.eye(3) + K + K @ K * ((1 - c) / (s * s)) if s > 1e-12 else np.diag([1, -1, -1.0])
        T4 = np.eye(4)
        T4[:3, :3] = R
        T4[:3, 3] = point + rng.normal(0, sigma, 3) - R @ tip
        poses.append(T4)
    return poses


def test_tcp_exact():
    rng = np.random.default_rng(1)
    tip, point = np.array([0.01, -0.02, 0.15]), np.array([0.5, 0.2, 0.1])
    r = fits.calibrate_tcp(_tcp_poses(tip, point, [0.6] * 4, rng), direction=tip)
    assert np.allclose(r.tip, tip, atol=1e-12) and np.allclose(r.point, point, atol=1e-12)
    assert r.residuals.max() < 1e-12 and r.loo_rms < 1e-11


def test_tcp_noisy_against_theory():
    rng = np.random.default_rng(2)
    tip, point, sigma = np.array([0.0, 0.0, 0.15]), np.array([0.5, 0.2, 0.1]), 0.0005
    errs, loos = [], []
    for _ in range(1500):
        poses = _tcp_poses(tip, point, [0.6] * 6, rng, sigma)
        r = fits.calibrate_tcp(poses, direction=tip)
        errs.append(np.sum((r.tip - tip) ** 2))
        loos.append(r.loo_rms)
    theory = T.tcp_theory([P[:3, :3] for P in poses], sigma)
    assert abs(math.sqrt(np.mean(errs)) / theory - 1) < 0.06


def test_tcp_too_little_spread_and_too_few():
    rng = np.random.default_rng(1)
    tip, point = np.array([0.0, 0.0, 0.15]), np.zeros(3)
    with pytest.raises(fits.FitError, match="at least 4"):
        fits.calibrate_tcp(_tcp_poses(tip, point, [0.6] * 3, rng))
    with pytest.raises(fits.FitError, match="apart"):
        fits.calibrate_tcp(_tcp_poses(tip, point, [0.1] * 4, rng), direction=tip)
