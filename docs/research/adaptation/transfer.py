"""Does the predictor of the old sea serve the new one? The Wiener predictor of one
preset's covariance applied to another's, as a ratio to the new sea's own limit
(exact covariances, no estimation), at 0.5 and 1.0 s; then the same within the
generating family for a wrong peak period Tp or wave height Hs (ship known).

    python3 transfer.py
"""
import numpy as np

from spectra import correlation, limit, mse, pitch, roll, weights

PRESETS = {"calm": (1.0, 6.0), "moderate": (2.5, 8.0), "rough": (5.0, 11.0)}


def ratio(r_true, r_assumed, h):
    return np.sqrt(mse(weights(r_assumed, h), r_true, h) / limit(r_true, h))


for name, f in (("pitch", pitch), ("roll", roll)):
    r = {k: correlation(f(*v)) for k, v in PRESETS.items()}
    for old, new in (("moderate", "rough"), ("rough", "moderate"), ("calm", "rough")):
        print(f"{name} {old} -> {new}: " + " ".join(f"{ratio(r[new], r[old], h):.3g}" for h in (10, 20)))
    truth = r["rough"]
    for tp in (10.0, 10.5, 10.8, 11.2, 11.5, 12.0):
        print(f"{name} rough, predictor for Tp {tp}: " + " ".join(f"{ratio(truth, correlation(f(5.0, tp)), h):.3f}" for h in (10, 20)))
    for hs in (3.0, 4.0, 6.0, 8.0):
        print(f"{name} rough, predictor for Hs {hs}: " + " ".join(f"{ratio(truth, correlation(f(hs, 11.0)), h):.3f}" for h in (10, 20)))
