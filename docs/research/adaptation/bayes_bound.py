"""How well can *any* predictor do 60 s after a change of sea state?

A Bayes benchmark. The new sea is drawn from a family whose form the predictor knows
exactly (the simulator's own: Hs² · JONSWAP(Tp, γ = 3.3) through a single-degree-of-
freedom response of natural period Tn and damping ζ, as in spectra.py), with the
parameters unknown on a grid (log-uniform prior). Given the 60 s of noisy samples since
the change, the posterior over the grid is computed with the *exact* Gaussian likelihood
(Durbin–Levinson innovations, vectorised over the grid), and the prediction is the
posterior mixture of the grid points' Wiener predictors over the same 60 s of past. Under
the prior this is the conditional mean, the best any predictor can do; on the true sea
(the rough preset, which lies on the grid) it is optimistic: the family is exactly right,
the mean is known to be zero and the sensor noise variance is known.

Scored in Monte Carlo on windows of exact Gaussian draws of the rough sea (circulant
embedding), the prediction made at the end of each window, against the true angle 0.5 s
and 1.0 s later; pooled RMS error over the windows divided by the sea's limit (120 s of
past, within 0.6 % of the full limit, spectra.py). Variants:

  oracle    the true sea's Wiener predictor over the same 60 s of past
  known     ship part known (Tn, ζ the preset's), Tp and Hs unknown
  unknown   Tn, ζ, Tp, Hs unknown (prior: the grid below)
  learnt    as unknown, but the prior over (Tn, ζ) is the posterior from 250 s of the
            moderate sea just before the change (Whittle likelihood, Hann taper, exact
            expected periodogram; its Tp and Hs unknown)
  unknown N Hz   as unknown, the exact likelihood of the means of blocks of 20/N samples
            (what the estimator's family bank computes)

Grid: Tp 5.9–16.3 s (4.5 % steps), Tn and ζ around the preset's (10 % and 40 % steps),
Hs 0.71 / 1 / 1.41 × the sea's. The MAP rows use the grid's maximum instead of the mean.

    python3 bayes_bound.py roll 100 [seed]      # channel, windows
"""
import sys

import numpy as np
from scipy.linalg import solve_toeplitz

import spectra as S

N = 1200  # 60 s of past
N_PRE = 5000  # 250 s of the old sea
HORIZONS = (10, 20)
SHIP = {"pitch": (5.5, 0.3, 0.5), "roll": (9.0, 0.12, 2.0)}  # Tn, ζ, gain
TP = 11.0 * 1.045 ** np.arange(-14, 10)  # 5.9 .. 16.3 s
HS = 1.41 ** np.arange(-1, 2)  # × the sea's Hs (5 m after the change, 2.5 m before)
TN_STEP, ZETA_STEP = 1.1 ** np.arange(-4, 9), 1.4 ** np.arange(-2, 4)


def spectrum(channel, hs, tp, tn, zeta, w=S.W):
    gain = SHIP[channel][2]
    s = S.response_spectrum(hs, tp, tn, zeta, gain, w=w)
    if channel == "roll":  # the preset's mixing: roll = 0.15 · pitch latent + roll latent
        s = s + 0.15**2 * S.response_spectrum(hs, tp, 5.5, 0.3, 0.5, w=w)
    return s


def grid(channel, ship_known):
    tn0, z0, _ = SHIP[channel]
    tns, zetas = ([tn0], [z0]) if ship_known else (tn0 * TN_STEP, z0 * ZETA_STEP)
    base = [(tp, tn, z) for tn in tns for z in zetas for tp in TP]
    return base


def correlations(channel, base, lags):
    """R(k dt), k < lags, of every grid point at Hs = 1: (len(base), lags)."""
    spec = S.QUAD[:, None] * np.stack([spectrum(channel, 1.0, tp, tn, z) for tp, tn, z in base], axis=1)
    return np.concatenate([lag_cos(k, min(k + 1000, lags)) @ spec for k in range(0, lags, 1000)]).T


def lag_cos(first, last):
    return np.cos(np.outer(np.arange(first, last) * S.DT, S.W))


