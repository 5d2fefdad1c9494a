//! The harness's sample source: one sea, or a sudden change of sea state — sea A until
//! `at`, sea B after, joined by a short raised-cosine crossfade so the angle, rate and
//! acceleration stay continuous (a real sea changes state, the ship does not jump).
//! Truth derivatives of the blend include the fade's own derivatives.

use swellcast_sea::{SeaConfig, SeaGenerator, SeaSample, Truth, MAX_CHANNELS};

/// Length of the crossfade, seconds.
pub const FADE_S: f64 = 5.0;

pub struct Source {
    a: SeaGenerator,
    b: Option<(SeaGenerator, f64)>,
    circular: [bool; MAX_CHANNELS],
    sa: SeaSample,
    sb: SeaSample,
}

/// An angle difference in [−180, 180).
pub(super) fn wrap180(x: f64) -> f64 {
    (x + 180.0).rem_euclid(360.0) - 180.0
}

impl Source {
    pub fn new(a: SeaGenerator, b: Option<(SeaGenerator, f64)>, circular: &[bool]) -> Self {
        let mut c = [false; MAX_CHANNELS];
        for (d, s) in c.iter_mut().zip(circular) {
            *d = *s;
        }
        Source {
            a,
            b,
            circular: c,
            sa: SeaSample::default(),
            sb: SeaSample::default(),
        }
    }

    /// Checks that sea B has the same channels (names and order) as sea A.
    pub fn compatible(a: &SeaConfig, b: &SeaConfig) -> Result<(), String> {
        let na: Vec<&str> = a.channels.iter().map(|c| c.name.as_str()).collect();
        let nb: Vec<&str> = b.channels.iter().map(|c| c.name.as_str()).collect();
        if na != nb {
            return Err(format!(
                "channels {nb:?} differ from the first sea's {na:?}"
            ));
        }
        if (a.dt - b.dt).abs() > 1e-12 {
            return Err(format!(
                "Δt {} s differs from the first sea's {} s",
                b.dt, a.dt
            ));
        }
        Ok(())
    }

    pub fn next(&mut self, out: &mut SeaSample) {
        self.a.next(&mut self.sa);
        let Some((gb, at)) = self.b.as_mut() else {
            *out = self.sa;
            return;
        };
        gb.next(&mut self.sb);
        let t = self.sa.t;
        let x = ((t - *at) / FADE_S).clamp(0.0, 1.0);
        let ph = std::f64::consts::PI * x;
        let inside = x > 0.0 && x < 1.0;
        let w = 0.5 * (1.0 - ph.cos());
        let k = std::f64::consts::PI / FADE_S;
        let w1 = if inside { 0.5 * k * ph.sin() } else { 0.0 };
        let w2 = if inside { 0.5 * k * k * ph.cos() } else { 0.0 };
        out.t = t;
        for i in 0..MAX_CHANNELS {
            let (ta, tb) = (self.sa.truth[i], self.sb.truth[i]);
            let diff = |p: f64, q: f64| {
                if self.circular[i] {
                    wrap180(q - p)
                } else {
                    q - p
                }
            };
            let wrap = |v: f64| {
                if self.circular[i] {
                    v.rem_euclid(360.0)
                } else {
                    v
                }
            };
            let d0 = diff(ta.angle, tb.angle);
            let d1 = tb.rate - ta.rate;
            let d2 = tb.accel - ta.accel;
            out.truth[i] = Truth {
                angle: wrap(ta.angle + w * d0),
                rate: ta.rate + w * d1 + w1 * d0,
                accel: ta.accel + w * d2 + 2.0 * w1 * d1 + w2 * d0,
            };
            let (ma, mb) = (self.sa.measured[i], self.sb.measured[i]);
            out.measured[i] = wrap(ma + w * diff(ma, mb));
        }
    }
}
