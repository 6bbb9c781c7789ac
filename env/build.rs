//! No build step: this script exists so that cargo resolves the `[build-dependencies]` of the
//! feature union (see `Cargo.toml`).
fn main() {}
