//! SIPs on absolute deadlines: the k-th SIP after OPEN is due at
//! `open + k·period`, however late the ticks that send them come.
//!
//! Scheduling each SIP a period after the previous one was *sent* adds the
//! lateness of every tick to the period (a 5 ms poll made 104–108 ms SIP
//! intervals); the deadlines here stay on the grid, so the intervals
//! average the period exactly.

/// The next SIP deadline, from [`next_deadline`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NextSip {
    /// When the next SIP is due, ms (on the same grid).
    pub due_ms: u32,
    /// Deadlines that passed without a SIP of their own: the SIP just sent
    /// was later than one period, and only one SIP was sent for them.
    pub missed: u32,
}

/// Where the schedule goes after the SIP due at `due_ms` is sent at
/// `now_ms` (at or after it), with a period of `period_ms` (0 is taken as
/// 1 ms).
///
/// Late by less than a period, the next SIP is due one period after
/// `due_ms`, not after `now_ms`. Late by more, the deadlines that passed
/// are skipped rather than made up in a burst: the next is the first
/// deadline of the grid after `now_ms`, and `missed` counts the skipped
/// ones. Times wrap around `u32` as the robot's clock does; a `now_ms`
/// before `due_ms` (by the wrapping difference) changes nothing.
pub fn next_deadline(due_ms: u32, period_ms: u32, now_ms: u32) -> NextSip {
    let period = u64::from(period_ms.max(1));
    let late = now_ms.wrapping_sub(due_ms);
    if late >= 1 << 31 {
        return NextSip { due_ms, missed: 0 };
    }
    let missed = u64::from(late) / period;
    // (missed + 1)·period ≤ late + period < 2^33: exact in u64, and adding
    // it modulo 2^32 keeps the wrapping clock's arithmetic.
    let step = ((missed + 1) * period) as u32;
    NextSip {
        due_ms: due_ms.wrapping_add(step),
        missed: missed as u32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn next(due: u32, period: u32, now: u32) -> (u32, u32) {
        let n = next_deadline(due, period, now);
        (n.due_ms, n.missed)
    }

    #[test]
    fn on_time_and_slightly_late_keep_the_grid() {
        // Sent exactly at its deadline: the next a period later.
        assert_eq!(next(1000, 100, 1000), (1100, 0));
        // Sent 7 ms late (a tick that came late): still 1100, not 1107.
        assert_eq!(next(1000, 100, 1007), (1100, 0));
        // Late by a hair less than a period.
        assert_eq!(next(1000, 100, 1099), (1100, 0));
    }

    #[test]
    fn later_than_a_period_skips_ahead_without_a_burst() {
        // Exactly one period late: the deadline at 1100 is due now too, and
        // the one SIP sent covers it.
        assert_eq!(next(1000, 100, 1100), (1200, 1));
        // 350 ms late: 1100, 1200 and 1300 passed; next at 1400, on the grid.
        assert_eq!(next(1000, 100, 1350), (1400, 3));
        // Iterating from the grid keeps it: every deadline is 1000 + k·100.
        let mut due = 1000;
        for now in [1003, 1105, 1290, 1301, 1777, 1800] {
            let n = next_deadline(due, 100, now);
            assert_eq!((n.due_ms - 1000) % 100, 0, "{n:?}");
            assert!(n.due_ms > now && n.due_ms - now <= 100, "{n:?}");
            due = n.due_ms;
        }
        assert_eq!(due, 1900);
    }

    #[test]
    fn the_clock_wraps_and_odd_periods_do_not_panic() {
        // Across u32::MAX: 4294967245 + 100 wraps to 49.
        assert_eq!(next(u32::MAX - 50, 100, u32::MAX - 40), (49, 0));
        assert_eq!(next(u32::MAX - 50, 100, 60), (149, 1));
        // A period of 0 is taken as 1 ms.
        assert_eq!(next(10, 0, 10), (11, 0));
        assert_eq!(next(10, 0, 15), (16, 5));
        // A period beyond half the clock: no overflow.
        assert_eq!(next(0, 3_000_000_000, 10), (3_000_000_000, 0));
        assert_eq!(next(0, u32::MAX, 5), (u32::MAX, 0));
        // Called before the deadline: nothing changes.
        assert_eq!(next(1000, 100, 990), (1000, 0));
        // The largest lateness taken as lateness, 2^31 − 1 ms.
        let late = (1u32 << 31) - 1;
        let n = next_deadline(0, 100, late);
        assert_eq!((n.missed, n.due_ms), (late / 100, (late / 100 + 1) * 100));
    }
}
