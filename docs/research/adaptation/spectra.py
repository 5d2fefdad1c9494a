"""Pitch and roll correlations of the shipped presets, in numpy, and the finite-past
Wiener predictor of the angle from noisy samples.

Mirrors common/sea/src/correlation/spectrum.rs (JONSWAP wave elevation through a
single-degree-of-freedom response, quadrature uniform in ln w) and the presets' mixing
(roll = 0.15 x pitch latent + roll latent). `python3 spectra.py LIMITS.json` checks the
limits against `swellcast simulate --sea rough --limits LIMITS.json --horizon 0.5,1.0`.
"""
import json
import sys

import numpy as np
from scipy.linalg import solve_toeplitz, toeplitz

DT = 0.05
NOISE = 0.003**2 + 0.001**2 / 12  # noise_sd² + quantum²/12 of the presets' pitch and roll
PAST = 2400  # samples of past the predictors use (120 s: within 0.6 % of the full limit)

W = np.exp(np.linspace(np.log(0.05), np.log(40.0), 6001))
_simpson = np.ones(W.size)
_simpson[1:-1:2], _simpson[2:-1:2] = 4.0, 2.0
QUAD = _simpson * np.log(W[1] / W[0]) / 3.0 * W  # dω = ω d(ln ω)
_COS = np.cos(np.outer(np.arange(PAST + 40) * DT, W))


def response_spectrum(hs, tp, natural_period, damping, gain, gamma=3.3, w=W):
    """One-sided response spectrum (deg² s) at w (rad/s)."""
    wp, wn = 2 * np.pi / tp, 2 * np.pi / natural_period
    x4 = (wp / w) ** 4
    pm = 5.0 / 16.0 * hs * hs * x4 / w * np.exp(-1.25 * x4)
    sigma = np.where(w <= wp, 0.07, 0.09)
    d = (w - wp) / (sigma * wp)
    s = (1.0 - 0.287 * np.log(gamma)) * pm * gamma ** np.exp(-0.5 * d * d)
    r = w / wn
    return s * gain * gain / ((1 - r * r) ** 2 + (2 * damping * r) ** 2)


def pitch(hs, tp):
    return response_spectrum(hs, tp, 5.5, 0.3, 0.5)


def roll(hs, tp):
    return 0.15**2 * pitch(hs, tp) + response_spectrum(hs, tp, 9.0, 0.12, 2.0)


def correlation(spectrum):
    """R(k dt), k = 0 .. PAST + 39."""
    return _COS @ (QUAD * spectrum)


def weights(r, h, noise=NOISE):
    """Predictor of x(t + h dt) from y_t .. y_{t-PAST+1} (Γ a = c)."""
    col = r[:PAST].copy()
    col[0] += noise
    return solve_toeplitz(col, r[h : h + PAST])


def mse(a, r, h, noise=NOISE):
    """Mean-square error of predictor a on the sea with correlation r."""
    g = toeplitz(r[:PAST])
    g[np.diag_indices(PAST)] += noise
    c = r[h : h + PAST]
    return r[0] - 2 * a @ c + a @ g @ a


def limit(r, h):
    return mse(weights(r, h), r, h)


if __name__ == "__main__":
    lim = json.load(open(sys.argv[1]))
    for ch, f in (("pitch", pitch), ("roll", roll)):
        r = correlation(f(5.0, 11.0))
        for h in (10, 20):
            rust = [
                l["limit"]["angle_rms"]
                for l in lim["limits"]
                if l["channel"] == ch and abs(l["limit"]["horizon_s"] - h * DT) < 1e-9
            ][0]
            ours = np.sqrt(limit(r, h))
            print(f"{ch} {h * DT:.1f} s: numpy {ours:.5f}  swellcast {rust:.5f}  ratio {ours / rust:.4f}")
