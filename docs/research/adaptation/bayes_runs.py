"""How often would the best possible predictor miss "within 1.2x the limit" run by run?

The adaptation table (docs/adaptation-table.md) scores each run on its own: the RMS error
of the predictions made 60-120 s after a change of sea state, over the new sea's limit.
This scores the Bayes predictor of bayes_bound.py the same way, run by run, to see how
many of its runs land above 1.2x by the luck of the record alone.

Each run is an exact Gaussian draw of the rough sea (bayes_bound.draws) with the
presets' sensor noise, starting at the change (no fade, no old sea: optimistic). At 60,
70, ... 110 s (a refit every 10 s, as the family bank's adapting refits) the posterior
over bayes_bound's grid (ship unknown: Tn, zeta, Tp, Hs) is computed with the exact
likelihood of the 2 Hz block means of the whole record so far (bayes_bound found them
within 0.01 of the 20 Hz likelihood); for the next 10 s of origins the prediction is
the posterior mixture of the grid points' Wiener predictors over the newest 60 s. The
oracle is the true sea's Wiener predictor over the same 60 s. Scored per run on the
origins 60-120 s after the change (the table's window), at 0.5 and 1.0 s, against the
true angle; divided by the limit (120 s of past). A third predictor, "timed", follows the
family bank's own timing instead (see DETECT below): its record starts 6 s after the
change, its posterior (the TOP most probable grid points) is refitted every 10 s from a
40 s record on, on the newest 100 s at most, and it predicts from a past as long as the
record. "phi" and "phi_learnt" are the timed predictor projected, as the family bank
projects its fit, onto φ's prefix as long as the record (basis.py): φ with its long
knot intervals split (the model's, since session 18) and the learnt long bank's knots
without the split (φ before it). Optimistic for the predictor: the
family is exactly the simulator's, the mean is known to be 0 and the noise variance is
known. So its count of runs above 1.2x is about the least any learner can expect.

    python3 bayes_runs.py roll 100 [seed]    # channel, runs (~40 s of set-up, then ~12 s a run)
"""
import sys

import numpy as np
from scipy.linalg import solve_toeplitz
from scipy.signal import fftconvolve

import basis
import bayes_bound as B
import spectra as S

PAST = 1200  # the predictors' past: 60 s
START, END, EVERY = 1200, 2400, 200  # scored origins 60-120 s, a refit every 10 s
D = 10  # block length of the likelihood's block means (2 Hz)
HS0 = 5.0  # the rough sea's Hs (the grid's Hs axis is x0.71 / 1 / 1.41 of it)
KEEP = 1e-6  # grid points below this posterior weight are left out of the mixture
# The "timed" predictor follows the family bank's timing after a prompt detection (1 s):
# its record starts SETTLE after the detection, the first fit has 40 s of it, a refit
# every 10 s on the newest (at most) 100 s, installed 0.5 s after the fit's record ends,
# each predicting from a past as long as its record (the bank's prefix).
DETECT, SETTLE, FIRST, LONGEST, INSTALL = 20, 100, 800, 2000, 10
TOP = 20  # the timed mixture keeps the TOP most probable grid points


def filters(gam, past=PAST):
    """Wiener filters (B, H, past) over the newest `past` samples, newest first."""
    out = np.empty((gam.shape[0], len(B.HORIZONS), past))
    for b, r in enumerate(gam):
        col = r[:past].copy()
        col[0] += S.NOISE
        out[b] = solve_toeplitz(col, np.stack([r[h : h + past] for h in B.HORIZONS], axis=1)).T
    return out


def phi_filters(gam, past, cap):
    """The best predictors (B, H, past) over φ's prefix spanning `past` samples (newest
    first; knot intervals longer than `cap` split, None: the learnt knots), as FIR taps."""
    f = basis.filters(past * S.DT, cap=cap)
    n = f.shape[1]
    out = np.zeros((gam.shape[0], len(B.HORIZONS), past))
    for b, r in enumerate(gam):
        # f Γ fᵀ with Γ the Toeplitz covariance (plus the noise), by convolution
        fg = fftconvolve(f, np.concatenate([r[n - 1 : 0 : -1], r[:n]])[None, :], axes=1)
        gram = fg[:, n - 1 : 2 * n - 1] @ f.T + S.NOISE * f @ f.T
        for i, h in enumerate(B.HORIZONS):
            out[b, i, :n] = f.T @ np.linalg.solve(gram, f @ r[h : h + n])
    return out


def block_ll(r1b, yd):
    """Exact log-likelihood (B,) of one record's block means yd under every grid point."""
    gam = np.concatenate([(HS0 * hs) ** 2 * r1b for hs in B.HS], axis=0)[:, : yd.size]
    gam[:, 0] += S.NOISE / D
    return B.exact_loglik(gam, yd[None, :])[:, 0]


def errors(err, x, pasts, a, t):
    """Appends to err[h] the errors at origins t of the linear predictors a (H, past)
    applied to pasts (len(t), past, newest first)."""
    for i, h in enumerate(B.HORIZONS):
        err[h].append(pasts @ a[i] - x[t + h])


