//! Render-farm features end to end: tiles and regions that `rt merge` puts back into
//! the bytes of a whole render, the merge's refusals, task indices from a farm's
//! environment, chunks of frames, EXR passes, standard input and output.

use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};

mod common;
use common::{repo, rt, run, stderr};

#[track_caller]
fn ok(out: Output) -> Output {
    assert!(out.status.success(), "{}", stderr(&out));
    out
}

/// `rt render SCENE -o OUT ARGS... -q`.
fn render(scene: &str, out: &Path, args: &[&str]) -> Output {
    run(rt()
        .arg("render")
        .arg(repo(scene))
        .arg("-o")
        .arg(out)
        .arg("-q")
        .args(args))
}

/// `rt merge PARTS... -o OUT -q`.
fn merge(parts: &[PathBuf], out: &Path) -> Output {
    run(rt().arg("merge").args(parts).arg("-o").arg(out).arg("-q"))
}

fn bytes(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Renders `scene` whole and in `n` tiles (at alternating thread counts), merges the
/// tiles (listed in reverse) to PNG and EXR and checks both against the whole
/// render's bytes.
fn tiles_match_whole(dir: &Path, scene: &str, size: &[&str], n: u32) {
    let whole_png = dir.join(format!("whole-{n}.png"));
    let whole_exr = dir.join(format!("whole-{n}.exr"));
    ok(render(scene, &whole_png, size));
    ok(render(scene, &whole_exr, size));
    let mut parts = Vec::new();
    for k in 0..n {
        let part = dir.join(format!("part-{n}-{k}.exr"));
        let tile = format!("{k}/{n}");
        let threads = if k % 2 == 0 { "1" } else { "2" };
        let mut args = vec!["--tile", &tile, "--threads", threads];
        args.extend_from_slice(size);
        ok(render(scene, &part, &args));
        parts.push(part);
    }
    parts.reverse();
    let merged_png = dir.join(format!("merged-{n}.png"));
    let merged_exr = dir.join(format!("merged-{n}.exr"));
    ok(merge(&parts, &merged_png));
    ok(merge(&parts, &merged_exr));
    assert!(
        bytes(&merged_png) == bytes(&whole_png),
        "{scene} {size:?}: {n} tiles merge to another PNG"
    );
    assert!(
        bytes(&merged_exr) == bytes(&whole_exr),
        "{scene} {size:?}: {n} tiles merge to another EXR"
    );
}

#[test]
fn tiles_merge_to_the_bytes_of_a_whole_render() {
    let dir = tempfile::tempdir().unwrap();
    // `normalize` under the original's rules (its sample peak spans the image) and
    // `srgb`; full and adaptive supersampling; odd sizes; motion blur, by rt's rules
    // and the original's (whose tie repair traces neighbours in their own slices).
    let cases: [(&str, &[&str]); 6] = [
        (
            "scenes/chessboard.toml",
            &["--width", "37", "--height", "23"],
        ),
        (
            "scenes/chessboard.toml",
            &["--width", "41", "--height", "29", "--adaptive", "0.05"],
        ),
        ("scenes/spheres.toml", &["--width", "39", "--height", "17"]),
        (
            "scenes/spheres.toml",
            &[
                "--width",
                "33",
                "--height",
                "19",
                "--adaptive",
                "0.02",
                "--tonemap",
                "normalize",
            ],
        ),
        (
            "scenes/motionblur.toml",
            &["--width", "35", "--height", "21", "--adaptive", "0.05"],
        ),
        (
            "scenes/blockmovie.toml",
            &[
                "--width",
                "36",
                "--height",
                "21",
                "--aa",
                "2",
                "--set",
                "animation.shutter=[0, 1]",
                "--set",
                "animation.motion-samples=5",
            ],
        ),
    ];
    for (i, (scene, size)) in cases.iter().enumerate() {
        let sub = dir.path().join(i.to_string());
        std::fs::create_dir(&sub).unwrap();
        for n in [1, 2, 7, 16] {
            tiles_match_whole(&sub, scene, size, n);
        }
    }
}

#[test]
fn regions_of_any_shape_merge_too() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let size = ["--width", "31", "--height", "21", "--adaptive", "0.05"];
    let whole = d.join("whole.png");
    ok(render("scenes/chessboard.toml", &whole, &size));
    // Left and right of the top rows, then the bottom rows in two unequal pieces.
    let regions = ["0,0,12,9", "12,0,31,9", "0,9,5,21", "5,9,31,21"];
    let mut parts = Vec::new();
    for (i, region) in regions.iter().enumerate() {
        let part = d.join(format!("r{i}.exr"));
        let mut args = vec!["--region", region];
        args.extend_from_slice(&size);
        ok(render("scenes/chessboard.toml", &part, &args));
        parts.push(part);
    }
    let merged = d.join("merged.png");
    ok(merge(&parts, &merged));
    assert!(bytes(&merged) == bytes(&whole));

    // A PNG crop under `srgb` is the crop of the whole render.
    let srgb = ["--width", "31", "--height", "21", "--tonemap", "srgb"];
    let whole = d.join("whole-srgb.png");
    ok(render("scenes/chessboard.toml", &whole, &srgb));
    let crop = d.join("crop.png");
    let mut args = vec!["--region", "3,4,20,15"];
    args.extend_from_slice(&srgb);
    ok(render("scenes/chessboard.toml", &crop, &args));
    let whole = image::open(&whole).unwrap().to_rgb8();
    let crop = image::open(&crop).unwrap().to_rgb8();
    assert_eq!(crop.dimensions(), (17, 11));
    for (x, y, p) in crop.enumerate_pixels() {
        assert_eq!(p, whole.get_pixel(x + 3, y + 4));
    }
    // Under `normalize` a crop cannot know the whole image's maximum.
    let out = render(
        "scenes/chessboard.toml",
        &d.join("crop2.png"),
        &["--region", "3,4,20,15"],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("rt merge"), "{}", stderr(&out));
}

