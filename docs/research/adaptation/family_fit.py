"""Can a physically parametrised prior adapt within 60 s? Fits of the response-spectrum
family  S(w) = Hs² · JONSWAP(w; Tp, γ = 3.3) · (SDOF(w; Tn1, ζ1) + b·SDOF(w; Tn2, ζ2))
by Whittle's likelihood (expected periodogram of a Hann-windowed record, band
0.25–2.5 rad/s, white noise known), scored by the exact error of the Wiener predictor
built from the fitted spectrum on the true rough sea (ratio to its limit, 0.5 / 1.0 s).

  known    the ship part is the simulator's own; only Tp and Hs are fitted, on 60 s of
           the rough sea (the best any such prior can do)
  learnt   the ship part (Tn1, ζ1, Tn2, ζ2, b) and Tp, Hs are fitted on PRE seconds of the
           moderate sea, then Tp and Hs alone on the next 60 s of the rough sea

    swellcast simulate --sea moderate --duration 2400 --seed 1 --output pre.csv
    swellcast simulate --sea rough --duration 2400 --seed 2 --output post.csv
    python3 family_fit.py pre.csv post.csv roll known 30
    python3 family_fit.py pre.csv post.csv roll learnt 6 250
"""
import csv
import sys

import numpy as np
from scipy.optimize import minimize

import spectra as S

SHIP = {  # the presets' own (spectra.py): pitch, and roll = 0.15² pitch + roll latent
    "pitch": ((5.5, 0.3, 5.5, 0.3, 0.0), 0.5**2),
    "roll": ((9.0, 0.12, 5.5, 0.3, 0.15**2 * 0.5**2 / 2.0**2), 2.0**2),
}


def family(ship, tp, hs, gain2=1.0):
    tn1, z1, tn2, z2, b = ship
    one = S.response_spectrum(1.0, tp, tn1, z1, 1.0)
    two = S.response_spectrum(1.0, tp, tn2, z2, 1.0) if b > 0 else 0.0
    return gain2 * hs * hs * (one + b * two)


class Record:
    """Periodogram of a Hann-windowed record and the expected periodogram of a model."""

    def __init__(self, y):
        n = len(y)
        win = np.hanning(n)
        spec = np.fft.rfft((y - y.mean()) * win)
        fr = 2 * np.pi * np.fft.rfftfreq(n, S.DT)
        band = (fr > 0.25) & (fr < 2.5)
        self.i = (np.abs(spec) ** 2 / np.sum(win**2) * S.DT / np.pi)[band]
        lag = np.arange(n) * S.DT
        self.cos_lag = np.cos(np.outer(lag, S.W))
        self.cos_freq = np.cos(np.outer(fr[band], lag))
        self.taper = np.correlate(win, win, "full")[n - 1 :] / np.sum(win**2)

    def expected(self, spectrum):
        r = self.cos_lag @ (S.QUAD * spectrum)
        r[0] += S.NOISE
        a = r * self.taper
        a[1:] *= 2
        return (self.cos_freq @ a) * S.DT / np.pi

    def whittle(self, spectrum):
        p = self.expected(spectrum)
        if not (np.all(np.isfinite(p)) and np.all(p > 0)):
            return 1e12
        return float(np.sum(np.log(p) + self.i / p))


def fit_sea(rec, ship, gain2, hs_guess):
    """Tp by a coarse grid, then (ln Tp, ln Hs) by Nelder–Mead."""
    f = lambda u: rec.whittle(family(ship, np.exp(u[0]), np.exp(u[1]), gain2))
    tp0 = min(np.arange(6.0, 16.01, 0.5), key=lambda tp: f([np.log(tp), np.log(hs_guess)]))
    u = minimize(f, [np.log(tp0), np.log(hs_guess)], method="Nelder-Mead").x
    return np.exp(u[0]), np.exp(u[1])


def sig(u):
    return 1 / (1 + np.exp(-np.clip(u, -50, 50)))


def fit_ship(rec, sd):
    """(ln Tn1, logit ζ1, ln Tn2, logit ζ2, ln b, ln Tp, ln Hs) from a small grid of starts."""
    unpack = lambda v: ((np.exp(v[0]), sig(v[1]), np.exp(v[2]), sig(v[3]), np.exp(v[4])), np.exp(v[5]), np.exp(v[6]))
    f = lambda v: rec.whittle(family(*unpack(v)))
    starts = [
        np.array([np.log(tn), np.log(0.1 / 0.9), np.log(5.0), np.log(0.3 / 0.7), np.log(0.05), np.log(tp), np.log(sd / 3)])
        for tn in (6.0, 9.0, 12.0)
        for tp in (6.0, 8.0, 10.0)
    ]
    v0 = min(starts, key=f)
    v = minimize(f, v0, method="Nelder-Mead", options={"maxiter": 6000, "maxfev": 6000, "xatol": 1e-5, "fatol": 1e-5}).x
    return unpack(v)


def column(path, channel):
    with open(path) as fh:
        return np.array([float(r[channel]) for r in csv.DictReader(fh)])


if __name__ == "__main__":
    pre_path, post_path, channel, mode, windows = sys.argv[1:6]
    pre_s = float(sys.argv[6]) if len(sys.argv) > 6 else 250.0
    pre, post = column(pre_path, channel), column(post_path, channel)
    truth = S.correlation((S.roll if channel == "roll" else S.pitch)(5.0, 11.0))
    limit = {h: S.limit(truth, h) for h in (10, 20)}
    n_post, n_pre = 1200, int(pre_s / S.DT)
    ratios = []
    for k in range(int(windows)):
        seg = post[k * 1600 : k * 1600 + n_post]
        if mode == "known":
            ship, gain2 = SHIP[channel]
            tp, hs = fit_sea(Record(seg), ship, gain2, 5.0 * np.sqrt(seg.var() / truth[0]))
            label = ""
        else:
            old = pre[k * 6000 : k * 6000 + n_pre]
            ship, tp_old, hs_old = fit_ship(Record(old), np.sqrt(old.var()))
            gain2 = 1.0
            tp, hs = fit_sea(Record(seg), ship, gain2, hs_old * np.sqrt(seg.var() / old.var()))
            label = f"ship Tn {ship[0]:.2f}/{ship[2]:.2f} s, ζ {ship[1]:.3f}/{ship[3]:.3f}, Tp before {tp_old:.2f} s; "
        fitted = S.correlation(family(ship, tp, hs, gain2))
        r = [np.sqrt(S.mse(S.weights(fitted, h), truth, h) / limit[h]) for h in (10, 20)]
        ratios.append(r)
        print(f"{k}: {label}Tp after {tp:.2f} s, Hs {hs:.2f} m: ratio {r[0]:.3f} / {r[1]:.3f}", flush=True)
    o = np.array(ratios)
    print(
        f"{channel} {mode}: {len(o)} windows, median {np.median(o[:, 0]):.3f} / {np.median(o[:, 1]):.3f}, "
        f"rms {np.sqrt((o[:, 0] ** 2).mean()):.3f} / {np.sqrt((o[:, 1] ** 2).mean()):.3f}, "
        f"1 s ratio > 1.2 in {int((o[:, 1] > 1.2).sum())}"
    )
