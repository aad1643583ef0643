//! tests
mod sim;

fn main() {}