/// Tiles `0..n` of the chessboard at 40x30 in `dir`, as `t-K.exr`.
fn chessboard_tiles(dir: &Path, n: u32, extra: &[&str]) -> Vec<PathBuf> {
    (0..n)
        .map(|k| {
            let part = dir.join(format!("t-{k}.exr"));
            let tile = format!("{k}/{n}");
            let mut args = vec!["--tile", &tile, "--width", "40", "--height", "30"];
            args.extend_from_slice(extra);
            ok(render("scenes/chessboard.toml", &part, &args));
            part
        })
        .collect()
}

#[track_caller]
fn refused(parts: &[PathBuf], code: i32, says: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("out.png");
    let out = merge(parts, &out_path);
    assert_eq!(out.status.code(), Some(code), "{}", stderr(&out));
    assert!(
        stderr(&out).contains(says),
        "expected `{says}` in: {}",
        stderr(&out)
    );
    assert!(!out_path.exists(), "a refused merge wrote its output");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn merge_refuses_parts_that_do_not_make_one_image() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let tiles = chessboard_tiles(d, 4, &[]);

    let missing = [&tiles[..1], &tiles[2..]].concat();
    refused(&missing, 3, "tile 1 (rows 7 to 14)");

    let dup = d.join("dup.exr");
    std::fs::copy(&tiles[2], &dup).unwrap();
    let with_dup = [&tiles[..], &[dup][..]].concat();
    refused(&with_dup, 3, "tile 2 of 4 is given twice");

    let other_scene = d.join("other-scene.exr");
    ok(render(
        "scenes/sphere.toml",
        &other_scene,
        &["--tile", "1/4", "--width", "40", "--height", "30"],
    ));
    let foreign = [&tiles[..1], &[other_scene][..], &tiles[2..]].concat();
    refused(&foreign, 3, "scene-fnv1a64");

    let other_size = d.join("other-size.exr");
    ok(render(
        "scenes/chessboard.toml",
        &other_size,
        &["--tile", "1/4", "--width", "40", "--height", "31"],
    ));
    let sized = [&tiles[..1], &[other_size][..], &tiles[2..]].concat();
    refused(&sized, 3, "size 40x31");

    let other_aa = d.join("other-aa.exr");
    ok(render(
        "scenes/chessboard.toml",
        &other_aa,
        &[
            "--tile", "1/4", "--width", "40", "--height", "30", "--aa", "2",
        ],
    ));
    let aa = [&tiles[..1], &[other_aa][..], &tiles[2..]].concat();
    refused(&aa, 3, "aa 2");

    let split8 = d.join("split8.exr");
    ok(render(
        "scenes/chessboard.toml",
        &split8,
        &["--tile", "3/8", "--width", "40", "--height", "30"],
    ));
    refused(&[&tiles[..], &[split8][..]].concat(), 3, "different splits");

    let truncated = d.join("truncated.exr");
    let full = bytes(&tiles[1]);
    std::fs::write(&truncated, &full[..full.len() * 2 / 3]).unwrap();
    let cut = [&tiles[..1], &[truncated][..], &tiles[2..]].concat();
    refused(&cut, 4, "truncated.exr");

    let not_exr = d.join("notes.exr");
    std::fs::write(&not_exr, b"not an image").unwrap();
    refused(&[not_exr], 4, "cannot read it as an EXR file");

    refused(&[d.join("absent.exr")], 4, "absent.exr");

    // Regions that overlap, or leave a hole.
    let region = |name: &str, r: &str| {
        let part = d.join(name);
        ok(render(
            "scenes/chessboard.toml",
            &part,
            &["--region", r, "--width", "40", "--height", "30"],
        ));
        part
    };
    let a = region("a.exr", "0,0,40,16");
    let b = region("b.exr", "0,15,40,30");
    refused(&[a.clone(), b], 3, "overlap: both hold pixel (0, 15)");
    let c = region("c.exr", "0,16,39,30");
    refused(&[a, c], 3, "leave 14 of the image's 1200 pixels uncovered");
}

