#!/usr/bin/env python3
"""Generate the statsmodels oracle fixtures for swellcast-model's tests.

Run from the repository root:  python3 common/model/oracle/gen_fixtures.py
Writes small, deterministic files to common/model/tests/fixtures/ (fixed numpy seed).
CI never runs this script: the Rust tests read the committed output (docs/oracles.md).

Conventions (see docs/oracles.md):
* W = Δ^p z (numpy.diff(z, n=p)); AR(M) on W without a constant: AutoReg(W, M, trend='n').
* The paper's MA polynomial is θ(B) = 1 − Σ θ_j B^j; statsmodels' is 1 + Σ ma_j B^j,
  so ma_j = −θ_j.
"""
import json
import os
import sys
import warnings

import numpy as np
import statsmodels
from statsmodels.tsa.ar_model import AutoReg, ar_select_order
from statsmodels.tsa.arima.model import ARIMA
from statsmodels.tsa.arima_process import arma2ma

SEED = 20240517
DT = 0.05
HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.normpath(os.path.join(HERE, "..", "tests", "fixtures"))


def narrowband(rng, n, period_s, r, sd):
    """AR(2) with a pole pair at r·exp(±iω), ω = 2π Δt / period: a sea-like narrow-band swell."""
    w = 2 * np.pi * DT / period_s
    a1, a2 = 2 * r * np.cos(w), -r * r
    x = np.zeros(n + 500)
    e = rng.normal(0.0, sd, n + 500)
    for k in range(2, n + 500):
        x[k] = a1 * x[k - 1] + a2 * x[k - 2] + e[k]
    return x[500:]


def sea_like(rng, n, parts, noise_sd):
    z = np.zeros(n)
    for period, r, sd in parts:
        z += narrowband(rng, n, period, r, sd)
    return z + rng.normal(0.0, noise_sd, n)


def ar_sim(rng, n, alpha, sd):
    m = len(alpha)
    x = np.zeros(n + 500)
    e = rng.normal(0.0, sd, n + 500)
    for k in range(m, n + 500):
        x[k] = sum(alpha[j] * x[k - 1 - j] for j in range(m)) + e[k]
    return x[500:]


def fit_record(res):
    return {
        "nobs": int(res.nobs),
        "params": [float(v) for v in res.params],
        "bse": [float(v) for v in res.bse],
        "sigma2": float(res.sigma2),
        "aic": float(res.aic),
        "bic": float(res.bic),
        "fpe": float(res.fpe),
    }


def order_selection(name, w, max_order, diff, z_file):
    """Per-M fits on the common sample (hold_back = max_order, as ar_select_order does)
    and on each fit's own sample (AutoReg(W, M).fit(), the statsmodels default)."""
    common, own = [], []
    for m in range(1, max_order + 1):
        common.append(fit_record(AutoReg(w, m, trend="n", hold_back=max_order).fit()))
        own.append(fit_record(AutoReg(w, m, trend="n").fit()))
    sel_aic = ar_select_order(w, max_order, ic="aic", trend="n")
    sel_bic = ar_select_order(w, max_order, ic="bic", trend="n")
    # ar_select_order's own criterion values (lag 0 included), to pin the definitions.
    aic_table = {str(k if isinstance(k, int) else len(k)): float(np.ravel(v)[0])
                 for k, v in sel_aic.aic.items()}
    choice_aic = len(sel_aic.ar_lags or [])
    choice_bic = len(sel_bic.ar_lags or [])
    fpe_common = [r["fpe"] for r in common]
    fpe_own = [r["fpe"] for r in own]
    return {
        "name": name,
        "diff": diff,
        "z_file": z_file,
        "max_order": max_order,
        "w": [float(v) for v in w],
        "common": common,
        "own": own,
        "ar_select_order_aic_values": aic_table,
        "choice": {
            "aic": choice_aic,
            "bic": choice_bic,
            "fpe": int(np.argmin(fpe_common)) + 1,
            "fpe_own_sample": int(np.argmin(fpe_own)) + 1,
            "aic_own_sample": int(np.argmin([r["aic"] for r in own])) + 1,
        },
    }


def write_series_csv(path, channel, z):
    with open(path, "w") as f:
        f.write(f"t,{channel}\n")
        for k, v in enumerate(z):
            f.write(f"{repr(round(k * DT, 10))},{repr(float(v))}\n")