def main():
    channel, runs = sys.argv[1], int(sys.argv[2])
    seed = int(sys.argv[3]) if len(sys.argv) > 3 else 1
    rng = np.random.default_rng(seed)
    truth_r = S.correlation(B.spectrum(channel, HS0, 11.0, *B.SHIP[channel][:2]))
    limit = {h: S.limit(truth_r, h) for h in B.HORIZONS}
    base = B.grid(channel, False)
    r1 = B.correlations(channel, base, LONGEST + max(B.HORIZONS) + 1)
    gam = np.concatenate([(HS0 * hs) ** 2 * r1 for hs in B.HS], axis=0)
    print(f"{channel}: {gam.shape[0]} grid points; Wiener filters ...", flush=True)
    a_grid = filters(gam[:, : PAST + max(B.HORIZONS) + 1])
    a_true = filters(truth_r[None, :])[0]
    r1b = B.block_correlations(channel, base, D, END // D)
    n = END + max(B.HORIZONS)
    x, y = B.draws(channel, HS0, 11.0, runs, n, rng)
    windows = np.lib.stride_tricks.sliding_window_view(y, PAST, axis=1)
    ratios = {"oracle": [], "bayes": [], "timed": [], "phi": [], "phi_learnt": []}
    clean = DETECT + SETTLE
    fits = list(range(clean + FIRST, END + EVERY, EVERY))  # record ends of the timed fits
    for run in range(runs):
        err = {k: {h: [] for h in B.HORIZONS} for k in ratios}
        for fit_at in range(START, END, EVERY):
            yd = y[run, :fit_at].reshape(-1, D).mean(axis=1)
            w = B.posterior(block_ll(r1b, yd)[:, None])[:, 0]
            keep = np.flatnonzero(w > KEEP)
            wk = w[keep] / w[keep].sum()
            mix = np.einsum("b,bhk->hk", wk, a_grid[keep])  # the mixture of linear predictors
            # the newest PAST samples at each origin t of the next EVERY, newest first
            t = np.arange(fit_at, fit_at + EVERY)
            pasts = windows[run, t - PAST + 1, ::-1]
            errors(err["bayes"], x[run], pasts, mix, t)
            errors(err["oracle"], x[run], pasts, a_true, t)
        # the timed predictor: each fit serves from INSTALL after its record's end to the next's
        for f, fit_at in enumerate(fits):
            lo = max(fit_at + INSTALL, START)
            hi = min(fits[f + 1] + INSTALL if f + 1 < len(fits) else END, END)
            if hi <= lo:
                continue
            first = max(clean, fit_at - LONGEST)
            first += (fit_at - first) % D  # whole blocks
            yd = y[run, first:fit_at].reshape(-1, D).mean(axis=1)
            w = B.posterior(block_ll(r1b, yd)[:, None])[:, 0]
            keep = np.argsort(w)[-TOP:]
            wk = w[keep] / w[keep].sum()
            p = fit_at - first
            mix = np.einsum("b,bhk->hk", wk, filters(gam[keep], p))
            t = np.arange(lo, hi)
            pasts = np.lib.stride_tricks.sliding_window_view(y[run], p)[t - p + 1, ::-1]
            errors(err["timed"], x[run], pasts, mix, t)
            for k, cap in (("phi", 80), ("phi_learnt", None)):
                errors(err[k], x[run], pasts, np.einsum("b,bhk->hk", wk, phi_filters(gam[keep], p, cap)), t)
        for k in ratios:
            ratios[k].append([np.sqrt(np.mean(np.square(np.concatenate(err[k][h]))) / limit[h]) for h in B.HORIZONS])
        if (run + 1) % 10 == 0:
            print(f"  {run + 1} runs", flush=True)
    print(f"{channel}: {runs} runs of the rough sea from the change, seed {seed}; per run, the")
    print("RMS error of the origins 60-120 s after it over the limit, at " + " / ".join(f"{h * S.DT:.1f} s" for h in B.HORIZONS))
    for k, r in ratios.items():
        r = np.array(r)
        above = (r > 1.2).sum(axis=0)
        pooled = np.sqrt((r**2).mean(axis=0))
        print(
            f"{k:7} pooled {pooled[0]:.3f} / {pooled[1]:.3f}; largest {r[:, 0].max():.2f} / {r[:, 1].max():.2f};"
            f" above 1.2x {above[0]} / {above[1]} of {runs} (either horizon: {(r > 1.2).any(axis=1).sum()})"
        )
    for k, ref in (("bayes", "oracle"), ("timed", "oracle"), ("phi", "timed"), ("phi_learnt", "timed")):
        rel = np.array(ratios[k]) / np.array(ratios[ref])
        print(f"{k} / {ref} per run at 1.0 s: median {np.median(rel[:, 1]):.3f}, 90th percentile {np.percentile(rel[:, 1], 90):.3f}")
    np.savetxt(sys.stdout, np.hstack([np.array(ratios[k]) for k in ratios]), fmt="%.4f",
               header=", ".join(f"{k} {h * S.DT:.1f} s" for k in ratios for h in B.HORIZONS) + " (one row per run)")


if __name__ == "__main__":
    main()
