//! The `rt` binary end to end: outputs, exit codes, determinism across thread counts,
//! and atomic writes.

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::Duration;

mod common;
use common::{repo, rt, run, stderr};

/// Files in `dir`, sorted by name.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn render(scene: &str, out: &Path, extra: &[&str]) -> Output {
    run(rt()
        .arg("render")
        .arg(repo(scene))
        .arg("-o")
        .arg(out)
        .args(extra))
}

#[test]
fn renders_png_and_exr() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("sphere.png");
    let out = render(
        "scenes/sphere.toml",
        &png,
        &["--width", "64", "--height", "48"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("samples in"), "{}", stderr(&out));
    let img = image::open(&png).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (64, 48));
    // The normalize tone map puts the brightest component at exactly 255.
    assert_eq!(img.as_raw().iter().max(), Some(&255));

    let exr = dir.path().join("sphere.exr");
    let out = render(
        "scenes/sphere.toml",
        &exr,
        &["--width", "64", "--height", "48"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let image = exr::prelude::read_first_rgba_layer_from_file(
        &exr,
        |res, _| vec![[0f32; 3]; res.width() * res.height()],
        |px: &mut Vec<[f32; 3]>, pos, (r, g, b, _a): (f32, f32, f32, f32)| {
            px[pos.y() * 64 + pos.x()] = [r, g, b];
        },
    )
    .unwrap();
    let pixels = &image.layer_data.channel_data.pixels;
    assert_eq!(pixels.len(), 64 * 48);
    // Linear values: the red sphere under the (0.5, 1, 0.3) light has r = 1.5 g.
    let centre = pixels[24 * 64 + 32];
    assert!(
        centre[0] > 0.0 && (centre[0] / centre[1] - 1.5).abs() < 1e-5,
        "{centre:?}"
    );
    assert_eq!(listing(dir.path()), ["sphere.exr", "sphere.png"]);
}

#[test]
fn same_bytes_for_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    for ext in ["png", "exr"] {
        let mut images = Vec::new();
        for threads in ["1", "2", "8"] {
            let path = dir.path().join(format!("t{threads}.{ext}"));
            let out = render(
                "scenes/spheres.toml",
                &path,
                &[
                    "--width",
                    "150",
                    "--height",
                    "90",
                    "--aa",
                    "2",
                    "--threads",
                    threads,
                    "-q",
                ],
            );
            assert!(out.status.success(), "{}", stderr(&out));
            assert!(
                out.stderr.is_empty(),
                "--quiet prints nothing: {}",
                stderr(&out)
            );
            images.push(std::fs::read(&path).unwrap());
        }
        assert_eq!(images[0], images[1], "{ext}: 1 vs 2 threads");
        assert_eq!(images[0], images[2], "{ext}: 1 vs 8 threads");
    }
}

#[test]
fn check_reports_invalid_scenes_with_exit_code_3() {
    let ok = run(rt().arg("check").arg(repo("scenes/sphere.toml")));
    assert!(ok.status.success(), "{}", stderr(&ok));

    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[camera]\nzoom = -3\n").unwrap();
    let out = run(rt().arg("check").arg(&bad));
    assert_eq!(out.status.code(), Some(3));
    let text = stderr(&out);
    assert!(text.contains("zoom must be positive"), "{text}");
    assert!(
        text.contains("bad.toml:2:8"),
        "names file, line and column: {text}"
    );
}

#[test]
fn exit_codes_for_usage_and_io_errors() {
    let dir = tempfile::tempdir().unwrap();
    // Unknown flag and missing argument: usage errors.
    assert_eq!(run(rt().args(["render", "--bogus"])).status.code(), Some(2));
    assert_eq!(run(rt().arg("render")).status.code(), Some(2));
    let tif = render("scenes/sphere.toml", &dir.path().join("x.tif"), &[]);
    assert_eq!(tif.status.code(), Some(2), "{}", stderr(&tif));
    // A scene file that does not exist, an output folder that does not exist.
    let missing = run(rt().args(["check", "no/such/scene.toml"]));
    assert_eq!(missing.status.code(), Some(4));
    assert!(stderr(&missing).contains("no/such/scene.toml"));
    let nowhere = render(
        "scenes/sphere.toml",
        &dir.path().join("no/such/dir/x.png"),
        &[],
    );
    assert_eq!(nowhere.status.code(), Some(4), "{}", stderr(&nowhere));
    assert!(listing(dir.path()).is_empty());
    // Help documents the exit codes.
    let help = run(rt().arg("--help"));
    assert!(String::from_utf8_lossy(&help.stdout).contains("3  invalid scene file"));
}