def draws(channel, hs, tp, n_windows, length, rng):
    """n_windows independent exact Gaussian windows (truth, measured) of the sea."""
    # Spectral synthesis on a circulant of m samples: eigenvalue k is (π/dt) S(ω_k). (A
    # circulant built from the quadrature correlation instead has junk of ~1e-3 deg² at
    # high frequencies, 100× the sensor noise: it would make the truth unpredictable.)
    m = 1 << 15
    w = 2 * np.pi * np.abs(np.fft.fftfreq(m, S.DT))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        lam = np.nan_to_num(np.pi / S.DT * spectrum(channel, hs, tp, *SHIP[channel][:2], w=w))
    per = m // (length + 2000)
    out = []
    while len(out) < n_windows:
        z = rng.standard_normal(m) + 1j * rng.standard_normal(m)
        x = np.fft.fft(np.sqrt(lam / m) * z)
        for part in (x.real, x.imag):
            for k in range(per):
                if len(out) < n_windows:
                    out.append(part[k * (length + 2000) : k * (length + 2000) + length])
    truth = np.array(out)
    return truth, truth + rng.standard_normal(truth.shape) * np.sqrt(S.NOISE)


def exact_loglik(gamma, y):
    """log p(y | γ) for every row of γ (B, n) and every row of y (T, n): (B, T)."""
    b, n = gamma.shape
    phi = np.zeros((b, 0))
    v = gamma[:, 0].copy()
    ll = -0.5 * (np.log(v)[:, None] + y[None, :, 0] ** 2 / v[:, None])
    for k in range(1, n):
        # order-k coefficients from order k-1 (Durbin–Levinson)
        kap = (gamma[:, k] - np.einsum("bj,bj->b", phi, gamma[:, k - 1 : 0 : -1] if k > 1 else gamma[:, :0])) / v
        phi = np.concatenate([phi - kap[:, None] * phi[:, ::-1], kap[:, None]], axis=1)
        v = v * (1.0 - kap * kap)
        e = y[None, :, k] - phi @ y[:, k - 1 :: -1].T if k > 0 else y[None, :, k]
        ll -= 0.5 * (np.log(v)[:, None] + e * e / v[:, None])
    return ll


def whittle_loglik(channel, base, pre, hs0):
    """Whittle log-likelihood (B·len(HS), T) of records pre (T, n), Hs = hs0 × HS."""
    n = pre.shape[1]
    win = np.hanning(n)
    fr = 2 * np.pi * np.fft.rfftfreq(n, S.DT)
    band = (fr > 0.25) & (fr < 2.5)
    per = (np.abs(np.fft.rfft((pre - pre.mean(axis=1, keepdims=True)) * win, axis=1)) ** 2 / np.sum(win**2) * S.DT / np.pi)[:, band]
    taper = np.correlate(win, win, "full")[n - 1 :] / np.sum(win**2)
    r1 = correlations(channel, base, n)
    cos_freq = np.cos(np.outer(fr[band], np.arange(n) * S.DT))
    out = []
    for hs in HS:
        a = (hs0 * hs) ** 2 * r1
        a[:, 0] += S.NOISE
        a = a * taper
        a[:, 1:] *= 2
        p = (a @ cos_freq.T) * S.DT / np.pi  # (B, band)
        out.append(-(np.log(p).sum(axis=1)[:, None] + (1.0 / p) @ per.T))
    return np.concatenate(out, axis=0)


def block_correlations(channel, base, d, lags):
    """Correlation (len(base), lags) of the means of blocks of d samples, Hs = 1."""
    spec = np.stack([spectrum(channel, 1.0, tp, tn, z) for tp, tn, z in base], axis=1)
    x = 0.5 * S.W * S.DT
    dirichlet = (np.sin(d * x) / (d * np.sin(x))) ** 2
    spec = S.QUAD[:, None] * dirichlet[:, None] * spec
    return (np.cos(np.outer(np.arange(lags) * d * S.DT, S.W)) @ spec).T


