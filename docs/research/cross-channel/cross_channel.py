#!/usr/bin/env python3
"""How much more of a channel's future its neighbours' pasts hold than its own.

The skill tables score every channel against its *univariate* Wiener limit: the best
linear predictor from the channel's own noisy past (`prediction_limit`; a heading's from
its increments, `heading_prediction_limit`). The presets mix latents across channels
(SEA.toml `mixing`: the yaw holds 0.05 of the roll's latent, def_transverse 0.004 of it,
def_mast 0.003 of it and 0.5 of def_transverse's, def_bow 0.01 of the pitch's), so the
channels' pasts together carry more of each future than one channel's alone.

Measured here without any model: least squares on a long simulated run (first half
fitted, second half scored), the target the noise-free angle h ahead, the regressors the
noisy samples at a fixed lag set out to 100 s (a heading's relative to its newest
sample) -- once from the channel's own past, once with its neighbours' added at the same
lags. Both are regressor-limited, so their ratio is the gain; the own predictor's ratio
to the limit shows how near the lag set gets.

    python3 cross_channel.py SEA SEED [DURATION_S]    (needs numpy; swellcast on PATH
                                                       or SWELLCAST_BIN)

Prints per target and horizon: each regressor set's RMSE over the univariate limit
(the limit `swellcast skill` reports), and the best joint set over the own.
"""
import csv
import os
import subprocess
import sys
import tempfile

import numpy as np

SETS = {
    'yaw': [['yaw'], ['yaw', 'roll']],
    'def_transverse': [['def_transverse'], ['def_transverse', 'roll']],
    'def_mast': [['def_mast'], ['def_mast', 'roll'], ['def_mast', 'roll', 'def_transverse']],
    'def_bow': [['def_bow'], ['def_bow', 'pitch']],
    'roll': [['roll'], ['roll', 'pitch']],
    'pitch': [['pitch'], ['pitch', 'roll']],
}
HORIZONS = (0.5, 1.0)
LAGS = np.array(list(range(0, 40)) + list(range(40, 200, 2)) + list(range(200, 600, 5))
                + list(range(600, 1200, 10)) + list(range(1200, 2001, 20)))
CHUNK = 20000


def run(cmd):
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def skill_limits(bin_, sea, seed):
    """The univariate limits as `swellcast skill` scores them (angle, per channel, h)."""
    out = subprocess.run([bin_, 'skill', '--sea', sea, '--duration', '200', '--skip', '100',
                          '--seed', str(seed), '--horizon', ','.join(map(str, HORIZONS)),
                          '--model', 'oracle'], check=True, capture_output=True, text=True)
    lim = {}
    for line in out.stdout.splitlines():
        f = line.split()
        if len(f) > 7 and f[0] == 'oracle':
            lim[(f[1], float(f[2]))] = float(f[6])
    return lim


def main():
    sea, seed = sys.argv[1], int(sys.argv[2])
    duration = sys.argv[3] if len(sys.argv) > 3 else '14400'
    bin_ = os.environ.get('SWELLCAST_BIN', 'swellcast')
    with tempfile.TemporaryDirectory() as d:
        run([bin_, 'simulate', '--sea', sea, '--duration', duration, '--seed', str(seed),
             '--output', f'{d}/sea.csv', '--truth', f'{d}/truth.csv'])
        data = np.genfromtxt(f'{d}/sea.csv', delimiter=',', names=True)
        rows = {}
        with open(f'{d}/truth.csv') as f:
            r = csv.reader(f)
            next(r)
            for _, ch, a, *_ in r:
                rows.setdefault(ch, []).append(float(a))
    names = list(data.dtype.names[1:])
    X = np.column_stack([data[n] for n in names])
    truth = {ch: np.array(v) for ch, v in rows.items()}
    lim = skill_limits(bin_, sea, seed)
    dt = float(data['t'][1] - data['t'][0])
    n = len(X)
    print(f'# {sea} seed {seed}, {duration} s; LS on the first half, scored on the second;'
          f' {len(LAGS)} lags a channel out to {LAGS.max() * dt:.0f} s')
    for target, sets in SETS.items():
        ti = names.index(target)
        heading = target == 'yaw'

        def design(cols, idx):
            out = [np.ones(len(idx))]
            for c in cols:
                x = X[:, c]
                if heading and c == ti:
                    out += [x[idx - k] - x[idx] for k in LAGS[1:]]
                else:
                    out += [x[idx - k] for k in LAGS]
            return np.column_stack(out)

        for h_s in HORIZONS:
            h = int(round(h_s / dt))
            idx_all = np.arange(LAGS.max(), n - h)
            half = len(idx_all) // 2
            rmse = []
            for names_set in sets:
                cols = [names.index(c) for c in names_set]
                p = design(cols, idx_all[:2]).shape[1]
                G = np.zeros((p, p))
                b = np.zeros(p)
                for s in range(0, half, CHUNK):
                    idx = idx_all[s:min(s + CHUNK, half)]
                    A = design(cols, idx)
                    y = truth[target][idx + h] - (X[idx, ti] if heading else 0.0)
                    G += A.T @ A
                    b += A.T @ y
                coef = np.linalg.solve(G + 1e-12 * np.trace(G) / p * np.eye(p), b)
                se, m = 0.0, 0
                for s in range(half, len(idx_all), CHUNK):
                    idx = idx_all[s:s + CHUNK]
                    A = design(cols, idx)
                    y = truth[target][idx + h] - (X[idx, ti] if heading else 0.0)
                    e = y - A @ coef
                    se += e @ e
                    m += len(e)
                rmse.append(np.sqrt(se / m))
            limit = lim[(target, h_s)]
            cells = ' '.join(f'{"+".join(s)} {r / limit:.3f}' for s, r in zip(sets, rmse))
            print(f'{target:15s} {h_s:4.2f} s  {cells}  best joint/own {min(rmse[1:]) / rmse[0]:.3f}',
                  flush=True)


if __name__ == '__main__':
    main()
