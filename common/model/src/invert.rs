//! Invertibility of θ(B) = 1 − Σθ_j Bʲ (§4, before eq. 19) and its repair.
//!
//! The one-step filter (19), â_K = z_K − ẑ_{K−1}(1), runs the innovations through 1/θ(B):
//! it is stable only if every root of θ(B) lies outside the unit circle. The paper claims
//! the §3 estimates always are; its own pitch estimate θ = (1.1610, −0.1557) (N = 400)
//! has a root at B ≈ 0.994, so we test at every update and repair when the test fails.
//!
//! Working with the reciprocal polynomial x^q − θ_1 x^{q−1} − … − θ_q, whose roots are
//! 1/B-roots: invertible ⇔ all its roots lie strictly inside |x| = 1.

use crate::MAX_MA_ORDER;

/// Largest root modulus (of the reciprocal polynomial) a repaired θ may have: the slowest
/// repaired filter mode decays as 0.999ᵏ, i.e. within a few thousand samples.
pub const REPAIRED_ROOT_MAX: f64 = 0.999;

/// What [`repair_invertibility`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Repair {
    /// θ was invertible and is untouched.
    Unchanged,
    /// Roots on or outside |x| = 1 were reflected to 1/x̄ (and pulled in to
    /// [`REPAIRED_ROOT_MAX`]); the others are kept. Reflection keeps the shape of the MA
    /// spectrum, so W's autocorrelation is unchanged and eq. (10) rescales σ_a.
    Reflected,
    /// Root finding was not accurate enough for the reflection to pass the test; all roots
    /// were scaled by a common factor (θ_j ← ρʲθ_j) instead.
    Shrunk,
    /// θ was non-finite or nothing else worked: θ = 0 (pure ARIMA(0,p,0) extrapolation).
    Zeroed,
}

/// True if every root of θ(B) = 1 − Σθ_j Bʲ lies strictly outside the unit circle.
/// Schur–Cohn (step-down / reverse Levinson) test: all reflection coefficients |k| < 1.
/// No roots are computed, so it is cheap enough to run at every update (O(q²)).
pub fn is_invertible(theta: &[f64]) -> bool {
    let q = theta.len();
    if q > MAX_MA_ORDER {
        return false;
    }
    if theta.iter().any(|t| !t.is_finite()) {
        return false;
    }
    // a_j = −θ_j: A(z) = 1 + Σ a_j z^{−j}.
    let mut a = [0.0f64; MAX_MA_ORDER + 1];
    let mut tmp = [0.0f64; MAX_MA_ORDER + 1];
    for j in 1..=q {
        a[j] = -theta[j - 1];
    }
    for m in (1..=q).rev() {
        let k = a[m];
        if k.is_nan() || k.abs() >= 1.0 {
            return false;
        }
        let d = 1.0 - k * k;
        for i in 1..m {
            tmp[i] = (a[i] - k * a[m - i]) / d;
        }
        a[1..m].copy_from_slice(&tmp[1..m]);
    }
    true
}

/// Makes θ invertible (see [`Repair`]); the result always passes [`is_invertible`].
pub fn repair_invertibility(theta: &mut [f64]) -> Repair {
    if is_invertible(theta) {
        return Repair::Unchanged;
    }
    let q = theta.len();
    if q == 0 || q > MAX_MA_ORDER || theta.iter().any(|t| !t.is_finite()) {
        theta.fill(0.0);
        return Repair::Zeroed;
    }
    let mut roots = [C::ZERO; MAX_MA_ORDER];
    let found = reciprocal_roots(theta, &mut roots[..q]);
    if found {
        let mut repaired = [0.0; MAX_MA_ORDER];
        for r in roots[..q].iter_mut() {
            let m = r.abs();
            if m >= 1.0 {
                *r = r.scale(1.0 / (m * m)); // 1 / r̄
            }
            let m = r.abs();
            if m > REPAIRED_ROOT_MAX {
                *r = r.scale(REPAIRED_ROOT_MAX / m);
            }
        }
        theta_from_roots(&roots[..q], &mut repaired[..q]);
        if is_invertible(&repaired[..q]) {
            theta.copy_from_slice(&repaired[..q]);
            return Repair::Reflected;
        }
        let max = roots_max_modulus(theta);
        if max.is_finite() && max > 0.0 {
            let rho = REPAIRED_ROOT_MAX / max;
            let mut shrunk = [0.0; MAX_MA_ORDER];
            let mut f = 1.0;
            for j in 0..q {
                f *= rho;
                shrunk[j] = theta[j] * f;
            }
            if is_invertible(&shrunk[..q]) {
                theta.copy_from_slice(&shrunk[..q]);
                return Repair::Shrunk;
            }
        }
    }
    theta.fill(0.0);
    Repair::Zeroed
}

/// Largest root modulus of the reciprocal polynomial of θ.
fn roots_max_modulus(theta: &[f64]) -> f64 {
    let mut roots = [C::ZERO; MAX_MA_ORDER];
    let q = theta.len();
    if reciprocal_roots(theta, &mut roots[..q]) {
        roots[..q].iter().map(|r| r.abs()).fold(0.0, f64::max)
    } else {
        f64::NAN
    }
}

/// θ from the roots of x^q − Σθ_j x^{q−j}: expand Π(x − r_i) and negate.
fn theta_from_roots(roots: &[C], theta: &mut [f64]) {
    let q = roots.len();
    let mut c = [C::ZERO; MAX_MA_ORDER + 1];
    c[0] = C::ONE;
    for (n, &r) in roots.iter().enumerate() {
        for j in (1..=n + 1).rev() {
            c[j] = c[j].sub(r.mul(c[j - 1]));
        }
    }
    for j in 1..=q {
        theta[j - 1] = -c[j].re;
    }
}

