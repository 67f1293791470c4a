//! Laplace benchmark (being written).
fn main() {}
