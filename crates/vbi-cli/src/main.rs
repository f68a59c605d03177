//! The `vbi` command.
fn main() {}
