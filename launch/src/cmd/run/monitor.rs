//! The launcher's view of a running pipeline: heartbeats (liveness, counters, latency)
//! and predictions (the live status line).

use serde::Serialize;
use swellcast_wire::{model_kind, quality, Heartbeat, PredictionSet, Role};

/// One status line's figures.
#[derive(Debug, Default, Serialize)]
pub struct Status {
    pub uptime_s: f64,
    pub frames_per_s: f64,
    pub frames: u64,
    pub channels: Vec<ChannelStatus>,
    pub latency_p50_us: f64,
    pub latency_p99_us: f64,
    pub latency_max_us: f64,
    pub latency_samples: u64,
    pub stale: u64,
    pub restarts: u64,
    pub end_of_stream: bool,
}

#[derive(Debug, Default, Serialize, Clone)]
pub struct ChannelStatus {
    pub name: String,
    /// `direct` or `paper`.
    pub model: &'static str,
    pub angle: f64,
    /// The prediction at the horizon nearest 0.5 s.
    pub horizon_s: f64,
    pub predicted: f64,
    /// That prediction's sd (√V(l) for the paper model, the out-of-sample error sd for
    /// the direct model): its 95 % limits are ± 1.96·sd.
    pub sd: f64,
    /// Paper: σ_a (eq. 10). Direct: its one-step out-of-sample error sd, the counterpart
    /// of the innovation sd (`ChannelForecast::sigma_a`); null before an estimate.
    pub sigma_a: f64,
    /// Reliability horizon, s (issue 5): the longest horizon whose 95 % half-width stays
    /// within the configured tolerance (`[model] tolerance_deg`).
    pub reliable_s: f64,
    /// Still warming up (no rows in `swellcast record` yet).
    pub warming_up: bool,
}

#[derive(Default)]
pub struct Monitor {
    pub frames: u64,
    frames_at_last_line: u64,
    pub last: Option<Box<PredictionSet>>,
    pub pointing: Option<Heartbeat>,
    pub predictor: Option<Heartbeat>,
    pub end_of_stream: bool,
}

impl Monitor {
    pub fn on_prediction(&mut self, p: &PredictionSet) {
        if p.is_end_of_stream() {
            self.end_of_stream = true;
            return;
        }
        self.frames += 1;
        match &mut self.last {
            Some(b) => **b = *p,
            None => self.last = Some(Box::new(*p)),
        }
    }

    pub fn on_heartbeat(&mut self, h: &Heartbeat) {
        match Role::from_wire(h.role) {
            Some(Role::Pointing) => self.pointing = Some(*h),
            Some(Role::Predictor) => self.predictor = Some(*h),
            _ => {}
        }
    }

    /// The figures since the last call, `elapsed_s` apart.
    pub fn status(&mut self, uptime_s: f64, elapsed_s: f64, restarts: u64) -> Status {
        let df = self.frames - self.frames_at_last_line;
        self.frames_at_last_line = self.frames;
        let mut s = Status {
            uptime_s,
            frames_per_s: if elapsed_s > 0.0 {
                df as f64 / elapsed_s
            } else {
                0.0
            },
            frames: self.frames,
            restarts,
            end_of_stream: self.end_of_stream,
            ..Default::default()
        };
        if let Some(p) = &self.last {
            for c in 0..(p.channel_count as usize).min(swellcast_wire::MAX_CHANNELS) {
                let ch = &p.channels[c];
                let hs =
                    &ch.horizons[..(p.horizon_count as usize).min(swellcast_wire::MAX_HORIZONS)];
                let best = hs.iter().min_by(|a, b| {
                    (a.horizon_s - 0.5)
                        .abs()
                        .total_cmp(&(b.horizon_s - 0.5).abs())
                });
                s.channels.push(ChannelStatus {
                    name: p.name(c).to_string(),
                    model: match ch.model {
                        model_kind::DIRECT => "direct",
                        model_kind::PAPER => "paper",
                        _ => "?",
                    },
                    angle: ch.z,
                    horizon_s: best.map(|h| h.horizon_s).unwrap_or(f64::NAN),
                    predicted: best.map(|h| h.angle).unwrap_or(f64::NAN),
                    sd: best.map(|h| h.sd).unwrap_or(f64::NAN),
                    sigma_a: ch.sigma_a,
                    reliable_s: ch.reliable_s,
                    warming_up: ch.quality & quality::WARMING_UP != 0,
                });
            }
        }
        if let Some(h) = &self.pointing {
            s.latency_p50_us = h.latency_p50_ns as f64 / 1e3;
            s.latency_p99_us = h.latency_p99_ns as f64 / 1e3;
            s.latency_max_us = h.latency_max_ns as f64 / 1e3;
            s.latency_samples = h.latency_count;
        }
        if let Some(h) = &self.predictor {
            s.stale = h.stale;
        }
        s
    }
}

impl Status {
    /// The human status line.
    pub fn line(&self) -> String {
        let mut out = format!("{:6.1}s {:5.1} fr/s", self.uptime_s, self.frames_per_s);
        for c in &self.channels {
            if c.warming_up {
                // no limits yet (their sd is infinite until the model has an estimate)
                out.push_str(&format!(" | {} {:.3} (warming up)", c.name, c.angle));
                continue;
            }
            out.push_str(&format!(
                " | {} {:.3}→{:.3}±{:.3}@{}s σa {:.2e} rel {:.2}s",
                c.name,
                c.angle,
                c.predicted,
                1.96 * c.sd,
                // A horizon is a whole number of samples (12 × 0.05 s prints as
                // 0.6000000000000001 s): to the microsecond.
                (c.horizon_s * 1e6).round() / 1e6,
                c.sigma_a,
                c.reliable_s,
            ));
        }
        if self.latency_samples > 0 {
            out.push_str(&format!(
                " | e2e p50 {:.0}µs p99 {:.0}µs",
                self.latency_p50_us, self.latency_p99_us
            ));
        } else {
            // the pointing measures from 5 s into the stream (the start-up transient)
            out.push_str(" | e2e not yet measured");
        }
        out.push_str(&format!(
            " | stale {} | restarts {}",
            self.stale, self.restarts
        ));
        if self.end_of_stream {
            out.push_str(" | end of stream");
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warming_up_channels_show_the_angle_without_infinite_limits() {
        let ch = |name: &str, warming_up: bool| ChannelStatus {
            name: name.into(),
            model: "direct",
            angle: 1.25,
            horizon_s: 0.5,
            predicted: 1.5,
            sd: if warming_up { f64::INFINITY } else { 0.01 },
            sigma_a: if warming_up { f64::INFINITY } else { 0.002 },
            reliable_s: 0.0,
            warming_up,
        };
        let s = Status {
            channels: vec![ch("roll", true), ch("pitch", false)],
            ..Default::default()
        };
        let line = s.line();
        assert!(line.contains("| roll 1.250 (warming up)"), "{line}");
        assert!(line.contains("| pitch 1.250→1.500±0.020@0.5s"), "{line}");
        assert!(!line.contains("inf"), "{line}");
    }

    #[test]
    fn a_horizon_of_whole_samples_prints_short() {
        let s = Status {
            channels: vec![ChannelStatus {
                name: "roll".into(),
                model: "direct",
                angle: 1.0,
                horizon_s: 12.0 * 0.05,
                predicted: 1.0,
                sd: 0.01,
                sigma_a: 0.002,
                reliable_s: 1.0,
                warming_up: false,
            }],
            ..Default::default()
        };
        let line = s.line();
        assert!(line.contains("@0.6s"), "{line}");
    }
}