/// Writes a 1 x 1 EXR part at (0, 0) that claims, in its record and its display
/// window, to belong to a `width` x `height` image.
fn claimed_part(path: &Path, record: &str, width: usize, height: usize) {
    use exr::prelude::*;
    let mut attributes = LayerAttributes::named("rgb");
    attributes.other.insert(
        Text::from("rtImage"),
        AttributeValue::Text(Text::new_or_none(record).unwrap()),
    );
    let channels = SpecificChannels::rgb(|_: Vec2<usize>| (0.5f32, 0.5f32, 0.5f32));
    let layer = Layer::new((1, 1), attributes, Encoding::SMALL_LOSSLESS, channels);
    let whole = IntegerBounds::from_dimensions((width, height));
    Image::new(ImageAttributes::new(whole), layer)
        .write()
        .to_file(path)
        .unwrap();
}

/// The `rtImage` record of an EXR written by rt.
fn record_of(path: &Path) -> String {
    let meta = exr::meta::MetaData::read_from_file(path, false).unwrap();
    match meta.headers[0]
        .own_attributes
        .other
        .get(&exr::prelude::Text::from("rtImage"))
    {
        Some(exr::prelude::AttributeValue::Text(t)) => t.to_string(),
        other => panic!("no record: {other:?}"),
    }
}

#[test]
fn merge_refuses_parts_that_claim_a_huge_image_before_decoding_them() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let real = d.join("real.exr");
    ok(render(
        "scenes/chessboard.toml",
        &real,
        &["--width", "40", "--height", "30"],
    ));
    let record = record_of(&real);
    assert!(record.contains("size 40x30"), "{record}");
    let huge = d.join("huge.exr");
    claimed_part(
        &huge,
        &record.replace("size 40x30", "size 100000x100000"),
        100_000,
        100_000,
    );
    refused(&[huge], 4, "more than the 268435456 pixels");
    // A record that does not match the display window.
    let lying = d.join("lying.exr");
    claimed_part(&lying, &record, 41, 30);
    refused(&[lying], 4, "display window");
    // A damaged record.
    let damaged = d.join("damaged.exr");
    claimed_part(&damaged, &record.replace("aa ", "aa x"), 40, 30);
    refused(&[damaged], 4, "bad `aa");
}

