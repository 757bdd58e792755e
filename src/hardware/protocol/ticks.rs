//! Tick arithmetic (`docs/protocol.md`, "Ticks and wrap-around"): the controller's tick counter
//! is a `u32` that runs from the controller's start across sessions and wraps from `0xFFFF_FFFF`
//! to 1, skipping 0 (0 means "no tick": the hello, config and bye carry it, and `applied_tick` is
//! 0 before the first applied command). Ticks are compared in serial-number arithmetic
//! (RFC 1982): `b` is newer than `a` when it is less than 2^31 ticks ahead.

/// The tick after `t`: `t + 1`, and 1 after `0xFFFF_FFFF` (0 is skipped).
pub fn next_tick(t: u32) -> u32 {
    t.wrapping_add(1).max(1)
}

/// Ticks from `from` to `to` (positive if `to` is newer), counted in serial-number arithmetic
/// with 0 skipped: `tick_delta(0xFFFF_FFFF, 1) == 1`, `tick_delta(5, 3) == -2`.
pub fn tick_delta(from: u32, to: u32) -> i64 {
    let d = to.wrapping_sub(from) as i32 as i64;
    if d > 0 && to < from {
        d - 1
    } else if d < 0 && to > from {
        d + 1
    } else {
        d
    }
}

/// Whether `to` is newer than `from` (strictly).
pub fn is_newer(from: u32, to: u32) -> bool {
    tick_delta(from, to) > 0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_skips_zero_and_counts_one_step() {
        assert_eq!(next_tick(u32::MAX), 1);
        assert_eq!(next_tick(0), 1);
        assert_eq!(next_tick(41), 42);
        assert_eq!(tick_delta(u32::MAX, 1), 1);
        assert_eq!(tick_delta(1, u32::MAX), -1);
        assert_eq!(tick_delta(u32::MAX - 2, 3), 5);
        assert_eq!(tick_delta(7, 7), 0);
        assert_eq!(tick_delta(5, 3), -2);
        assert!(is_newer(u32::MAX, 1));
        assert!(!is_newer(1, u32::MAX));
        // Walking across the wrap, every step is +1.
        let mut t = u32::MAX - 3;
        for _ in 0..8 {
            let n = next_tick(t);
            assert_eq!(tick_delta(t, n), 1, "{t} -> {n}");
            t = n;
        }
    }
}
