"""The sensor map and eq. 18 written directly in NumPy from docs/model.md: an independent
reference for the module's values, and the baseline of its speed (bench_python.py)."""

import numpy as np


def sensor_map(p1, p2, alpha, h=1.0, tan_half_fov=1.0):
    """y = c(z) (docs/model.md, "Sensor map"), shape + (3,), with a mask of V."""
    q1, q2 = p1 / h, p2 / h
    ca, sa = np.cos(alpha), np.sin(alpha)
    a = -q1 * ca - q2 * sa
    b = q1 * sa - q2 * ca
    s = np.array([-1.0, 0.0, 1.0])
    X = a[..., None] + s * ca[..., None]
    D = b[..., None] - s * sa[..., None]
    with np.errstate(divide="ignore", invalid="ignore"):
        y = X / (D * tan_half_fov)
    inside = (D > 0).all(-1) & (-1 < y[..., 0]) & (y[..., 0] < y[..., 1]) & \
        (y[..., 1] < y[..., 2]) & (y[..., 2] < 1)
    return y, inside


def phi_eq18(p1, p2, alpha, goal, eps, w_alpha=1.0, h=1.0, tan_half_fov=1.0):
    """phi = sigma(gamma / sigma(beta / eps)) (eq. 18), 1 outside V."""
    y, inside = sensor_map(p1, p2, alpha, h, tan_half_fov)
    beta = (1 + y[..., 0]) * (y[..., 1] - y[..., 0]) * (y[..., 2] - y[..., 1]) * (1 - y[..., 2])
    gamma = 0.5 * ((p1 - goal[0]) ** 2 + (p2 - goal[1]) ** 2 + w_alpha * (alpha - goal[2]) ** 2)

    def sigma(x):
        return x / (1 + x)

    with np.errstate(divide="ignore", invalid="ignore"):
        phi = sigma(gamma / sigma(beta / eps))
    return np.where(inside, phi, 1.0)
