//! Workspace build tasks.
fn main() {}
