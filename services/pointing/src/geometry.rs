//! Level-frame target direction → deck-frame elevation/azimuth.
//!
//! Frames are NED-like (x bow/north, y starboard/east, z down). The deck's attitude in
//! the level frame is R = Rz(yaw)·Ry(pitch)·Rx(roll) (the INS convention), and the hull
//! deformation between the INS and the antenna base adds Rz(bow)·Rx(transverse)·Ry(mast).
//! A target at (azimuth a, elevation e) in the level frame is the unit vector
//! n = (cos e cos a, cos e sin a, −sin e); in the deck frame it is d = (R·D)ᵀ n.

use nalgebra::{Rotation3, Vector3};

/// The six attitude angles of the paper (degrees): INS and deformation.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Attitude {
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
    pub bow: f64,
    pub transverse: f64,
    pub mast: f64,
}

impl Attitude {
    /// `self + rate · dt`, channel by channel.
    pub fn advanced(&self, rate: &Attitude, dt: f64) -> Attitude {
        Attitude {
            roll: self.roll + rate.roll * dt,
            pitch: self.pitch + rate.pitch * dt,
            yaw: self.yaw + rate.yaw * dt,
            bow: self.bow + rate.bow * dt,
            transverse: self.transverse + rate.transverse * dt,
            mast: self.mast + rate.mast * dt,
        }
    }

    fn deck_to_level(&self) -> Rotation3<f64> {
        let r = |d: f64| d.to_radians();
        let ins = Rotation3::from_euler_angles(r(self.roll), r(self.pitch), r(self.yaw));
        let def = Rotation3::from_axis_angle(&Vector3::z_axis(), r(self.bow))
            * Rotation3::from_axis_angle(&Vector3::x_axis(), r(self.transverse))
            * Rotation3::from_axis_angle(&Vector3::y_axis(), r(self.mast));
        ins * def
    }
}

/// Deck-frame (elevation, azimuth) in degrees, azimuth in [0, 360).
pub fn deck_direction(att: &Attitude, target_az_deg: f64, target_el_deg: f64) -> (f64, f64) {
    let (a, e) = (target_az_deg.to_radians(), target_el_deg.to_radians());
    let n = Vector3::new(e.cos() * a.cos(), e.cos() * a.sin(), -e.sin());
    let d = att.deck_to_level().inverse() * n;
    let el = (-d.z).clamp(-1.0, 1.0).asin().to_degrees();
    let az = d.y.atan2(d.x).to_degrees().rem_euclid(360.0);
    (el, az)
}

/// Step of the numerical derivative of the pointing angles, s.
const RATE_STEP_S: f64 = 1e-3;

/// Deck-frame (elevation, azimuth) and their rates (°/s) from the predicted angles and
/// angular rates: a central difference along the predicted motion.
pub fn deck_direction_with_rates(
    att: &Attitude,
    rate: &Attitude,
    az: f64,
    el: f64,
) -> (f64, f64, f64, f64) {
    let (e0, a0) = deck_direction(att, az, el);
    let (e1, a1) = deck_direction(&att.advanced(rate, -RATE_STEP_S), az, el);
    let (e2, a2) = deck_direction(&att.advanced(rate, RATE_STEP_S), az, el);
    let da = (a2 - a1 + 540.0).rem_euclid(360.0) - 180.0;
    (
        e0,
        a0,
        (e2 - e1) / (2.0 * RATE_STEP_S),
        da / (2.0 * RATE_STEP_S),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn level_deck_sees_the_level_direction() {
        let (el, az) = deck_direction(&Attitude::default(), 30.0, 20.0);
        assert!(close(el, 20.0) && close(az, 30.0), "{el} {az}");
    }

    #[test]
    fn heading_shifts_azimuth_and_pitch_shifts_elevation_dead_ahead() {
        let att = Attitude {
            yaw: 10.0,
            ..Default::default()
        };
        let (el, az) = deck_direction(&att, 30.0, 20.0);
        assert!(close(el, 20.0) && close(az, 20.0), "{el} {az}");
        // bow up by 5°: a target dead ahead appears 5° lower on the deck
        let att = Attitude {
            pitch: 5.0,
            ..Default::default()
        };
        let (el, az) = deck_direction(&att, 0.0, 20.0);
        assert!(close(el, 15.0) && close(az, 0.0), "{el} {az}");
        // rolled 5° starboard down: a target abeam to starboard appears 5° higher
        let att = Attitude {
            roll: 5.0,
            ..Default::default()
        };
        let (el, _) = deck_direction(&att, 90.0, 20.0);
        assert!(close(el, 25.0), "{el}");
    }

    #[test]
    fn rates_follow_the_predicted_motion() {
        // dead ahead, level deck: pitching up lowers the target at the pitch rate
        let rate = Attitude {
            pitch: 1.0,
            ..Default::default()
        };
        let (_, _, el_rate, az_rate) =
            deck_direction_with_rates(&Attitude::default(), &rate, 0.0, 20.0);
        assert!((el_rate + 1.0).abs() < 1e-6, "{el_rate}");
        assert!(az_rate.abs() < 1e-6, "{az_rate}");
        // level deck turning to port at 3 °/s: the target's deck azimuth grows at 3 °/s
        let rate = Attitude {
            yaw: -3.0,
            ..Default::default()
        };
        let (_, _, el_rate, az_rate) =
            deck_direction_with_rates(&Attitude::default(), &rate, 0.0, 20.0);
        assert!((az_rate - 3.0).abs() < 1e-6, "{az_rate}");
        assert!(el_rate.abs() < 1e-6, "{el_rate}");
    }
}
