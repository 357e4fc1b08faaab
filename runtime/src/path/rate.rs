//! The error rate e′ (8) = Δe/Δt, optionally low-pass filtered.

/// Estimates e′ = Δe/Δt (8) from successive errors.
///
/// With a time constant τ > 0 the raw difference quotient goes through a
/// first-order low-pass, y ← y + α·(raw − y) with α = Δt / (τ + Δt), which
/// tames the quantisation of odometry (a P3-DX reports whole position
/// units every 100 ms). The first sample gives 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorRate {
    last: Option<f32>,
    value: f32,
    tau_s: f32,
}

impl Default for ErrorRate {
    fn default() -> Self {
        Self::new()
    }
}

impl ErrorRate {
    /// The plain difference quotient.
    pub const fn new() -> Self {
        Self::with_low_pass(0.0)
    }

    /// Filtered with time constant `tau_s` seconds (0 disables the filter).
    pub const fn with_low_pass(tau_s: f32) -> Self {
        Self {
            last: None,
            value: 0.0,
            tau_s,
        }
    }

    /// The latest estimate, mm/s.
    pub const fn value(&self) -> f32 {
        self.value
    }

    /// Forgets the history.
    pub fn reset(&mut self) {
        self.last = None;
        self.value = 0.0;
    }

    /// Takes `e_before` (mm) as the last error instead of the one given,
    /// when there is one: the error the last point has against the
    /// segment a polyline follower has just moved on to, so that e′ is not
    /// the jump from one segment's error to the next one's.
    pub fn rebase(&mut self, e_before: f32) {
        if self.last.is_some() {
            self.last = Some(e_before);
        }
    }

    /// Takes a new error `e` (mm) measured `dt_s` seconds after the last;
    /// returns e′ in mm/s. A non-positive `dt_s` leaves the estimate as is.
    pub fn update(&mut self, e: f32, dt_s: f32) -> f32 {
        let Some(last) = self.last.replace(e) else {
            return self.value;
        };
        if dt_s <= 0.0 {
            return self.value;
        }
        let raw = (e - last) / dt_s;
        self.value = if self.tau_s > 0.0 {
            let alpha = dt_s / (self.tau_s + dt_s);
            self.value + alpha * (raw - self.value)
        } else {
            raw
        };
        self.value
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn difference_quotient_by_hand() {
        let mut r = ErrorRate::new();
        assert_eq!(r.update(10.0, 0.1), 0.0, "first sample");
        // (30 − 10) / 0.1 = 200 mm/s.
        assert!((r.update(30.0, 0.1) - 200.0).abs() < 1e-3);
        // (25 − 30) / 0.05 = −100.
        assert!((r.update(25.0, 0.05) + 100.0).abs() < 1e-3);
        // Rebased, the next difference starts from the value given.
        let mut q = ErrorRate::new();
        q.rebase(5.0);
        assert_eq!(
            q.update(10.0, 0.1),
            0.0,
            "no history: still the first sample"
        );
        q.rebase(-10.0);
        assert!((q.update(0.0, 0.1) - 100.0).abs() < 1e-3);
        // dt = 0 keeps the estimate.
        assert!((r.update(99.0, 0.0) + 100.0).abs() < 1e-3);
        r.reset();
        assert_eq!(r.update(5.0, 0.1), 0.0);
    }

    #[test]
    fn low_pass_by_hand() {
        // τ = 0.1 s, Δt = 0.1 s → α = 0.5.
        let mut r = ErrorRate::with_low_pass(0.1);
        r.update(0.0, 0.1);
        // raw = 100 → 0 + 0.5·100 = 50.
        assert!((r.update(10.0, 0.1) - 50.0).abs() < 1e-3);
        // raw = 100 again → 50 + 0.5·50 = 75.
        assert!((r.update(20.0, 0.1) - 75.0).abs() < 1e-3);
        assert!((r.value() - 75.0).abs() < 1e-3);
    }
}