/// Roots of x^q − θ_1 x^{q−1} − … − θ_q by the Aberth–Ehrlich iteration (q ≤ 8, a rare
/// path: only when the invertibility test fails). Returns false if it did not converge.
fn reciprocal_roots(theta: &[f64], roots: &mut [C]) -> bool {
    let q = theta.len();
    // Monic coefficients, highest power first: 1, −θ_1, …, −θ_q.
    let mut c = [0.0f64; MAX_MA_ORDER + 1];
    c[0] = 1.0;
    for j in 1..=q {
        c[j] = -theta[j - 1];
    }
    let coef = &c[..=q];
    if q == 1 {
        roots[0] = C::new(theta[0], 0.0);
        return true;
    }
    // Initial guesses on a circle of the Cauchy bound's radius, off the real axis.
    let radius = 1.0 + theta.iter().fold(0.0f64, |m, t| m.max(t.abs()));
    for (k, r) in roots.iter_mut().enumerate() {
        let ang = std::f64::consts::TAU * k as f64 / q as f64 + 0.4;
        *r = C::new(radius * ang.cos(), radius * ang.sin());
    }
    for _ in 0..500 {
        let mut worst = 0.0f64;
        for k in 0..q {
            let z = roots[k];
            let (p, dp) = horner(coef, z);
            if p.abs() == 0.0 {
                continue;
            }
            let ratio = p.div(dp);
            let mut s = C::ZERO;
            for (j, &zj) in roots.iter().enumerate() {
                if j != k {
                    s = s.add(C::ONE.div(z.sub(zj)));
                }
            }
            let w = ratio.div(C::ONE.sub(ratio.mul(s)));
            if !(w.re.is_finite() && w.im.is_finite()) {
                return false;
            }
            roots[k] = z.sub(w);
            worst = worst.max(w.abs() / (1.0 + z.abs()));
        }
        if worst < 1e-15 {
            break;
        }
    }
    // Conjugate pairs come out as pairs; snap near-real roots onto the axis.
    for r in roots.iter_mut() {
        if r.im.abs() < 1e-12 * (1.0 + r.re.abs()) {
            r.im = 0.0;
        }
    }
    roots.iter().all(|r| r.re.is_finite() && r.im.is_finite())
}

/// Value and derivative of a real polynomial (highest power first) at complex z.
fn horner(coef: &[f64], z: C) -> (C, C) {
    let mut p = C::new(coef[0], 0.0);
    let mut dp = C::ZERO;
    for &a in &coef[1..] {
        dp = dp.mul(z).add(p);
        p = p.mul(z).add(C::new(a, 0.0));
    }
    (p, dp)
}

/// Minimal complex arithmetic for the root finder (no dependency for ten lines).
#[derive(Debug, Clone, Copy, PartialEq)]
struct C {
    re: f64,
    im: f64,
}

impl C {
    const ZERO: C = C { re: 0.0, im: 0.0 };
    const ONE: C = C { re: 1.0, im: 0.0 };
    fn new(re: f64, im: f64) -> C {
        C { re, im }
    }
    fn add(self, o: C) -> C {
        C::new(self.re + o.re, self.im + o.im)
    }
    fn sub(self, o: C) -> C {
        C::new(self.re - o.re, self.im - o.im)
    }
    fn mul(self, o: C) -> C {
        C::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
    fn div(self, o: C) -> C {
        let d = o.re * o.re + o.im * o.im;
        C::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
    fn scale(self, s: f64) -> C {
        C::new(self.re * s, self.im * s)
    }
    fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_pitch_n400_is_not_invertible_and_is_repaired() {
        // Pitch, N = 400, 3rd difference, MA(2): θ = (1.1610, −0.1557). θ(B) has roots
        // B ≈ 0.9938 and B ≈ 6.46; the first is inside the unit circle.
        let mut th = [1.1610, -0.1557];
        assert!(!is_invertible(&th));
        assert_eq!(repair_invertibility(&mut th), Repair::Reflected);
        assert!(is_invertible(&th));
        // Reflection maps x ≈ 1.00627 to 1/1.00627 ≈ 0.99377 and keeps x ≈ 0.15473:
        // θ_1 = sum of roots, θ_2 = −product.
        let disc = (1.1610f64 * 1.1610 - 4.0 * 0.1557).sqrt();
        let (big, small) = ((1.1610 + disc) / 2.0, (1.1610 - disc) / 2.0);
        assert!(big > 1.0 && big < 1.01 && 1.0 / big > 0.99);
        assert!((th[0] - (1.0 / big + small)).abs() < 1e-9, "{th:?}");
        assert!((th[1] + small / big).abs() < 1e-9, "{th:?}");
    }

    #[test]
    fn the_other_paper_estimates_are_invertible() {
        for th in [
            &[1.2144, -0.2163][..],
            &[1.5618, -0.6046],
            &[1.6383, -0.6745],
            &[1.3046, -0.4941],
            &[1.6124, -0.6423],
            &[1.6397, -0.8379, 0.1728],
        ] {
            assert!(is_invertible(th), "{th:?}");
        }
    }

    #[test]
    fn unit_root_and_nan_are_repaired() {
        let mut th = [1.0];
        assert!(!is_invertible(&th));
        assert_eq!(repair_invertibility(&mut th), Repair::Reflected);
        assert!((th[0] - REPAIRED_ROOT_MAX).abs() < 1e-12);
        let mut th = [f64::NAN, 0.3];
        assert_eq!(repair_invertibility(&mut th), Repair::Zeroed);
        assert_eq!(th, [0.0, 0.0]);
    }
}