#[test]
fn failed_render_leaves_the_old_output_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("keep.png");
    std::fs::write(&out_path, b"previous image").unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[[objects]]\nsphere = { radius = -1 }\n").unwrap();
    let out = run(rt().arg("render").arg(&bad).arg("-o").arg(&out_path));
    assert_eq!(out.status.code(), Some(3));
    assert_eq!(std::fs::read(&out_path).unwrap(), b"previous image");
    assert_eq!(listing(dir.path()), ["bad.toml", "keep.png"]);
}

#[test]
fn killed_render_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("big.png");
    // Large enough to take many seconds; killed long before it finishes.
    let mut child = rt()
        .arg("render")
        .arg(repo("scenes/spheres.toml"))
        .args(["-o"])
        .arg(&out_path)
        .args(["--width", "4000", "--height", "4000", "--aa", "8", "-q"])
        .stdin(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the render should still be running"
    );
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(listing(dir.path()).is_empty(), "{:?}", listing(dir.path()));
}

#[test]
fn frame_ranges_render_numbered_files_and_resume_skips_complete_ones() {
    let dir = tempfile::tempdir().unwrap();
    let pattern = dir.path().join("f###.png");
    let small = ["--width", "32", "--height", "18", "--aa", "1", "-q"];
    let mut args = vec!["--frames", "0-4:2"];
    args.extend(small);
    let out = render("scenes/blockmovie.toml", &pattern, &args);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(listing(dir.path()), ["f000.png", "f002.png", "f004.png"]);
    // The block turns between frames, so the images differ.
    let f0 = std::fs::read(dir.path().join("f000.png")).unwrap();
    assert_ne!(f0, std::fs::read(dir.path().join("f002.png")).unwrap());
    // Frame 2 of a range equals the same frame rendered alone.
    let alone = dir.path().join("alone#.png");
    let mut one = vec!["--frames", "2"];
    one.extend(small);
    assert!(
        render("scenes/blockmovie.toml", &alone, &one)
            .status
            .success()
    );
    assert_eq!(
        std::fs::read(dir.path().join("alone2.png")).unwrap(),
        std::fs::read(dir.path().join("f002.png")).unwrap()
    );

    // --resume keeps complete frames and redoes a broken one.
    std::fs::write(dir.path().join("f002.png"), b"truncated").unwrap();
    let mut resume = vec!["--frames", "0-4:2", "--resume"];
    resume.extend(["--width", "32", "--height", "18", "--aa", "1"]);
    let out = render("scenes/blockmovie.toml", &pattern, &resume);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stderr(&out);
    assert!(
        text.contains("frame 0:") && text.contains("skipped"),
        "{text}"
    );
    assert!(
        text.contains("f002.png: 32x18"),
        "frame 2 was redone: {text}"
    );
    assert_eq!(std::fs::read(dir.path().join("f000.png")).unwrap(), f0);
    assert!(image::open(dir.path().join("f002.png")).is_ok());

    // No # in the name, and frames past the scene's end: usage errors.
    let mut bad = vec!["--frames", "0-1"];
    bad.extend(small);
    assert_eq!(
        render("scenes/blockmovie.toml", &dir.path().join("x.png"), &bad)
            .status
            .code(),
        Some(2)
    );
    // A range past the end is refused before any frame of it is rendered, and a
    // frame far past it at once (not after applying the steps four billion times).
    let mut past = vec!["--frames", "899-900"];
    past.extend(small);
    let out = render("scenes/blockmovie.toml", &pattern, &past);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("frame 900 is past the scene's last frame (900 frames: 0 to 899)"),
        "{}",
        stderr(&out)
    );
    assert!(!dir.path().join("f899.png").exists());
    let mut far = vec!["--frames", "4294967295"];
    far.extend(small);
    let out = render("scenes/blockmovie.toml", &dir.path().join("g#.png"), &far);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    // A scene without a frame count: up to the most an animation may have.
    let mut open = vec!["--frames", "999999-1000000"];
    open.extend(small);
    let out = render("scenes/sphere.toml", &dir.path().join("h#.png"), &open);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("frame 1000000 is past the last frame an animation may have"),
        "{}",
        stderr(&out)
    );
    assert!(!dir.path().join("h999999.png").exists());
}

