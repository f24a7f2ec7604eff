//! The end-to-end tests, one binary: each file below is a module of it, so the
//! crates under test are linked once, not once a file (`autotests = false` in the
//! manifest). Snapshots are named after the module path (`all__FILE__NAME.snap`).

mod diagnostics;
mod fuzz;
mod hostile;
mod render;
mod scene_fuzz;
mod transforms;
