"""Theory for the fits, independent of pointing.lang.fits: Cramér–Rao bounds, numerically.

For measurements m(θ) + noise (isotropic Gaussian, σ per coordinate) the Fisher information
is JᵀJ/σ² with J = ∂m/∂θ, and the bound on the covariance of any unbiased estimate of a
quantity g(θ) is σ²·G (JᵀJ)⁻¹ Gᵀ with G = ∂g/∂θ.  The models here describe how the points
arise from the true geometry, with every unknown in θ (the positions of the points along a
rim or over a plane are unknown too: nuisance parameters).  The quantity is the frame:
(origin, small rotation vector in the true frame's axes).  Bounds are returned as the rms
origin error (sqrt of the trace of its block) and the rms axis angle (degrees).
"""
from __future__ import annotations

import math

import numpy as np


def _unit(v):
    return v / np.linalg.norm(v)


def _basis(n):
    """Two unit vectors ⊥ n, smooth near n (for parametrizing a tilt of n)."""
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = _unit(a - (a @ n) * n)
    return e1, np.cross(n, e1)


def _frame_z_xref(n, xref):
    """+z = n; x = xref projected on the plane ⊥ n (the fits' rule for R: = WORLD's axes)."""
    x = _unit(xref - (xref @ n) * n)
    return np.column_stack([x, np.cross(n, x), n])


def _rotvec_small(R):
    return 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])


def _jac(f, x, h=1e-6):
    f0 = np.asarray(f(x))
    J = np.empty((f0.size, x.size))
    for i in range(x.size):
        a, b = x.copy(), x.copy()
        a[i] += h
        b[i] -= h
        J[:, i] = (np.asarray(f(a)) - np.asarray(f(b))) / (2 * h)
    return J


def bound(measure, quantity, theta, sigma):
    """(rms origin error, rms angle in degrees) of the CRB."""
    J = _jac(measure, theta)
    G = _jac(quantity, theta)
    C = sigma ** 2 * G @ np.linalg.pinv(J.T @ J) @ G.T
    return math.sqrt(np.trace(C[:3, :3])), math.degrees(math.sqrt(max(np.trace(C[3:, 3:]), 0)))


def circle_crb(centre, normal, radius, phis, sigma, xref=(1.0, 0.0, 0.0)):
    """Points c + r(cos φᵢ u + sin φᵢ v) on a circle; θ = (c, tilt a b, r, φ₁…φ_N)."""
    c0, n0, xref = np.asarray(centre, float), _unit(np.asarray(normal, float)), np.asarray(xref, float)
    e1, e2 = _basis(n0)
    F0 = _frame_z_xref(n0, xref)

    def geom(th):
        n = _unit(n0 + th[3] * e1 + th[4] * e2)
        u = _unit(e1 - (e1 @ n) * n)
        return th[:3], n, u, np.cross(n, u), th[5], th[6:]

    def measure(th):
        c, n, u, v, r, ph = geom(th)
        return (c + r * (np.outer(np.cos(ph), u) + np.outer(np.sin(ph), v))).ravel()

    def quantity(th):
        c, n, *_ = geom(th)
        return np.concatenate([c, _rotvec_small(F0.T @ _frame_z_xref(n, xref))])

    theta = np.concatenate([c0, [0.0, 0.0, radius], np.asarray(phis, float)])
    return bound(measure, quantity, theta, sigma)


def circle_crb_of(points, centre, normal, sigma, xref=(1.0, 0.0, 0.0)):
    """:func:`circle_crb` for the true points themselves: the radius and each point's angle
    taken in the basis the model uses, and the model checked to give back the points (so the
    bound is for the very points the trials touch)."""
    Q = np.asarray(points, float)
    c0, n0 = np.asarray(centre, float), _unit(np.asarray(normal, float))
    e1, e2 = _basis(n0)
    d = Q - c0
    if np.max(np.abs(d @ n0)) > 1e-9 * max(1.0, float(np.max(np.abs(Q)))):
        raise ValueError("the points are not in the circle's plane")
    radii = np.linalg.norm(d, axis=1)
    r = float(radii.mean())
    if np.max(np.abs(radii - r)) > 1e-9 * max(1.0, r):
        raise ValueError("the points are not on one circle round the centre")
    phis = np.arctan2(d @ e2, d @ e1)
    model = c0 + r * (np.outer(np.cos(phis), e1) + np.outer(np.sin(phis), e2))
    if np.max(np.abs(model - Q)) > 1e-9 * max(1.0, float(np.max(np.abs(Q)))):
        raise ValueError("the circle model does not give back the points")
    return circle_crb(c0, n0, r, phis, sigma, xref)


def plane_crb(points, sigma, xref=(1.0, 0.0, 0.0)):
    """True points qᵢ on a plane; θ = (tilt a b, offset d, (sᵢ, tᵢ) in the plane).  The
    quantity: the centroid of the true points and the frame of the normal."""
    Q = np.asarray(points, float)
    c0 = Q.mean(axis=0)
    _, _, Vt = np.linalg.svd(Q - c0)
    n0 = Vt[2] if Vt[2][2] >= 0 else -Vt[2]
    e1, e2 = _basis(n0)
    xref = np.asarray(xref, float)
    F0 = _frame_z_xref(n0, xref)
    st = np.column_stack([(Q - c0) @ e1, (Q - c0) @ e2])

    def geom(th):
        n = _unit(n0 + th[0] * e1 + th[1] * e2)
        u = _unit(e1 - (e1 @ n) * n)
        v = np.cross(n, u)
        s, t = th[3::2], th[4::2]
        return n, c0 + th[2] * n + np.outer(s, u) + np.outer(t, v)

    def measure(th):
        return geom(th)[1].ravel()

    def quantity(th):
        n, q = geom(th)
        return np.concatenate([q.mean(axis=0), _rotvec_small(F0.T @ _frame_z_xref(n, xref))])

    theta = np.concatenate([[0.0, 0.0, 0.0], st.ravel()])
    return bound(measure, quantity, theta, sigma)


def _construct_zx(o, pz, px):
    z = _unit(pz - o)
    x = _unit((px - o) - ((px - o) @ z) * z)
    return np.column_stack([x, np.cross(z, x), z])


def frame_crb(origin, zpoint, xzpoint, counts, sigma):
    """Three true points, each touched counts[k] times; θ = the three points (9)."""
    pts = [np.asarray(p, float) for p in (origin, zpoint, xzpoint)]
    F0 = _construct_zx(*pts)

    def measure(th):
        P = th.reshape(3, 3)
        return np.concatenate([np.tile(P[k], counts[k]) for k in range(3)])

    def quantity(th):
        P = th.reshape(3, 3)
        return np.concatenate([P[0], _rotvec_small(F0.T @ _construct_zx(*P))])

    return bound(measure, quantity, np.concatenate(pts), sigma)


def tcp_theory(rotations, sigma):
    """The rms tip error of the least-squares 4-point TCP solution when each touch misses the
    point by isotropic noise σ: sqrt(σ²·trace of the tip block of (AᵀA)⁻¹), A = [R_k  −I]."""
    A = np.vstack([np.hstack([np.asarray(R, float), -np.eye(3)]) for R in rotations])
    C = np.linalg.inv(A.T @ A)
    return sigma * math.sqrt(np.trace(C[:3, :3]))
