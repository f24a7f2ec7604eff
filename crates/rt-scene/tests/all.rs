//! rt-scene's integration tests, one binary: each file below is a module of it, so
//! the crates under test are linked once, not once a file (`autotests = false` in
//! the manifest). Snapshots are named after the module path (`all__FILE__NAME.snap`).

mod bench_rays;
mod compose;
mod import;
mod motion;
mod sky;
mod uv_scenes;
