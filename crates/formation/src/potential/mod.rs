//! Harmonic potential fields on a grid (being written).
