//! What the CLI tests share: running the `rt` binary and reading what it said.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// The `rt` binary, with a farm's task-index variables of the test's own
/// environment kept out.
pub(crate) fn rt() -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_rt"));
    for name in [
        "RT_TASK_INDEX",
        "SLURM_ARRAY_TASK_ID",
        "JOB_COMPLETION_INDEX",
        "PARALLEL_SEQ",
    ] {
        cmd.env_remove(name);
    }
    cmd
}

/// A path in the repository.
pub(crate) fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

/// Runs `cmd` with no standard input.
pub(crate) fn run(cmd: &mut Command) -> Output {
    cmd.stdin(Stdio::null()).output().expect("rt runs")
}

/// What it printed on stderr.
pub(crate) fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}
