//! Virtual bond graphs of multi-robot formations (being written).
