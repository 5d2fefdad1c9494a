//! Channel names in fixed NUL-padded byte arrays.

use crate::limits::NAME_LEN;

/// Encodes `s` (truncated at a char boundary to `NAME_LEN` bytes).
pub fn encode(s: &str) -> [u8; NAME_LEN] {
    let mut out = [0u8; NAME_LEN];
    let mut end = s.len().min(NAME_LEN);
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    out[..end].copy_from_slice(&s.as_bytes()[..end]);
    out
}

/// Decodes a name written by [`encode`]; "" if it is not UTF-8.
pub fn decode(b: &[u8; NAME_LEN]) -> &str {
    let len = b.iter().position(|&c| c == 0).unwrap_or(NAME_LEN);
    core::str::from_utf8(&b[..len]).unwrap_or("")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_truncation() {
        assert_eq!(decode(&encode("roll")), "roll");
        assert_eq!(decode(&encode("")), "");
        let long = "a_very_long_channel_name";
        assert_eq!(decode(&encode(long)), &long[..NAME_LEN]);
        // multi-byte char straddling the limit is dropped whole
        let s = "aaaaaaaaaaaaaaaé";
        assert_eq!(decode(&encode(s)), "aaaaaaaaaaaaaaa");
    }
}
