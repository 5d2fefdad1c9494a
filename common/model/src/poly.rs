//! The forecast path ẑ_K(l) (eqs. 12, 13 generalised) and its eventual polynomial
//! (eqs. 14, 15 generalised), which gives rate and acceleration at any horizon.

use crate::diff::diff_coefficients;

/// ẑ_K(1..=out.len()) of ARIMA(0,p,q) by the recursion (eqs. 12, 13 generalised):
///   ẑ_K(l) = Σ_{i=1..p} c_i ẑ_K(l − i) − Σ_{j=l..q} θ_j â_{K+l−j},
/// with ẑ_K(m) = z_{K+m} for m ≤ 0. `z_recent` = (z_K, z_{K−1}, …) needs p values,
/// `a_recent` = (â_K, â_{K−1}, …) needs q values (missing entries count as 0).
pub fn forecast_path(p: usize, z_recent: &[f64], a_recent: &[f64], theta: &[f64], out: &mut [f64]) {
    let c = diff_coefficients(p);
    let q = theta.len();
    for l in 1..=out.len() {
        let mut s = 0.0;
        for i in 1..=p {
            let back = l as isize - i as isize; // ẑ_K(back)
            let v = if back >= 1 {
                out[back as usize - 1]
            } else {
                z_recent.get((-back) as usize).copied().unwrap_or(0.0)
            };
            s += c[i - 1] * v;
        }
        for j in l..=q {
            s -= theta[j - 1] * a_recent.get(j - l).copied().unwrap_or(0.0);
        }
        out[l - 1] = s;
    }
}

/// First node of the eventual polynomial: the homogeneous recursion (13) holds for
/// l > q, so ẑ_K(l) is a polynomial of degree p − 1 in l from l = q − p + 1 on. We fit it
/// through p consecutive forecasts starting at max(1, q − p + 1): ẑ_K(1..3) for the
/// paper's p = 3, q ≤ 3 (eq. 15), ẑ_K(q−2..q) for q > 3 (notes §4).
pub fn polynomial_first_node(p: usize, q: usize) -> usize {
    (q + 1).saturating_sub(p).max(1)
}

/// ẑ_K(l) = b0 + b1 l + b2 l² (eq. 14; degree p − 1, so b2 = 0 for p = 2 and b1 = b2 = 0
/// for p = 1), valid for l ≥ q − p + 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventualPolynomial {
    pub b: [f64; 3],
}

impl EventualPolynomial {
    /// Fits through `y[i] = ẑ_K(n0 + i)`, i < p (Newton forward differences; for n0 = 1,
    /// p = 3 this is exactly eq. 15).
    pub fn fit(p: usize, n0: usize, y: &[f64]) -> Self {
        let n = n0 as f64;
        let y0 = y[0];
        let d1 = if p >= 2 { y[1] - y[0] } else { 0.0 };
        let d2 = if p >= 3 {
            y[2] - 2.0 * y[1] + y[0]
        } else {
            0.0
        };
        // y0 + d1 s + d2 s(s−1)/2 with s = l − n0, expanded in powers of l.
        let b2 = 0.5 * d2;
        let b1 = d1 - 0.5 * d2 * (2.0 * n + 1.0);
        let b0 = y0 - d1 * n + 0.5 * d2 * n * (n + 1.0);
        EventualPolynomial { b: [b0, b1, b2] }
    }

    /// ẑ_K(l).
    pub fn value(&self, l: f64) -> f64 {
        let [b0, b1, b2] = self.b;
        b0 + l * (b1 + l * b2)
    }

    /// dẑ/dl at l, per sample: the rate at K + l is this / Δt.
    pub fn slope(&self, l: f64) -> f64 {
        self.b[1] + 2.0 * self.b[2] * l
    }

    /// d²ẑ/dl², per sample²: the acceleration is this / Δt².
    pub fn curvature(&self) -> f64 {
        2.0 * self.b[2]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq12_and_eq15_for_the_paper_case() {
        let z = [1.0, 0.7, 0.2];
        let a = [0.05, -0.02];
        let th = [1.5618, -0.6046];
        let mut out = [0.0; 3];
        forecast_path(3, &z, &a, &th, &mut out);
        let z1 = 3.0 * z[0] - 3.0 * z[1] + z[2] - th[0] * a[0] - th[1] * a[1];
        let z2 = 3.0 * z1 - 3.0 * z[0] + z[1] - th[1] * a[0];
        let z3 = 3.0 * z2 - 3.0 * z1 + z[0];
        assert_eq!(out, [z1, z2, z3]);
        let poly = EventualPolynomial::fit(3, 1, &out);
        let b0 = 3.0 * z1 - 3.0 * z2 + z3;
        let b1 = -2.5 * z1 + 4.0 * z2 - 1.5 * z3;
        let b2 = 0.5 * z1 - z2 + 0.5 * z3;
        for (x, y) in poly.b.iter().zip([b0, b1, b2]) {
            assert!((x - y).abs() < 1e-12);
        }
    }
}