#[test]
fn task_indices_come_from_the_farm_s_environment() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let explicit = chessboard_tiles(d, 3, &[]);
    let pattern = d.join("auto-###.exr");
    for (k, (var, value)) in [
        ("SLURM_ARRAY_TASK_ID", "0"),
        ("JOB_COMPLETION_INDEX", "1"),
        ("PARALLEL_SEQ", "3"),
    ]
    .into_iter()
    .enumerate()
    {
        let out = run(rt()
            .env(var, value)
            .arg("render")
            .arg(repo("scenes/chessboard.toml"))
            .args(["--tile", "auto/3", "--width", "40", "--height", "30", "-o"])
            .arg(&pattern));
        ok(out);
        let written = d.join(format!("auto-{k:03}.exr"));
        assert!(
            bytes(&written) == bytes(&explicit[k]),
            "{var}={value} did not render tile {k}"
        );
    }
    let out = run(rt()
        .env("SLURM_ARRAY_TASK_ID", "3")
        .arg("render")
        .arg(repo("scenes/chessboard.toml"))
        .args(["--tile", "auto/3", "-o"])
        .arg(&pattern));
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--array=0-2"), "{}", stderr(&out));
    let out = render("scenes/chessboard.toml", &pattern, &["--tile", "auto/3"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("SLURM_ARRAY_TASK_ID"),
        "{}",
        stderr(&out)
    );
    // More tiles than rows.
    let out = render(
        "scenes/chessboard.toml",
        &pattern,
        &["--tile", "0/31", "--height", "30"],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("30 rows into 31 tiles"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn chunks_of_frames_are_the_frames_of_one_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let size = ["--width", "32", "--height", "18"];
    let one = d.join("one");
    std::fs::create_dir(&one).unwrap();
    let mut args = vec!["--frames", "0-6"];
    args.extend_from_slice(&size);
    ok(render(
        "scenes/blockmovie.toml",
        &one.join("f##.png"),
        &args,
    ));
    let farm = d.join("farm");
    std::fs::create_dir(&farm).unwrap();
    for k in 0..3 {
        let out = run(rt()
            .env("SLURM_ARRAY_TASK_ID", k.to_string())
            .arg("render")
            .arg(repo("scenes/blockmovie.toml"))
            .args(["--frames", "0-6", "--chunk", "auto/3", "-q"])
            .args(size)
            .arg("-o")
            .arg(farm.join("f##.png")));
        ok(out);
    }
    let names = |dir: &Path| {
        let mut v: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(&one), names(&farm));
    assert_eq!(names(&one).len(), 7);
    for name in names(&one) {
        assert!(bytes(&one.join(&name)) == bytes(&farm.join(&name)));
    }
    // The summary counts the whole run.
    let out = ok(run(rt()
        .arg("render")
        .arg(repo("scenes/blockmovie.toml"))
        .args(["--frames", "0-6", "--chunk", "1/3"])
        .args(size)
        .arg("-o")
        .arg(farm.join("g##.png"))));
    assert!(
        stderr(&out).contains("rendered 2 frames (chunk 1 of 3)"),
        "{}",
        stderr(&out)
    );
    assert!(farm.join("g02.png").exists() && farm.join("g03.png").exists());
}

/// A 9x9 image, aa 1, of a matte plane at z = -5 facing the zoom camera, and a
/// sphere of radius 1 at (0, 0, -3) in front of it.
const PASS_SCENE: &str = r#"
version = 1
[image]
width = 9
height = 9
aa = 1
[camera]
zoom = 0.5
[materials.wall]
matte = [0.25, 0.5, 0.75]
[materials.mirror]
matte = [0, 0, 0]
gloss = [0.9, 0.9, 0.9]
[solids.wall]
plane = { point = [0, 0, -5], normal = [0, 0, 1] }
material = "wall"
[solids.ball]
sphere = { center = [0, 0, -3], radius = 1 }
material = "mirror"
[[objects]]
solid = "wall"
[[objects]]
solid = "ball"
[[lights]]
position = [0, 5, 0]
color = [1, 1, 1]
"#;

/// The channels of an EXR by name.
type Channels = std::collections::HashMap<String, exr::prelude::FlatSamples>;

fn read_channels(path: &Path) -> Channels {
    use exr::prelude::*;
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .unwrap();
    image
        .layer_data
        .channel_data
        .list
        .into_iter()
        .map(|c| (c.name.to_string(), c.sample_data))
        .collect()
}

fn f32s<'a>(channels: &'a Channels, name: &str) -> &'a [f32] {
    match &channels[name] {
        exr::prelude::FlatSamples::F32(v) => v,
        _ => panic!("{name} is not f32"),
    }
}

