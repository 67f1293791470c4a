//! Property tests across the expression engine.
