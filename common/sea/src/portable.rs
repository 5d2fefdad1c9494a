//! Portable elementary functions and the Gaussian transform.
//!
//! *Why*: the generator promises the same bytes for the same seed on every machine.
//! `f64::exp`, `ln`, `sin`, `cos` call the platform's libm, whose last-bit rounding differs
//! between C libraries and versions. These versions use only `+ − × ÷` and `sqrt`, which
//! IEEE 754 rounds correctly everywhere, in a fixed evaluation order (Rust never contracts
//! `a * b + c` into an FMA on its own), so they give identical results on every platform.
//! They are accurate to a few ulps, which is far beyond what the simulator needs.

use rand_chacha::rand_core::Rng;
use rand_chacha::ChaCha20Rng;

const LN2_HI: f64 = 6.931_471_803_691_238e-1;
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
const LN2: f64 = std::f64::consts::LN_2;
// π/2 in three parts with trailing zero bits (fdlibm's pio2_1, pio2_2, pio2_3t-style),
// so n·PIO2_1 and n·PIO2_2 are exact for |n| < 2²⁰.
const PIO2_1: f64 = 1.570_796_326_734_125_6;
const PIO2_2: f64 = 6.077_100_506_303_966e-11;
const PIO2_3: f64 = 2.022_266_248_795_950_6e-21;
const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;

/// Natural logarithm of a positive finite `x` (NaN otherwise).
///
/// x = m·2^e with m ∈ [√½, √2); ln m = 2·atanh(y), y = (m−1)/(m+1), |y| ≤ 0.1716.
pub fn ln(x: f64) -> f64 {
    if x.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) || !x.is_finite() {
        return f64::NAN;
    }
    let (mut m, mut e) = frexp(x);
    if m > std::f64::consts::SQRT_2 {
        m *= 0.5;
        e += 1;
    }
    let y = (m - 1.0) / (m + 1.0);
    let y2 = y * y;
    // atanh series: y (1 + y²/3 + y⁴/5 + …); 12 terms reach 1e-19 at |y| = 0.1716.
    let mut s = 0.0;
    let mut k = 23.0;
    while k > 0.0 {
        s = 1.0 / k + y2 * s;
        k -= 2.0;
    }
    let e = e as f64;
    e * LN2_HI + (2.0 * y * s + e * LN2_LO)
}

/// Splits a positive normal or subnormal `x` into m ∈ [1, 2) and e with x = m·2^e.
fn frexp(x: f64) -> (f64, i32) {
    let mut bits = x.to_bits();
    let mut shift = 0;
    if (bits >> 52) & 0x7ff == 0 {
        // subnormal: scale up by 2^64 first
        bits = (x * f64::from_bits(0x43f0_0000_0000_0000)).to_bits();
        shift = 64;
    }
    let e = ((bits >> 52) & 0x7ff) as i32 - 1023 - shift;
    let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    (m, e)
}

/// 2^k for integer k in the normal range (0 below it, ∞ above it).
fn pow2i(k: i64) -> f64 {
    if k < -1022 {
        // split to reach subnormals
        return pow2i(k + 60) * f64::from_bits(((1023 - 60) as u64) << 52);
    }
    if k > 1023 {
        return f64::INFINITY;
    }
    f64::from_bits(((k + 1023) as u64) << 52)
}

/// e^x. x = k·ln2 + r with |r| ≤ ln2/2; e^r by its Taylor series (degree 17).
pub fn exp(x: f64) -> f64 {
    if x.is_nan() {
        return x;
    }
    if x > 709.78 {
        return f64::INFINITY;
    }
    if x < -745.2 {
        return 0.0;
    }
    let k = (x / LN2).round();
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let mut s = 1.0;
    let mut n = 17.0;
    while n > 0.0 {
        s = 1.0 + r * s / n;
        n -= 1.0;
    }
    s * pow2i(k as i64)
}

/// x^y for x > 0, via `exp(y·ln x)`.
pub fn powf(x: f64, y: f64) -> f64 {
    exp(y * ln(x))
}

