//! The pointing consumer: predicted attitude → where the antenna must point in the deck
//! frame at each horizon, and the end-to-end latency of the pipeline.

pub mod geometry;
pub mod hops;
pub mod latency;

use geometry::{deck_direction_with_rates, Attitude};
use swellcast_wire::{quality, PointingSolution, PredictionSet, MAX_CHANNELS};

/// Which channel of the stream plays which role (`None`: taken as 0°).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Roles {
    pub roll: Option<usize>,
    pub pitch: Option<usize>,
    pub yaw: Option<usize>,
    pub bow: Option<usize>,
    pub transverse: Option<usize>,
    pub mast: Option<usize>,
}

impl Roles {
    /// By channel name: roll, pitch, yaw|heading, def_bow, def_transverse, def_mast.
    pub fn from_names<'a>(names: impl IntoIterator<Item = &'a str>) -> Self {
        let mut r = Roles::default();
        for (i, n) in names.into_iter().enumerate() {
            match n.to_ascii_lowercase().as_str() {
                "roll" => r.roll = Some(i),
                "pitch" => r.pitch = Some(i),
                "yaw" | "heading" => r.yaw = Some(i),
                "def_bow" | "bow" => r.bow = Some(i),
                "def_transverse" | "transverse" => r.transverse = Some(i),
                "def_mast" | "mast" => r.mast = Some(i),
                _ => {}
            }
        }
        r
    }
}

/// Fills `out` from the predictions `p` for a target at (`az`, `el`) in the level frame.
pub fn solve(p: &PredictionSet, roles: &Roles, az: f64, el: f64, out: &mut PointingSolution) {
    out.seq = p.seq;
    out.sample_time = p.sample_time;
    out.stamps = p.stamps;
    let hn = (p.horizon_count as usize).min(swellcast_wire::MAX_HORIZONS);
    out.horizon_count = hn as u16;
    let n = (p.channel_count as usize).min(MAX_CHANNELS);
    let stale = p.channels[..n]
        .iter()
        .any(|c| c.quality & (quality::STALE_PARAMS | quality::NO_PARAMS) != 0);
    out.flags = stale as u32;
    // The pointing is only as trustworthy as its least reliable input channel.
    let used = [
        roles.roll,
        roles.pitch,
        roles.yaw,
        roles.bow,
        roles.transverse,
        roles.mast,
    ];
    out.reliable_s = used
        .iter()
        .flatten()
        .filter(|&&c| c < n)
        .map(|&c| p.channels[c].reliable_s)
        .reduce(f64::min)
        .unwrap_or(0.0);
    for h in 0..hn {
        let get = |c: Option<usize>, f: fn(&swellcast_wire::HorizonForecast) -> f64| {
            c.filter(|&c| c < n)
                .map(|c| f(&p.channels[c].horizons[h]))
                .unwrap_or(0.0)
        };
        let att = Attitude {
            roll: get(roles.roll, |x| x.angle),
            pitch: get(roles.pitch, |x| x.angle),
            yaw: get(roles.yaw, |x| x.angle),
            bow: get(roles.bow, |x| x.angle),
            transverse: get(roles.transverse, |x| x.angle),
            mast: get(roles.mast, |x| x.angle),
        };
        let rate = Attitude {
            roll: get(roles.roll, |x| x.rate),
            pitch: get(roles.pitch, |x| x.rate),
            yaw: get(roles.yaw, |x| x.rate),
            bow: get(roles.bow, |x| x.rate),
            transverse: get(roles.transverse, |x| x.rate),
            mast: get(roles.mast, |x| x.rate),
        };
        let (e, a, er, ar) = deck_direction_with_rates(&att, &rate, az, el);
        out.horizon_s[h] = p
            .channels
            .first()
            .map(|c| c.horizons[h].horizon_s)
            .unwrap_or(0.0);
        out.elevation_deg[h] = e;
        out.azimuth_deg[h] = a;
        out.elevation_rate_dps[h] = er;
        out.azimuth_rate_dps[h] = ar;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swellcast_wire::ipc::zeroed;

    #[test]
    fn solves_every_horizon_from_named_channels() {
        let mut p: PredictionSet = zeroed();
        p.channel_count = 3;
        p.horizon_count = 2;
        for (i, n) in ["pitch", "roll", "yaw"].iter().enumerate() {
            p.names[i] = swellcast_wire::name::encode(n);
        }
        let roles = Roles::from_names((0..3).map(|c| p.name(c)));
        assert_eq!(
            (roles.pitch, roles.roll, roles.yaw, roles.mast),
            (Some(0), Some(1), Some(2), None)
        );
        for h in 0..2 {
            p.channels[2].horizons[h].angle = 10.0 * (h + 1) as f64; // yaw
            p.channels[2].horizons[h].horizon_s = 0.5 * (h + 1) as f64;
            p.channels[0].horizons[h].horizon_s = 0.5 * (h + 1) as f64;
        }
        let mut out: PointingSolution = zeroed();
        solve(&p, &roles, 50.0, 20.0, &mut out);
        assert_eq!(out.horizon_count, 2);
        assert!((out.azimuth_deg[0] - 40.0).abs() < 1e-9);
        assert!((out.azimuth_deg[1] - 30.0).abs() < 1e-9);
        assert!((out.elevation_deg[1] - 20.0).abs() < 1e-9);
        assert_eq!(out.horizon_s[1], 1.0);
        // The shortest reliability horizon of the channels used (no roles: 0).
        for (c, r) in [0.8, 0.45, 1.0].into_iter().enumerate() {
            p.channels[c].reliable_s = r;
        }
        solve(&p, &roles, 50.0, 20.0, &mut out);
        assert_eq!(out.reliable_s, 0.45);
        solve(&p, &Roles::default(), 50.0, 20.0, &mut out);
        assert_eq!(out.reliable_s, 0.0);
    }
}
