//! The farm recipes on a real Slurm cluster of one node: `farm/test-slurm.sh` starts
//! one (installing Debian's Slurm and MUNGE where it may: as root, with apt), submits
//! `farm/slurm/render-frames.sbatch` as an 8-task array and
//! `farm/slurm/render-tiles.sbatch` as a 16-task array exactly as written, merges the
//! tiles with `rt merge`, checks every image byte for byte against a render on this
//! machine, and stops every daemon. Elsewhere (no root, no apt and no Slurm, or
//! `RT_SKIP_SLURM=1`) it says why it skips.

use std::path::Path;
use std::process::Command;

#[test]
fn farm_recipes_on_a_real_slurm_cluster() {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../farm/test-slurm.sh");
    let out = Command::new("bash")
        .arg(&script)
        .arg(env!("CARGO_BIN_EXE_rt"))
        .output()
        .expect("bash runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    // Shown with --nocapture, and on failure.
    println!("{stdout}");
    eprintln!("{stderr}");
    assert!(
        out.status.success(),
        "farm/test-slurm.sh failed:\n{stdout}\n{stderr}"
    );
    let last = stdout.lines().last().unwrap_or("");
    assert!(
        last == "PASS" || last.starts_with("SKIP:"),
        "farm/test-slurm.sh ended with neither PASS nor SKIP: `{last}`"
    );
}