/// Motion blur (`[animation] shutter`): the same bytes for any thread count, each
/// frame of a range its own shutter, `--set` turns it off (a shutter of zero length)
/// and a bad shutter from the command line is an invalid scene, located in the
/// argument.
#[test]
fn motion_blur_from_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let small = ["--width", "48", "--height", "30", "-q"];
    let mut images = Vec::new();
    for threads in ["1", "3"] {
        let path = dir.path().join(format!("blur{threads}.png"));
        let mut args = small.to_vec();
        args.extend(["--threads", threads]);
        let out = render("scenes/motionblur.toml", &path, &args);
        assert!(out.status.success(), "{}", stderr(&out));
        images.push(std::fs::read(&path).unwrap());
    }
    assert_eq!(images[0], images[1]);
    let sharp = dir.path().join("sharp.png");
    let mut args = small.to_vec();
    args.extend(["--set", "animation.shutter=[0, 0]"]);
    assert!(
        render("scenes/motionblur.toml", &sharp, &args)
            .status
            .success()
    );
    assert_ne!(std::fs::read(&sharp).unwrap(), images[0]);

    // Frames: frame 0 of a range is the image rendered alone; frame 1 moved on.
    let pattern = dir.path().join("f#.png");
    let mut args = small.to_vec();
    args.extend(["--frames", "0-1"]);
    let out = render("scenes/motionblur.toml", &pattern, &args);
    assert!(out.status.success(), "{}", stderr(&out));
    let f0 = std::fs::read(dir.path().join("f0.png")).unwrap();
    assert_eq!(f0, images[0]);
    assert_ne!(f0, std::fs::read(dir.path().join("f1.png")).unwrap());

    let mut args = small.to_vec();
    args.extend(["--set", "animation.shutter=[0.5, 0.2]"]);
    let out = render("scenes/motionblur.toml", &dir.path().join("bad.png"), &args);
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("--set:1:")
            && stderr(&out).contains("the shutter closes at 0.2, before it opens at 0.5"),
        "{}",
        stderr(&out)
    );
    assert!(!dir.path().join("bad.png").exists());
}

/// `--adaptive C`: the same bytes for any thread count, fewer samples than full
/// supersampling (the summary says how many), a contrast outside 0..=1 is a usage
/// error, and `--no-adaptive` renders every sample.
#[test]
fn adaptive_supersampling_from_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let size = ["--width", "160", "--height", "100", "--aa", "3"];
    let mut images = Vec::new();
    for threads in ["1", "2", "5"] {
        let path = dir.path().join(format!("a{threads}.png"));
        let mut args = size.to_vec();
        args.extend(["--adaptive", "0.05", "--threads", threads]);
        let out = render("scenes/chessboard.toml", &path, &args);
        assert!(out.status.success(), "{}", stderr(&out));
        let summary = stderr(&out);
        assert!(summary.contains("aa 3 adaptive 0.05 ("), "{summary}");
        let samples: u64 = summary
            .split(", ")
            .find_map(|part| part.split_once(" samples in"))
            .and_then(|(n, _)| n.parse().ok())
            .unwrap_or_else(|| panic!("no sample count in {summary}"));
        assert!(samples < 160 * 100 * 9 / 2, "{samples} samples: {summary}");
        images.push(std::fs::read(&path).unwrap());
    }
    assert_eq!(images[0], images[1]);
    assert_eq!(images[0], images[2]);
    let full = dir.path().join("full.png");
    let mut args = size.to_vec();
    args.extend(["--no-adaptive", "-q"]);
    assert!(
        render("scenes/chessboard.toml", &full, &args)
            .status
            .success()
    );
    assert_ne!(std::fs::read(&full).unwrap(), images[0]);
    let bad = render("scenes/chessboard.toml", &full, &["--adaptive", "2"]);
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
    assert!(
        stderr(&bad).contains("expected a contrast from 0 to 1"),
        "{}",
        stderr(&bad)
    );
}

