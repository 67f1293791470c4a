//! RON model files (being written).
