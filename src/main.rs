//! The `bondkit` command-line tool.

fn main() {}