def psi_cases():
    cases = []
    for p, theta in [
        (3, [1.5618, -0.6046]),  # paper, yaw N = 400, MA(2)
        (3, [1.2022, -0.2313, 0.0254]),  # paper, pitch N = 400, MA(3)
        (3, [1.1610, -0.1557]),  # paper, pitch N = 400, MA(2): not invertible; ψ still defined
        (2, [0.8, -0.1]),
        (1, [0.5]),
        (0, [0.4, 0.2, -0.1]),
    ]:
        ar = np.poly1d([1.0])
        for _ in range(p):
            ar = ar * np.poly1d([-1.0, 1.0])  # (1 − B) with coefficients ordered by power of B
        ar_coeffs = ar.coeffs[::-1]  # ascending powers of B: 1, −p, …
        ma = np.r_[1.0, -np.asarray(theta)]
        psi = arma2ma(ar_coeffs, ma, lags=30)
        cases.append({"diff": p, "theta": theta, "psi": [float(v) for v in psi]})
    return cases


def arima_forecasts(z, theta, sigma2, origins, horizons):
    """Fixed-parameter ARIMA(0,3,q) forecasts from several origins K (data z[0..=K])."""
    out = []
    params = np.r_[-np.asarray(theta), sigma2]
    for k in origins:
        mod = ARIMA(z[: k + 1], order=(0, 3, len(theta)), trend="n")
        res = mod.filter(params)
        fc = res.get_forecast(max(horizons))
        mean = np.asarray(fc.predicted_mean)
        se = np.asarray(fc.se_mean)
        out.append({
            "origin": int(k),
            "mean": [float(mean[l - 1]) for l in horizons],
            "se_mean": [float(se[l - 1]) for l in horizons],
        })
    return {"theta": theta, "sigma2": sigma2, "horizons": horizons, "origins": out}


def main():
    warnings.simplefilter("ignore")
    rng = np.random.default_rng(SEED)
    os.makedirs(OUT, exist_ok=True)

    # 1. AR(4) simulated directly on W (roots checked stationary).
    alpha4 = [0.9, -0.5, 0.3, -0.25]
    assert np.all(np.abs(np.roots(np.r_[1.0, -np.asarray(alpha4)])) < 1.0)
    w_ar4 = ar_sim(rng, 600, alpha4, 1.0)

    # 2. Sea-like roll (degrees, 20 Hz): 6 s and 9 s swells plus 0.002° sensor noise; Δ³.
    z_roll = sea_like(rng, 600, [(6.0, 0.995, 0.02), (9.0, 0.99, 0.01)], 0.002)
    # 3. Sea-like pitch: 5 s swell, little sensor noise; Δ².
    z_pitch = sea_like(rng, 600, [(5.0, 0.997, 0.01)], 0.0005)
    write_series_csv(os.path.join(OUT, "sea_roll.csv"), "roll", z_roll)
    write_series_csv(os.path.join(OUT, "sea_pitch.csv"), "pitch", z_pitch)

    datasets = [
        order_selection("ar4", w_ar4, 10, 0, None),
        order_selection("sea_roll", np.diff(z_roll, n=3), 16, 3, "sea_roll.csv"),
        order_selection("sea_pitch", np.diff(z_pitch, n=2), 12, 2, "sea_pitch.csv"),
    ]
    meta = {"generator": "common/model/oracle/gen_fixtures.py", "seed": SEED,
            "statsmodels": statsmodels.__version__, "numpy": np.__version__}
    with open(os.path.join(OUT, "order_selection.json"), "w") as f:
        json.dump({"meta": meta, "datasets": datasets}, f, indent=None)
        f.write("\n")

    with open(os.path.join(OUT, "psi_weights.json"), "w") as f:
        json.dump({"meta": meta, "cases": psi_cases()}, f, indent=1)
        f.write("\n")

    horizons = list(range(1, 17))
    fc = arima_forecasts(z_roll, [1.5618, -0.6046], 0.01, [300, 450, 599], horizons)
    fc["z_file"] = "sea_roll.csv"
    fc["diff"] = 3
    with open(os.path.join(OUT, "arima032_forecasts.json"), "w") as f:
        json.dump({"meta": meta, **fc}, f, indent=1)
        f.write("\n")

    for d in datasets:
        print(f"{d['name']}: choice {d['choice']}", file=sys.stderr)


if __name__ == "__main__":
    main()
