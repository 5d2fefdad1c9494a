"""What the direct model's regressors cost a known spectrum, by span.

The exact error of the best predictor over φ's prefix spanning S seconds (constant
aside: the sea is zero-mean), for the true rough sea: ratio to the limit. φ is built as in
common/model/src/direct/regressors.rs (level, z_t − z_{t−k} for k = 1..7, z_t − K_i(t)
for the cubic B-spline kernels on knots c_0 = 5, c_{m+1} = c_m + round(2·1.1^m), the
intervals longer than 80 lags split evenly; the learnt long bank's without the split). This is
the loss a spectrum-derived predictor pays for being projected onto the wire's β.

    python3 basis.py
"""
import numpy as np
from scipy.interpolate import BSpline
from scipy.linalg import toeplitz

import spectra as S


def knots(span, growth=1.1, cap=None):
    """Knot lags up to `span`: spacing round(2·growth^m) from lag 5, then (cap) every
    interval longer than `cap` split evenly (the model's φ: growth 1.1, cap 80; its
    learnt long bank: no cap)."""
    c, width, out = 5, 2.0, []
    while c <= span:
        out.append(c)
        c += max(int(np.floor(width + 0.5)), 1)
        width *= growth
    if cap is None:
        return out
    split = out[:1]
    for a, b in zip(out, out[1:]):
        parts = -(-(b - a) // cap)
        split += [a + int(np.floor(p * (b - a) / parts + 0.5)) for p in range(1, parts)] + [b]
    return split


def filters(span_s, dense=8, growth=1.1, cap=None):
    """Rows: FIR taps (lag 0 .. L-1) of level, dense differences and kernels (knot spacing
    growing by `growth`, intervals longer than `cap` split)."""
    span = int(round(span_s / S.DT))
    ks = knots(span, growth, cap)
    length = ks[-1] + 1 if len(ks) >= 5 else dense
    rows = []
    one = np.zeros(length)
    one[0] = 1.0
    rows.append(one)
    for k in range(1, dense):
        f = one.copy()
        f[k] -= 1.0
        rows.append(f)
    for i in range(len(ks) - 4):
        b = BSpline.basis_element(ks[i : i + 5], extrapolate=False)
        lags = np.arange(ks[i], ks[i + 4])
        w = np.nan_to_num(b(lags))
        f = one.copy()
        f[lags] -= w / w.sum()
        rows.append(f)
    return np.array(rows)


def basis_ratio(r, h, f):
    length = f.shape[1]
    g = toeplitz(r[:length])
    g[np.diag_indices(length)] += S.NOISE
    gram = f @ g @ f.T
    cross = f @ r[h : h + length]
    c = np.linalg.solve(gram, cross)
    return np.sqrt((r[0] - cross @ c) / S.limit(r, h))


def raw_ratio(r, h, span_s):
    """The same for the Wiener predictor over every sample of the span (no basis)."""
    length = int(round(span_s / S.DT))
    g = toeplitz(r[:length])
    g[np.diag_indices(length)] += S.NOISE
    cross = r[h : h + length]
    return np.sqrt((r[0] - cross @ np.linalg.solve(g, cross)) / S.limit(r, h))


if __name__ == "__main__":
    print("ratio to the limit at 0.5 / 1.0 s: the learnt long bank's knots (growth 1.1), φ (those")
    print("with the intervals longer than 80 samples split), knot spacing growing by 1.05")
    print("instead of 1.1, and every sample of the span; regressors in brackets")
    for ch, fn in (("pitch", S.pitch), ("roll", S.roll)):
        r = S.correlation(fn(5.0, 11.0))
        for span in (10, 20, 30, 40, 50, 60, 80, 100):
            f, fs, f2 = filters(span), filters(span, cap=80), filters(span, growth=1.05)
            if f2.shape[1] > S.PAST:
                continue
            cells = [" ".join(f"{basis_ratio(r, h, x):.4f}" for h in (10, 20)) for x in (f, fs, f2)]
            raw = " ".join(f"{raw_ratio(r, h, span):.4f}" for h in (10, 20))
            print(
                f"{ch} span {span:3d} s: learnt ({f.shape[0] + 1}) {cells[0]}; φ ({fs.shape[0] + 1}) "
                f"{cells[1]}; growth 1.05 ({f2.shape[0] + 1}) {cells[2]}; every sample {raw}",
                flush=True,
            )
    # Fixture of common/model/src/direct/family/tests.rs: the rough roll shape alone
    # (Tp 11 s, Tn 9 s, ζ 0.12, Hs 5 m, gain 2; no pitch term), 50 s prefix, RMS error (deg).
    r = S.correlation(S.response_spectrum(5.0, 11.0, 9.0, 0.12, 2.0))
    f = filters(50, cap=80)
    for h in (10, 20):
        length = f.shape[1]
        g = toeplitz(r[:length])
        g[np.diag_indices(length)] += S.NOISE
        cross = f @ r[h : h + length]
        c = np.linalg.solve(f @ g @ f.T, cross)
        print(f"fixture h={h}: rms {np.sqrt(r[0] - cross @ c):.6f} deg, sd {np.sqrt(r[0]):.4f} deg, noise var {S.NOISE:.6e}")
