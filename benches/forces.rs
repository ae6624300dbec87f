//! Placeholder until this concern's benchmark lands.
fn main() {}
