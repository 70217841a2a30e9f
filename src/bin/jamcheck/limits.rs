//! Size estimates against their limits.

/// `x > limit`, or `x` is NaN: a size estimate past its limit.
pub fn exceeds(x: f64, limit: f64) -> bool {
    x.is_nan() || x > limit
}
