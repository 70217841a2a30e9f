//! The instrumented event-driven simulator (being written).
