//! Differencing W = Δᵖz (§2) and the unwrapping of circular channels.
//!
//! Heading and yaw wrap at 360°, so a raw Δ³ across the wrap would be a ±360° spike.
//! The model works on the unwrapped angle (each step taken as the shortest turn, i.e.
//! assuming less than 180° of heading change per sample) and wraps only its outputs.

/// The coefficients c_i of 1 − (1 − B)ᵖ = Σ_{i=1..p} c_i Bⁱ (notes §4): the ARIMA
/// forecast recursion ẑ_K(l) = Σ c_i ẑ_K(l − i) − … (eqs. 12, 13 generalised).
/// p = 1: (1); p = 2: (2, −1); p = 3: (3, −3, 1). Unused entries are 0.
pub fn diff_coefficients(p: usize) -> [f64; 3] {
    match p {
        1 => [1.0, 0.0, 0.0],
        2 => [2.0, -1.0, 0.0],
        3 => [3.0, -3.0, 1.0],
        _ => [0.0; 3],
    }
}

/// Wraps an angle in degrees into [0, 360).
pub fn wrap_360(deg: f64) -> f64 {
    let w = deg.rem_euclid(360.0);
    // rem_euclid can return 360.0 for tiny negative inputs through rounding.
    if w >= 360.0 {
        0.0
    } else {
        w
    }
}

/// Wraps an angle difference into [−180, 180).
fn wrap_180(deg: f64) -> f64 {
    (deg + 180.0).rem_euclid(360.0) - 180.0
}

/// Turns a wrapped heading stream into a continuous one; a no-op for linear channels.
#[derive(Debug, Clone, Copy)]
pub struct Unwrapper {
    circular: bool,
    last_raw: f64,
    last_unwrapped: f64,
    started: bool,
}

impl Unwrapper {
    pub fn new(circular: bool) -> Self {
        Unwrapper {
            circular,
            last_raw: 0.0,
            last_unwrapped: 0.0,
            started: false,
        }
    }

    /// The unwrapped value of the next sample (finite input assumed).
    pub fn unwrap(&mut self, raw: f64) -> f64 {
        if !self.circular {
            return raw;
        }
        let z = if self.started {
            self.last_unwrapped + wrap_180(raw - self.last_raw)
        } else {
            self.started = true;
            wrap_360(raw)
        };
        self.last_raw = raw;
        self.last_unwrapped = z;
        z
    }
}

/// Streaming p-th difference: push z_k, get W_k = Δᵖz_k once p + 1 samples are in.
#[derive(Debug, Clone, Copy)]
pub struct Differencer {
    p: usize,
    /// z_k, z_{k−1}, …, z_{k−p} (newest first).
    hist: [f64; 4],
    seen: usize,
}

impl Differencer {
    pub fn new(p: usize) -> Self {
        Differencer {
            p: p.min(3),
            hist: [0.0; 4],
            seen: 0,
        }
    }

    /// Pushes z_k; returns W_k = Δᵖz_k = z_k − Σ c_i z_{k−i}, or `None` while filling.
    pub fn push(&mut self, z: f64) -> Option<f64> {
        self.hist.copy_within(0..3, 1);
        self.hist[0] = z;
        self.seen = self.seen.saturating_add(1);
        if self.seen <= self.p {
            return None;
        }
        let c = diff_coefficients(self.p);
        let mut w = self.hist[0];
        for (ci, z) in c.iter().zip(&self.hist[1..]).take(self.p) {
            w -= ci * z;
        }
        Some(w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn third_difference_of_a_cubic_is_constant() {
        let mut d = Differencer::new(3);
        let out: Vec<_> = (0..8).filter_map(|k| d.push((k as f64).powi(3))).collect();
        assert_eq!(out.len(), 5);
        assert!(out.iter().all(|&w| (w - 6.0).abs() < 1e-12), "{out:?}");
    }

    #[test]
    fn unwrap_crosses_north_both_ways() {
        let mut u = Unwrapper::new(true);
        let z: Vec<_> = [358.0, 359.5, 1.0, 2.0, 359.0]
            .iter()
            .map(|&r| u.unwrap(r))
            .collect();
        assert_eq!(z, vec![358.0, 359.5, 361.0, 362.0, 359.0]);
        assert_eq!(wrap_360(361.0), 1.0);
        assert_eq!(wrap_360(-1e-20), 0.0);
    }
}