/// Every PNG compression level stores the same pixels; `high` writes the smallest
/// file and `fast` the largest of the three, and an unknown level is a usage error.
#[test]
fn png_compression_levels_keep_the_pixels() {
    let dir = tempfile::tempdir().unwrap();
    let mut sizes = Vec::new();
    let mut images = Vec::new();
    for level in ["fast", "balanced", "high"] {
        let png = dir.path().join(format!("{level}.png"));
        let out = render(
            "scenes/saturn.toml",
            &png,
            &[
                "--width",
                "160",
                "--height",
                "80",
                "--png-compression",
                level,
            ],
        );
        assert!(out.status.success(), "{}", stderr(&out));
        sizes.push(std::fs::metadata(&png).unwrap().len());
        images.push(image::open(&png).unwrap().to_rgb8());
    }
    assert!(images.iter().all(|img| img == &images[0]));
    assert!(sizes[0] > sizes[1] && sizes[1] >= sizes[2], "{sizes:?}");
    let out = render(
        "scenes/saturn.toml",
        &dir.path().join("x.png"),
        &["--png-compression", "best"],
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
}

/// Starts a small render whose PNG writer pauses after each row, waits until its
/// temporary file exists, and returns the child and that file's name.
#[cfg(unix)]
fn render_paused_in_its_write(dir: &Path) -> (std::process::Child, String) {
    let mut child = rt()
        .arg("render")
        .arg(repo("scenes/sphere.toml"))
        .arg("-o")
        .arg(dir.join("out.png"))
        .args(["--width", "64", "--height", "48", "-q"])
        .env("RT_TEST_WRITE_PAUSE_MS", "200")
        .stdin(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    for _ in 0..300 {
        if let Some(name) = listing(dir).into_iter().find(|n| n.ends_with(".tmp")) {
            return (child, name);
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    panic!("no temporary file appeared: {:?}", listing(dir));
}

#[cfg(unix)]
#[test]
fn an_interrupted_write_removes_its_temporary_file_and_exits_128_plus_the_signal() {
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        let dir = tempfile::tempdir().unwrap();
        let (mut child, temp) = render_paused_in_its_write(dir.path());
        assert!(temp.starts_with(".rt-") && temp.len() < 100, "{temp}");
        let sent = Command::new("kill")
            .arg(format!("-{signal}"))
            .arg(child.id().to_string())
            .status()
            .unwrap();
        assert!(sent.success());
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(code), "SIG{signal}");
        assert!(
            listing(dir.path()).is_empty(),
            "SIG{signal}: {:?}",
            listing(dir.path())
        );
    }
}

#[cfg(target_os = "linux")]
#[test]
fn a_killed_write_leaves_a_temporary_file_the_next_run_removes() {
    let dir = tempfile::tempdir().unwrap();
    let (mut child, temp) = render_paused_in_its_write(dir.path());
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(listing(dir.path()), [temp], "SIGKILL leaves its file");
    // Another host's temporary file, or a live process's, is not touched.
    let live = format!(
        ".rt-{}-1-abcdef.tmp",
        std::fs::read_to_string("/proc/sys/kernel/hostname")
            .unwrap()
            .trim()
    );
    let other = ".rt-some-other-host-99999999-abcdef.tmp";
    std::fs::write(dir.path().join(&live), b"").unwrap();
    std::fs::write(dir.path().join(other), b"").unwrap();
    let out = render(
        "scenes/sphere.toml",
        &dir.path().join("out.png"),
        &["--width", "8", "--height", "6"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let mut expected = vec![live, other.to_owned(), "out.png".to_owned()];
    expected.sort();
    assert_eq!(listing(dir.path()), expected);
}

#[test]
fn an_output_name_of_255_bytes_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let name = format!("{}.png", "n".repeat(251));
    assert_eq!(name.len(), 255);
    let out = render(
        "scenes/sphere.toml",
        &dir.path().join(&name),
        &["--width", "8", "--height", "6"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(listing(dir.path()), [name]);
}

#[test]
fn negative_numbers_are_refused_as_values_not_taken_for_options() {
    for flag in ["--width", "--height", "--aa", "--threads"] {
        let out = run(rt()
            .arg("render")
            .arg(repo("scenes/sphere.toml"))
            .args(["-o", "x.png", flag, "-1"]));
        assert_eq!(out.status.code(), Some(2), "{flag}");
        let err = stderr(&out);
        assert!(err.contains("invalid value '-1'"), "{flag}: {err}");
        assert!(!err.contains("-- -1"), "{flag}: {err}");
    }
}

#[test]
fn resume_renders_again_a_frame_of_another_size() {
    let dir = tempfile::tempdir().unwrap();
    let pattern = dir.path().join("f#.png");
    let args = ["--frames", "0", "--width", "8", "--height", "6", "--resume"];
    let first = render("scenes/blockmovie.toml", &pattern, &args);
    assert!(first.status.success(), "{}", stderr(&first));
    let frame = dir.path().join("f0.png");
    assert_eq!(image::image_dimensions(&frame).unwrap(), (8, 6));
    // Same size: kept.
    let again = render("scenes/blockmovie.toml", &pattern, &args);
    assert!(
        stderr(&again).contains("is complete, skipped"),
        "{}",
        stderr(&again)
    );
    // Another size: rendered again at it.
    let bigger = [
        "--frames", "0", "--width", "10", "--height", "6", "--resume",
    ];
    let out = render("scenes/blockmovie.toml", &pattern, &bigger);
    assert!(!stderr(&out).contains("skipped"), "{}", stderr(&out));
    assert_eq!(image::image_dimensions(&frame).unwrap(), (10, 6));
}

#[test]
fn an_image_of_more_than_16384_squared_pixels_is_refused_before_its_film_exists() {
    let dir = tempfile::tempdir().unwrap();
    let out = render(
        "scenes/sphere.toml",
        &dir.path().join("big.png"),
        &["--width", "30000", "--height", "30000"],
    );
    assert_eq!(out.status.code(), Some(4));
    assert!(
        stderr(&out).contains("more than the 268435456 (16384 x 16384) one render may hold"),
        "{}",
        stderr(&out)
    );
    assert!(listing(dir.path()).is_empty());
}

#[test]
fn version_completions_and_manual_pages() {
    let out = run(rt().arg("--version"));
    assert!(out.status.success());
    let version = String::from_utf8_lossy(&out.stdout).into_owned();
    // `rt 0.1.0 (COMMIT)`: the commit a hash, or `unknown` outside a checkout.
    let commit = version
        .trim()
        .strip_prefix(concat!("rt ", env!("CARGO_PKG_VERSION"), " ("))
        .and_then(|rest| rest.strip_suffix(')'))
        .unwrap_or_else(|| panic!("{version}"));
    assert!(
        commit == "unknown"
            || (commit.len() == 12 && commit.chars().all(|c| c.is_ascii_hexdigit())),
        "{version}"
    );
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let out = run(rt().args(["completions", shell]));
        assert!(out.status.success(), "{shell}: {}", stderr(&out));
        let script = String::from_utf8_lossy(&out.stdout);
        assert!(
            script.contains("merge") && script.contains("--tile"),
            "{shell}"
        );
    }
    let out = run(rt().arg("man"));
    let page = String::from_utf8_lossy(&out.stdout);
    assert!(
        page.contains(".TH rt 1") && page.contains("render"),
        "{page}"
    );
    let out = run(rt().args(["man", "render"]));
    let page = String::from_utf8_lossy(&out.stdout);
    assert!(
        page.contains(".TH rt-render 1") && page.contains("\\-\\-passes"),
        "{page}"
    );
    let out = run(rt().args(["man", "nope"]));
    assert_eq!(out.status.code(), Some(2));
}

// --- Scene composition, warnings and the one-line error form (issue 20) -----------

/// A lit sphere in front of the default camera.
const LIT_BALL: &str = "version = 1\n\
    [[lights]]\nposition = [10, 10, 10]\ncolor = [1, 1, 1]\n\
    [[objects]]\nsphere = { center = [0, 0, -10], radius = 1 }\n";

#[test]
fn errors_off_a_terminal_are_one_line_with_their_help() {
    // Output is piped here, so stderr is not a terminal, whatever TERM says.
    for term in [Some("dumb"), Some("xterm-256color"), None] {
        let mut cmd = rt();
        cmd.arg("check")
            .arg(repo("tests/bad-scenes/unknown-material.toml"));
        match term {
            Some(t) => cmd.env("TERM", t),
            None => cmd.env_remove("TERM"),
        };
        let out = run(&mut cmd);
        assert_eq!(out.status.code(), Some(3));
        let text = stderr(&out);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 2, "{text}");
        assert!(
            lines[0].ends_with("unknown-material.toml:12:12: no material named `rde`"),
            "{text}"
        );
        assert_eq!(lines[1], "help: did you mean `red`?");
    }
}

#[test]
fn a_missing_mesh_file_is_reported_once() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.toml");
    std::fs::write(&scene, "[[objects]]\nmesh = { file = \"gone.obj\" }\n").unwrap();
    let out = run(rt().arg("check").arg(&scene));
    assert_eq!(out.status.code(), Some(4));
    let text = stderr(&out);
    assert_eq!(text.matches("gone.obj").count(), 1, "{text}");
    assert_eq!(text.lines().count(), 1, "{text}");
}

#[test]
fn includes_and_overrides_from_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("lib")).unwrap();
    std::fs::write(
        dir.path().join("lib/red.toml"),
        "[materials.red]\nmatte = [0.8, 0.1, 0.1]\n",
    )
    .unwrap();
    let scene = dir.path().join("s.toml");
    std::fs::write(
        &scene,
        format!("include = [\"lib/red.toml\"]\n{LIT_BALL}material = \"red\"\n"),
    )
    .unwrap();
    let png = dir.path().join("s.png");
    let out = run(rt().arg("render").arg(&scene).arg("-o").arg(&png).args([
        "--set",
        "image.width=8",
        "--set",
        "image.height = 6",
    ]));
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(image::open(&png).unwrap().to_rgb8().dimensions(), (8, 6));

    let out = run(rt()
        .arg("check")
        .arg(&scene)
        .args(["--set", "camera.zoom=x"]));
    assert_eq!(out.status.code(), Some(3));
    assert!(
        stderr(&out).starts_with("--set:1:13: string values must be quoted"),
        "{}",
        stderr(&out)
    );
    let out = run(rt()
        .arg("check")
        .arg(&scene)
        .args(["--set", "camera.zom=2"]));
    assert_eq!(
        stderr(&out),
        "--set:1:8: unknown key `zom`\nhelp: did you mean `zoom`?\n"
    );
}

