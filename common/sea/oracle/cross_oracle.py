"""numpy oracle for the joint (cross-)covariance estimator of `[[cross]] kind = "recorded"`.

Writes tests/fixtures/cross_oracle_series.csv (a 3-channel series, t,x,y,z at dt = 0.05)
and tests/fixtures/cross_oracle_gamma.csv: taper,lag,a,b,gamma with
gamma = w(s) (1/N) sum_t (y_a[t+s] - mean_a)(y_b[t] - mean_b), s = 0..6, for the
plain biased estimate (w = 1) and Parzen's window on u = s/(L+1), L = 6.
Run from common/sea: python3 oracle/cross_oracle.py
"""
import numpy as np

rng = np.random.default_rng(3)
n, L, dt = 80, 6, 0.05
e = rng.standard_normal((n + 2, 3))
y = np.empty((n, 3))
y[:, 0] = e[2:, 0] + 0.5 * e[1:-1, 0]
y[:, 1] = 0.7 * y[:, 0] + e[2:, 1]
y[:, 2] = np.roll(y[:, 1], 2) + 0.3 * e[2:, 2] + 5.0
y = np.round(y, 6)  # what the CSV holds exactly

with open("tests/fixtures/cross_oracle_series.csv", "w") as f:
    f.write("t,x,y,z\n")
    for k in range(n):
        f.write(f"{k * dt:.2f},{y[k, 0]:.6f},{y[k, 1]:.6f},{y[k, 2]:.6f}\n")


def parzen(s):
    u = s / (L + 1)
    return 1 - 6 * u**2 + 6 * u**3 if u <= 0.5 else 2 * (1 - u) ** 3


d = y - y.mean(axis=0)
with open("tests/fixtures/cross_oracle_gamma.csv", "w") as f:
    f.write("taper,lag,a,b,gamma\n")
    for taper, w in (("none", lambda s: 1.0), ("parzen", parzen)):
        for s in range(L + 1):
            g = d[s:].T @ d[: n - s] / n * w(s)  # g[a, b] = sum_t d_a[t+s] d_b[t] / n
            for a in range(3):
                for b in range(3):
                    f.write(f"{taper},{s},{a},{b},{float(g[a, b])!r}\n")
