//! rt-optics' integration tests, one binary: each file below is a module of it, so
//! the crates under test are linked once, not once a file (`autotests = false` in
//! the manifest).

mod common;

mod compat;
mod emitters;
mod environment;
mod highlights;
mod optics;
mod rough;
mod spots;
mod textures;
mod tint;