def block_loglik(channel, base, y, hs0, d):
    """Exact log-likelihood (B·len(HS), T) of the means of blocks of d samples of y."""
    yd = y.reshape(y.shape[0], -1, d).mean(axis=2)
    r1 = block_correlations(channel, base, d, yd.shape[1])
    gam = np.concatenate([(hs0 * hs) ** 2 * r1 for hs in HS], axis=0)
    gam[:, 0] += S.NOISE / d
    return exact_loglik(gam, yd)


def posterior(ll):
    w = np.exp(ll - ll.max(axis=0, keepdims=True))
    return w / w.sum(axis=0, keepdims=True)


def main():
    channel, n_windows = sys.argv[1], int(sys.argv[2])
    seed = int(sys.argv[3]) if len(sys.argv) > 3 else 1
    rng = np.random.default_rng(seed)
    truth_r = S.correlation(spectrum(channel, 5.0, 11.0, *SHIP[channel][:2]))
    limit = {h: S.limit(truth_r, h) for h in HORIZONS}
    x, y = draws(channel, 5.0, 11.0, n_windows, N + max(HORIZONS), rng)
    _, pre = draws(channel, 2.5, 8.0, n_windows, N_PRE, rng)
    past = y[:, N - 1 :: -1][:, :N]  # newest first
    target = {h: x[:, N - 1 + h] for h in HORIZONS}

    def predictors(r):  # r (lags,) of the angle, Hs included: (H, N)
        col = r[:N].copy()
        col[0] += S.NOISE
        return solve_toeplitz(col, np.stack([r[h : h + N] for h in HORIZONS], axis=1)).T

    results = {}
    a = predictors(truth_r)
    results["oracle"] = {h: a[i] @ past.T for i, h in enumerate(HORIZONS)}
    for name in ("known", "unknown"):
        base = grid(channel, name == "known")
        r1 = correlations(channel, base, N + max(HORIZONS) + 1)
        gam = np.concatenate([(5.0 * hs) ** 2 * r1 for hs in HS], axis=0)  # (B, lags), Hs outer
        gy = gam[:, :N].copy()
        gy[:, 0] += S.NOISE
        ll = exact_loglik(gy, y[:, :N])
        preds = np.stack([predictors(g) @ past.T for g in gam])  # (B, H, T)
        variants = [(name, ll)]
        if name == "unknown":
            variants += [(f"{name} {20 // d} Hz", block_loglik(channel, base, y[:, :N], 5.0, d)) for d in (5, 10, 20)]
        if name == "unknown":
            ship_of = np.tile(np.repeat(np.arange(len(base) // len(TP)), len(TP)), len(HS))
            llp = whittle_loglik(channel, base, pre, 2.5)  # (B, T): old sea's Tp, Hs and the ship
            prior = np.zeros((ship_of.max() + 1, n_windows))
            wp = posterior(llp)
            np.add.at(prior, ship_of, wp)  # posterior over the ship alone
            variants.append(("learnt", ll + np.log(prior[ship_of] + 1e-300)))
        for label, lik in variants:
            w = posterior(lik)  # (B, T)
            results[label] = {h: np.einsum("bt,bt->t", w, preds[:, i, :]) for i, h in enumerate(HORIZONS)}
            best = np.argmax(lik, axis=0)
            results[label + " (MAP)"] = {h: preds[best, i, np.arange(n_windows)] for i, h in enumerate(HORIZONS)}
    print(f"{channel}: {n_windows} windows of 60 s of the rough sea after the change, seed {seed}")
    print(f"{'predictor':16} " + " ".join(f"{h * S.DT:.1f} s ratio (±1 se)" for h in HORIZONS))
    for label, p in results.items():
        cells = []
        for h in HORIZONS:
            e2 = (p[h] - target[h]) ** 2
            ratio = np.sqrt(e2.mean() / limit[h])
            se = 0.5 * ratio * e2.std() / e2.mean() / np.sqrt(len(e2))
            cells.append(f"{ratio:6.3f} (±{se:.3f})   ")
        print(f"{label:16} " + " ".join(cells), flush=True)


if __name__ == "__main__":
    main()
