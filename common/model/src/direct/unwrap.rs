//! Unwrapping of circular channels (yaw/heading): the model works on a continuous angle
//! so a crossing of 0°/360° is not a 360° jump; outputs are wrapped back.

/// Continuous version of a wrapped angle stream.
#[derive(Debug, Clone, Copy, Default)]
pub struct Unwrapper {
    last: Option<f64>,
}

impl Unwrapper {
    /// The unwrapped value of `z` (degrees): the representative of z mod 360 nearest the
    /// previous unwrapped value.
    pub fn unwrap(&mut self, z: f64) -> f64 {
        let u = match self.last {
            None => z,
            Some(prev) => prev + wrap_pm180(z - prev),
        };
        self.last = Some(u);
        u
    }
}

/// `x` reduced to [−180, 180).
pub fn wrap_pm180(x: f64) -> f64 {
    (x + 180.0).rem_euclid(360.0) - 180.0
}

/// `x` reduced to [0, 360).
pub fn wrap_360(x: f64) -> f64 {
    let w = x.rem_euclid(360.0);
    if w >= 360.0 {
        0.0
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_north_is_continuous() {
        let mut u = Unwrapper::default();
        let v: Vec<f64> = [358.0, 359.5, 0.5, 2.0, 1.0, 359.0]
            .iter()
            .map(|&z| u.unwrap(z))
            .collect();
        assert_eq!(v, vec![358.0, 359.5, 360.5, 362.0, 361.0, 359.0]);
        assert_eq!(wrap_360(362.0), 2.0);
        assert_eq!(wrap_360(-0.5), 359.5);
    }
}