#[test]
fn warnings_are_printed_and_deny_warnings_makes_them_errors() {
    let dir = tempfile::tempdir().unwrap();
    let dark = dir.path().join("dark.toml");
    std::fs::write(
        &dark,
        "[[objects]]\nsphere = { center = [0, 0, -10], radius = 1 }\n",
    )
    .unwrap();
    let out = run(rt().arg("check").arg(&dark));
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).starts_with("warning: ") && stderr(&out).contains("no lights"),
        "{}",
        stderr(&out)
    );
    let out = run(rt().arg("check").arg(&dark).arg("--deny-warnings"));
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    assert!(stderr(&out).starts_with("error: "), "{}", stderr(&out));
    // Nothing is written when warnings are errors.
    let png = dir.path().join("dark.png");
    let out = run(rt().arg("render").arg(&dark).arg("-o").arg(&png).args([
        "--width",
        "4",
        "--height",
        "4",
        "--deny-warnings",
    ]));
    assert_eq!(out.status.code(), Some(3));
    assert!(!png.exists());
    // `--quiet` silences warnings.
    let out = run(rt()
        .arg("render")
        .arg(&dark)
        .arg("-o")
        .arg(&png)
        .args(["--width", "4", "--height", "4", "--quiet"]));
    assert!(out.status.success());
    assert_eq!(stderr(&out), "");

    // A scene lit and in view has none.
    let lit = dir.path().join("lit.toml");
    std::fs::write(&lit, LIT_BALL).unwrap();
    let out = run(rt().arg("check").arg(&lit).arg("--deny-warnings"));
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stderr(&out).contains("warning"), "{}", stderr(&out));

    // `--frames` on a scene without animation, once for the range.
    let frames = dir.path().join("f##.png");
    let out = run(rt()
        .arg("render")
        .arg(&lit)
        .arg("-o")
        .arg(&frames)
        .args(["--width", "4", "--height", "4", "--frames", "0-2"]));
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stderr(&out);
    assert_eq!(text.matches("warning: --frames").count(), 1, "{text}");

    // Flags an EXR ignores.
    let exr = dir.path().join("lit.exr");
    let out = run(rt().arg("render").arg(&lit).arg("-o").arg(&exr).args([
        "--width",
        "4",
        "--height",
        "4",
        "--tonemap",
        "srgb",
        "--exposure",
        "2",
    ]));
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stderr(&out);
    assert!(text.contains("warning: --tonemap is ignored"), "{text}");
    assert!(text.contains("warning: --exposure is ignored"), "{text}");
    let out = run(rt().arg("render").arg(&lit).arg("-o").arg(&exr).args([
        "--width",
        "4",
        "--height",
        "4",
        "--exposure",
        "2",
        "--deny-warnings",
    ]));
    assert_eq!(out.status.code(), Some(3));
}
