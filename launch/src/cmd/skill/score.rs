//! Accumulated errors of one (model, channel, horizon) against the noise-free truth.

use serde::Serialize;

#[derive(Debug, Clone, Copy, Default)]
pub struct Score {
    n: u64,
    n_rate: u64,
    se_angle: f64,
    se_rate: f64,
    se_accel: f64,
    in95: u64,
    in50: u64,
    fallback: u64,
}

impl Score {
    /// `e_angle` is already wrapped for circular channels; derivative errors may be NaN
    /// (channels without derivatives) and are then skipped.
    pub fn add(
        &mut self,
        e_angle: f64,
        e_rate: f64,
        e_accel: f64,
        half95: f64,
        half50: f64,
        fallback: bool,
    ) {
        self.n += 1;
        self.se_angle += e_angle * e_angle;
        if e_rate.is_finite() && e_accel.is_finite() {
            self.n_rate += 1;
            self.se_rate += e_rate * e_rate;
            self.se_accel += e_accel * e_accel;
        }
        self.in95 += u64::from(e_angle.abs() <= half95);
        self.in50 += u64::from(e_angle.abs() <= half50);
        self.fallback += u64::from(fallback);
    }

    pub fn row(&self, model: &str, channel: &str, horizon_s: f64, limit: [f64; 3]) -> Row {
        // No scored outcome (e.g. a model still warming up): every figure is NaN, not 0.
        let n = if self.n > 0 { self.n as f64 } else { f64::NAN };
        let nr = self.n_rate.max(1) as f64;
        let rmse = [
            (self.se_angle / n).sqrt(),
            if self.n_rate > 0 {
                (self.se_rate / nr).sqrt()
            } else {
                f64::NAN
            },
            if self.n_rate > 0 {
                (self.se_accel / nr).sqrt()
            } else {
                f64::NAN
            },
        ];
        Row {
            model: model.to_string(),
            channel: channel.to_string(),
            horizon_s,
            samples: self.n,
            rmse,
            limit,
            ratio: [rmse[0] / limit[0], rmse[1] / limit[1], rmse[2] / limit[2]],
            cover95: self.in95 as f64 / n,
            cover50: self.in50 as f64 / n,
            fallback: self.fallback as f64 / n,
            joint_limit: None,
            joint_ratio: None,
        }
    }
}

/// One line of the result: RMSE of angle, rate, acceleration (deg, deg/s, deg/s²), the
/// Wiener limit of each, their ratio, the coverage of the 95 % and 50 % limits and the
/// share of predictions made by the model's fallback.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub model: String,
    pub channel: String,
    pub horizon_s: f64,
    pub samples: u64,
    pub rmse: [f64; 3],
    pub limit: [f64; 3],
    pub ratio: [f64; 3],
    pub cover95: f64,
    pub cover50: f64,
    pub fallback: f64,
    /// With `--joint-limit`: the joint limit of angle, rate and acceleration (the best
    /// linear predictor from every channel's noisy past) and the ratios to it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_limit: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_ratio: Option<[f64; 3]>,
}

impl Row {
    /// Adds the joint limit and the ratios to it.
    pub fn with_joint(mut self, limit: [f64; 3]) -> Self {
        self.joint_ratio = Some([
            self.rmse[0] / limit[0],
            self.rmse[1] / limit[1],
            self.rmse[2] / limit[2],
        ]);
        self.joint_limit = Some(limit);
        self
    }
}
