"""Is a low-order state-space model near the limit? A continuous-time AR(2K) signal
(K damped resonators in cascade) plus white noise, discretised exactly, fitted by
maximum likelihood (steady-state Kalman innovations) on 10 minutes of a simulated sea,
then scored out of sample against the noise-free truth as a ratio to the Wiener limit.

    swellcast simulate --sea rough --duration 1800 --seed 1 \
        --output m.csv --truth tr.csv --limits lim.json --horizon 0.5,1.0
    python3 state_space.py m.csv tr.csv lim.json roll 2
"""
import csv
import json
import sys

import numpy as np
from scipy.linalg import expm, solve_discrete_are
from scipy.optimize import minimize
from scipy.signal import lfilter, ss2tf

DT = 0.05


def model(theta, k):
    """θ = (ln ω, logit ζ) per resonator, ln σ_drive, ln σ_noise → A, Q, C, R."""
    poles = []
    for j in range(k):
        w, z = np.exp(theta[2 * j]), 1 / (1 + np.exp(-theta[2 * j + 1]))
        im = w * np.sqrt(max(1 - z * z, 1e-12))
        poles += [complex(-z * w, im), complex(-z * w, -im)]
    a = np.real(np.poly(poles))
    p = 2 * k
    f = np.zeros((p, p))
    f[:-1, 1:] = np.eye(p - 1)
    f[-1, :] = -a[::-1][:p]
    g = np.zeros((p, 1))
    g[-1, 0] = np.exp(theta[2 * k])
    m = np.zeros((2 * p, 2 * p))  # Van Loan: A and Q of the exact discretisation
    m[:p, :p], m[:p, p:], m[p:, p:] = -f, g @ g.T, f.T
    e = expm(m * DT)
    a_d = e[p:, p:].T
    q = a_d @ e[:p, p:]
    c = np.zeros((1, p))
    c[0, 0] = 1
    return a_d, (q + q.T) / 2, c, np.exp(theta[2 * k + 1]) ** 2


def kalman(theta, k):
    a, q, c, r = model(theta, k)
    p = solve_discrete_are(a.T, c.T, q, np.array([[r]]))
    s = float((c @ p @ c.T)[0, 0]) + r
    gain = p @ c.T / s
    return a, c, gain, s


def innovations(theta, k, y):
    a, c, gain, s = kalman(theta, k)
    b, den = ss2tf(a - a @ gain @ c, a @ gain, c, np.zeros((1, 1)))
    return y - lfilter(b[0], den, y), s


def predict(theta, k, y, h):
    """C A^h x̂_{t|t} for every t."""
    a, c, gain, _ = kalman(theta, k)
    ah = np.linalg.matrix_power(a, h)
    b, den = ss2tf(a - a @ gain @ c, a @ gain, c @ ah, np.zeros((1, 1)))
    e, _ = innovations(theta, k, y)
    return lfilter(b[0], den, y) + float((c @ ah @ gain)[0, 0]) * e


def nll(theta, k, y):
    try:
        e, s = innovations(theta, k, y)
    except (ValueError, np.linalg.LinAlgError):
        return 1e12
    e = e[100:]
    return len(e) * np.log(s) + np.sum(e * e) / s


def load(meas, truth, channel):
    with open(meas) as f:
        rows = list(csv.DictReader(f))
    z = np.array([float(r[channel]) for r in rows])
    with open(truth) as f:
        x = np.array([float(r["angle"]) for r in csv.DictReader(f) if r["channel"] == channel])
    return z, x


if __name__ == "__main__":
    meas, truth, lim_path, channel, k = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5])
    z, x = load(meas, truth, channel)
    mean = z.mean()
    z, x = z - mean, x - mean
    lim = {
        round(l["limit"]["horizon_s"], 3): l["limit"]["angle_rms"]
        for l in json.load(open(lim_path))["limits"]
        if l["channel"] == channel
    }
    theta0 = []
    for period in (11.0, 9.0, 6.0, 4.0)[:k]:
        theta0 += [np.log(2 * np.pi / period), np.log(0.1 / 0.9)]
    theta0 += [np.log(z.std()), np.log(0.003)]
    fit_n = 12000  # 10 min
    res = minimize(lambda th: nll(th, k, z[:fit_n]), theta0, method="Nelder-Mead", options={"maxiter": 4000})
    th = res.x
    periods = 2 * np.pi / np.exp(th[0 : 2 * k : 2])
    zetas = 1 / (1 + np.exp(-th[1 : 2 * k : 2]))
    print(f"CAR({2 * k}) fit: periods {np.round(periods, 2)} s, damping {np.round(zetas, 3)}, noise sd {np.exp(th[-1]):.4f}")
    a, b = fit_n, min(len(z), fit_n + 24000)
    for hs in (0.5, 1.0):
        h = int(round(hs / DT))
        p = predict(th, k, z[a:b], h)
        err = p[600:-h] - x[a + 600 + h : b]
        print(f"{channel} {hs} s: ratio to the limit {np.sqrt(np.mean(err**2)) / lim[hs]:.3f} (out of sample, {(b - a - 600) * DT:.0f} s)")
