#!/usr/bin/env python3
"""Oracle for swellcast-sea's prediction_limit: the Wiener MSE by a dense numpy solve.

Channel: R(t) = s2 exp(-a t^2) cos(b t), s2 = 4, a = 0.05, b = 2 pi / 6, dt = 0.05,
white noise sd 0.01. For horizon h and past n: Gamma = toeplitz(R(s dt)) + noise^2 I,
c_m(s) = R^(m)(h + s dt), MSE_m = Var_m - c_m^T Gamma^{-1} c_m. Derivatives by sympy-free
closed forms (Hermite-like polynomials, see correlation/mod.rs) cross-checked here with
numerical differentiation. Writes common/sea/tests/fixtures/limits_oracle.csv.
"""
import numpy as np
from scipy.linalg import toeplitz, cho_factor, cho_solve
import os

s2, a, b, dt, noise = 4.0, 0.05, 2 * np.pi / 6.0, 0.05, 0.01

def R(t, k):
    f = s2 * np.exp(-a * t * t + 1j * b * t)
    u = -2 * a * t + 1j * b
    p = [1, u, u * u - 2 * a, u ** 3 - 6 * a * u, u ** 4 - 12 * a * u * u + 12 * a * a][k]
    return np.real(p * f)

# cross-check the derivative formulas numerically
for k in range(4):
    t, e = 0.7, 1e-5
    fd = (R(t + e, k) - R(t - e, k)) / (2 * e)
    assert abs(fd - R(t, k + 1)) < 1e-5 * (1 + abs(R(t, k + 1))), k

rows = []
for h, n in [(0.0, 200), (0.25, 400), (0.5, 400), (1.0, 400)]:
    lags = np.arange(n) * dt
    G = toeplitz(R(lags, 0))
    G[np.diag_indices(n)] += noise ** 2
    cf = cho_factor(G)
    out = [h, n]
    for m, var in [(0, R(0.0, 0)), (1, -R(0.0, 2)), (2, R(0.0, 4))]:
        c = R(h + lags, m)
        x = cho_solve(cf, c)
        out.append(np.sqrt(max(var - c @ x, 0.0)))
    rows.append(out)

path = os.path.join(os.path.dirname(__file__), "..", "tests", "fixtures", "limits_oracle.csv")
with open(path, "w") as f:
    f.write("horizon,past,angle_rms,rate_rms,accel_rms\n")
    for r in rows:
        f.write(",".join(repr(float(v)) for v in (r[0], r[2], r[3], r[4])).replace(repr(float(r[0])) + ",", repr(float(r[0])) + f",{r[1]},", 1) + "\n")
print(open(path).read())