/// (sin x, cos x). Cody–Waite reduction by π/2 (accurate for |x| below ~1e6, far more than
/// the lags × frequencies used here), then Taylor series on [−π/4, π/4].
pub fn sin_cos(x: f64) -> (f64, f64) {
    if !x.is_finite() {
        return (f64::NAN, f64::NAN);
    }
    let n = (x * FRAC_2_PI).round();
    let r = ((x - n * PIO2_1) - n * PIO2_2) - n * PIO2_3;
    let r2 = r * r;
    // sin r = r (1 − r²/(2·3) (1 − r²/(4·5) (…))), cos r = 1 − r²/(1·2) (1 − r²/(3·4) (…))
    let mut s = 1.0;
    let mut c = 1.0;
    let mut k = 22.0;
    while k >= 2.0 {
        s = 1.0 - r2 / (k * (k + 1.0)) * s;
        c = 1.0 - r2 / ((k - 1.0) * k) * c;
        k -= 2.0;
    }
    let s = r * s;
    match (n as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// cos x (see [`sin_cos`]).
pub fn cos(x: f64) -> f64 {
    sin_cos(x).1
}

/// Source of standard normal deviates from ChaCha20: Marsaglia's polar method, which
/// needs only `sqrt` and our portable [`ln`], so the stream is bit-identical everywhere.
pub struct Gaussian {
    rng: ChaCha20Rng,
    spare: Option<f64>,
}

impl Gaussian {
    /// `stream` separates independent sources built from the same seed (one per latent
    /// process, one for measurement noise), so adding a channel does not shift the others.
    pub fn new(seed: u64, stream: u64) -> Self {
        use rand_chacha::rand_core::SeedableRng;
        let mut rng = ChaCha20Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        Gaussian { rng, spare: None }
    }

    /// Uniform on (−1, 1) from the top 53 bits.
    fn uniform_pm1(&mut self) -> f64 {
        let u = (self.rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        2.0 * u - 1.0
    }

    /// One N(0, 1) deviate.
    pub fn sample(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        loop {
            let u = self.uniform_pm1();
            let v = self.uniform_pm1();
            let s = u * u + v * v;
            if s > 0.0 && s < 1.0 {
                let f = (-2.0 * ln(s) / s).sqrt();
                self.spare = Some(v * f);
                return u * f;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elementary_functions_match_libm_to_a_few_ulps() {
        let mut x = 1e-300;
        while x < 1e300 {
            let rel = (ln(x) - x.ln()).abs() / x.ln().abs().max(1e-300);
            assert!(
                rel < 4e-16 || (ln(x) - x.ln()).abs() < 4e-16,
                "ln {x}: {} vs {}",
                ln(x),
                x.ln()
            );
            x *= 1.37;
        }
        for i in -7000..7000 {
            let x = i as f64 * 0.1013;
            let e = exp(x);
            assert!((e - x.exp()).abs() <= 4e-16 * x.exp(), "exp {x}");
        }
        for i in -20000..20000 {
            let x = i as f64 * 0.0377;
            let (s, c) = sin_cos(x);
            assert!((s - x.sin()).abs() < 1e-15, "sin {x}");
            assert!((c - x.cos()).abs() < 1e-15, "cos {x}");
        }
        assert!((powf(2.5, 3.3) - 2.5f64.powf(3.3)).abs() < 1e-14);
    }

    #[test]
    fn gaussian_has_unit_variance_and_is_reproducible() {
        let mut g = Gaussian::new(7, 0);
        let n = 200_000;
        let (mut m, mut v) = (0.0, 0.0);
        for _ in 0..n {
            let z = g.sample();
            m += z;
            v += z * z;
        }
        m /= n as f64;
        v = v / n as f64 - m * m;
        // 5σ bounds: se(mean) = 1/√n, se(var) = √(2/n)
        assert!(m.abs() < 5.0 / (n as f64).sqrt(), "mean {m}");
        assert!((v - 1.0).abs() < 5.0 * (2.0 / n as f64).sqrt(), "var {v}");
        let mut a = Gaussian::new(7, 3);
        let mut b = Gaussian::new(7, 3);
        for _ in 0..1000 {
            assert_eq!(a.sample().to_bits(), b.sample().to_bits());
        }
    }
}
