//! The analytic bounds (being written).