#[test]
fn passes_hold_what_the_shader_saw() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = d.join("passes.toml");
    std::fs::write(&scene, PASS_SCENE).unwrap();
    let exr = d.join("passes.exr");
    let out = run(rt()
        .arg("render")
        .arg(&scene)
        .args(["--passes", "albedo,normal,depth,id", "-q", "-o"])
        .arg(&exr));
    ok(out);
    let ch = read_channels(&exr);
    for name in [
        "R", "G", "B", "albedo.R", "albedo.G", "albedo.B", "N.X", "N.Y", "N.Z", "Z", "id",
    ] {
        assert!(ch.contains_key(name), "no channel {name}");
    }
    let ids = match &ch["id"] {
        exr::prelude::FlatSamples::U32(v) => v.clone(),
        _ => panic!("id is not u32"),
    };
    // The same rays as rt's camera: rebuild them to know what each pixel sees.
    let loaded = rt_scene::load(&scene).unwrap();
    let camera = &loaded.scene.camera;
    let (z, nx, ny, nz) = (
        f32s(&ch, "Z"),
        f32s(&ch, "N.X"),
        f32s(&ch, "N.Y"),
        f32s(&ch, "N.Z"),
    );
    let albedo = [
        f32s(&ch, "albedo.R"),
        f32s(&ch, "albedo.G"),
        f32s(&ch, "albedo.B"),
    ];
    let (mut walls, mut balls) = (0, 0);
    for y in 0..9u32 {
        for x in 0..9u32 {
            let i = (y * 9 + x) as usize;
            let ray = camera.ray(f64::from(x) + 0.5, f64::from(y) + 0.5, 9, 9);
            let unit = ray.dir.normalize();
            let oc = ray.origin - rt_math::DVec3::new(0.0, 0.0, -3.0);
            let b = oc.dot(unit);
            let disc = b * b - (oc.length_squared() - 1.0);
            let close = |a: f32, b: f64| (f64::from(a) - b).abs() <= 1e-5 * b.abs().max(1.0);
            if disc > 1e-9 {
                // The sphere: its distance, its outward normal, the mirror's gloss.
                balls += 1;
                let t = -b - disc.sqrt();
                assert!(close(z[i], t), "pixel {x},{y}: Z {} for {t}", z[i]);
                let n = (ray.origin + t * unit - rt_math::DVec3::new(0.0, 0.0, -3.0)).normalize();
                assert!(close(nx[i], n.x) && close(ny[i], n.y) && close(nz[i], n.z));
                assert_eq!(ids[i], 2);
                assert!(albedo.iter().all(|c| close(c[i], 0.9)));
            } else if disc < -1e-9 {
                // The plane z = -5: distance 5 / cos of the ray's angle to -z.
                walls += 1;
                let t = (ray.origin.z + 5.0) / -unit.z;
                assert!(close(z[i], t), "pixel {x},{y}: Z {} for {t}", z[i]);
                assert_eq!((nx[i], ny[i], nz[i]), (0.0, 0.0, 1.0));
                assert_eq!(ids[i], 1);
                assert_eq!(
                    [albedo[0][i], albedo[1][i], albedo[2][i]],
                    [0.25, 0.5, 0.75]
                );
            }
        }
    }
    assert!(walls > 20 && balls > 4, "walls {walls}, balls {balls}");

    // Tiles carry the passes, and merge to the whole file's bytes.
    let parts: Vec<PathBuf> = (0..3)
        .map(|k| {
            let part = d.join(format!("p{k}.exr"));
            let tile = format!("{k}/3");
            ok(run(rt()
                .arg("render")
                .arg(&scene)
                .args([
                    "--passes",
                    "id,depth,normal,albedo",
                    "--tile",
                    &tile,
                    "-q",
                    "-o",
                ])
                .arg(&part)));
            part
        })
        .collect();
    let merged = d.join("merged.exr");
    ok(merge(&parts, &merged));
    assert!(bytes(&merged) == bytes(&exr));

    // Passes are EXR layers only.
    let out = run(rt()
        .arg("render")
        .arg(&scene)
        .args(["--passes", "depth", "-o"])
        .arg(d.join("x.png")));
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn scenes_from_standard_input_and_images_to_standard_output() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let file = d.join("file.png");
    ok(render(
        "scenes/spheres.toml",
        &file,
        &["--width", "40", "--height", "25"],
    ));
    let text = bytes(&repo("scenes/spheres.toml"));
    let mut child = rt()
        .args([
            "render", "-", "-o", "-", "--format", "png", "-q", "--width", "40", "--height", "25",
        ])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::Write;
    child.stdin.take().unwrap().write_all(&text).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(out.stdout == bytes(&file), "stdout is not the file's PNG");

    // EXR to standard output is the file's EXR.
    let exr = d.join("file.exr");
    ok(render(
        "scenes/spheres.toml",
        &exr,
        &["--width", "40", "--height", "25"],
    ));
    let out = ok(run(rt()
        .arg("render")
        .arg(repo("scenes/spheres.toml"))
        .args([
            "-o", "-", "--format", "exr", "-q", "--width", "40", "--height", "25",
        ])));
    assert!(out.stdout == bytes(&exr));

    // Errors in a scene from standard input name it.
    let mut child = rt()
        .args(["check", "-"])
        .stdin(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(b"version = 1\n[camera]\nzoom = \"x\"\n")
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(3));
    assert!(stderr(&out).contains("<stdin>"), "{}", stderr(&out));

    // Standard output needs a format, and takes one image.
    let out = render("scenes/spheres.toml", Path::new("-"), &[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--format"), "{}", stderr(&out));
    let out = render(
        "scenes/blockmovie.toml",
        Path::new("-"),
        &["--format", "png", "--frames", "0-1"],
    );
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn filmic_tiles_merge_and_crop_like_srgb() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let size = [
        "--width",
        "30",
        "--height",
        "20",
        "--tonemap",
        "filmic",
        "--exposure",
        "1",
    ];
    let whole = d.join("whole.png");
    ok(render("scenes/highlights.toml", &whole, &size));
    let parts: Vec<PathBuf> = (0..3)
        .map(|k| {
            let part = d.join(format!("f{k}.exr"));
            let tile = format!("{k}/3");
            let mut args = vec!["--tile", &tile];
            args.extend_from_slice(&size);
            ok(render("scenes/highlights.toml", &part, &args));
            part
        })
        .collect();
    let merged = d.join("merged.png");
    ok(merge(&parts, &merged));
    assert!(bytes(&merged) == bytes(&whole));
    // Not the sRGB image: the curve changes the bytes.
    let srgb = d.join("srgb.png");
    ok(render(
        "scenes/highlights.toml",
        &srgb,
        &[
            "--width",
            "30",
            "--height",
            "20",
            "--tonemap",
            "srgb",
            "--exposure",
            "1",
        ],
    ));
    assert!(bytes(&srgb) != bytes(&whole));
    let crop = d.join("crop.png");
    let mut args = vec!["--region", "5,5,20,15"];
    args.extend_from_slice(&size);
    ok(render("scenes/highlights.toml", &crop, &args));
}
