//! `[sky]` scenes: constant, gradient and image skies read from files (8-bit PNG as
//! sRGB or linear, EXR as linear), their strength and rotation, the sky light's
//! directional lights, and the errors of image files that are missing or are not
//! images (located at the `image` key; the messages snapshotted with the temporary
//! folder's path taken out). The files are written to a temporary folder, since an
//! image is found relative to the scene.

use rt_math::DVec3;
use rt_optics::{Environment, Light, Rgb};
use rt_scene::{ErrorKind, LoadedScene};
use std::path::Path;

/// `body` as `sky.toml` in `dir`, loaded.
fn load(dir: &Path, body: &str) -> Result<LoadedScene, rt_scene::SceneError> {
    let path = dir.join("sky.toml");
    std::fs::write(&path, format!("version = 1\n{body}")).expect("writes the scene");
    rt_scene::load(&path)
}

fn sky(loaded: &LoadedScene) -> &Environment {
    loaded.scene.environment.as_ref().expect("a sky")
}

/// The sRGB curve undone (IEC 61966-2-1), in `f32` as the reader computes it.
fn srgb_to_linear(c: u8) -> f64 {
    let v = f32::from(c) / 255.0;
    f64::from(if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    })
}

#[test]
fn a_plain_background_still_means_what_it_did() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let loaded = load(dir.path(), "[render]\nbackground = [0.1, 0.2, 0.3]\n").expect("loads");
    assert!(loaded.scene.environment.is_none());
    assert_eq!(loaded.scene.background, Rgb::new(0.1, 0.2, 0.3));
    assert_eq!(loaded.scene.escaped(DVec3::Y), Rgb::new(0.1, 0.2, 0.3));
    assert!(loaded.scene.lights.is_empty());
}

#[test]
fn a_gradient_sky_with_its_strength_and_up() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let loaded = load(
        dir.path(),
        "[sky]\n\
         gradient = { zenith = [0.2, 0.4, 0.8], horizon = [1, 1, 1] }\n\
         up = [0, 0, 3]\n\
         strength = 2\n",
    )
    .expect("loads");
    let s = sky(&loaded);
    assert_eq!(s.radiance(DVec3::Z), Rgb::new(0.4, 0.8, 1.6));
    assert_eq!(s.radiance(DVec3::X), Rgb::splat(2.0));
    // The nadir defaults to the horizon's colour.
    assert_eq!(s.radiance(DVec3::NEG_Z), Rgb::splat(2.0));
    // No light-samples, no sky light; no warning of a black image either.
    assert!(loaded.scene.lights.is_empty());
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
}

#[test]
fn light_samples_add_the_sky_lights_after_the_scenes_own() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let loaded = load(
        dir.path(),
        "[sky]\ncolor = [0.5, 0.5, 0.5]\nlight-samples = 100\n\
         [[lights]]\nposition = [0, 10, 0]\n",
    )
    .expect("loads");
    let lights = &loaded.scene.lights;
    assert_eq!(lights.len(), 101);
    assert!(matches!(lights[0], Light::Point { .. }));
    assert_eq!(&lights[1..], sky(&loaded).lights(100).as_slice());
    for light in &lights[1..] {
        let Light::Directional { colour, .. } = *light else {
            panic!("a sky light is directional: {light:?}");
        };
        assert_eq!(colour, Rgb::splat(0.5 * 4.0 / 100.0));
    }
}

#[test]
fn a_png_sky_is_srgb_unless_told_linear_and_turns_by_rotate() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    // Left half 64, right half 192, in all three channels.
    let img = image::RgbImage::from_fn(4, 2, |x, _| image::Rgb([if x < 2 { 64 } else { 192 }; 3]));
    img.save(dir.path().join("halves.png"))
        .expect("writes the image");
    let srgb = load(dir.path(), "[sky]\nimage = \"halves.png\"\n").expect("loads");
    // +x is u = 3/4, the middle of the right half; -x the left half.
    assert_eq!(
        sky(&srgb).radiance(DVec3::X),
        Rgb::splat(srgb_to_linear(192))
    );
    assert_eq!(
        sky(&srgb).radiance(DVec3::NEG_X),
        Rgb::splat(srgb_to_linear(64))
    );
    let linear = load(
        dir.path(),
        "[sky]\nimage = \"halves.png\"\nencoding = \"linear\"\n",
    )
    .expect("loads");
    let want = f64::from(192f32 / 255.0);
    assert_eq!(sky(&linear).radiance(DVec3::X), Rgb::splat(want));
    // Turned half a turn, the halves change places.
    let turned = load(
        dir.path(),
        "[sky]\nimage = \"halves.png\"\nencoding = \"linear\"\nrotate = 180\n",
    )
    .expect("loads");
    let got = sky(&turned).radiance(DVec3::NEG_X);
    assert!((got - Rgb::splat(want)).abs().max_element() < 1e-6, "{got}");
}

#[test]
fn an_exr_sky_is_linear_and_keeps_values_above_one() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let img = image::Rgb32FImage::from_pixel(4, 2, image::Rgb([2.5, 0.5, 0.125]));
    img.save(dir.path().join("bright.exr"))
        .expect("writes the image");
    let loaded = load(
        dir.path(),
        "[sky]\nimage = \"bright.exr\"\nstrength = 2\nlight-samples = 16\n",
    )
    .expect("loads");
    assert_eq!(sky(&loaded).radiance(DVec3::Y), Rgb::new(5.0, 1.0, 0.25));
    assert_eq!(loaded.scene.lights.len(), 16);
    // Said to be sRGB, its values go through the curve.
    let srgb = load(
        dir.path(),
        "[sky]\nimage = \"bright.exr\"\nencoding = \"srgb\"\n",
    )
    .expect("loads");
    let r = sky(&srgb).radiance(DVec3::Y).x;
    assert!(
        (r - ((2.5 + 0.055) / 1.055f64).powf(2.4)).abs() < 1e-5,
        "{r}"
    );
}

/// `err`'s one-line form with `dir` (the temporary folder) written `DIR`.
fn shown(err: &rt_scene::SceneError, dir: &Path) -> String {
    err.one_line()
        .replace(&dir.display().to_string(), "DIR")
        .replace('\\', "/")
}

#[test]
fn a_missing_sky_image_is_an_io_error_at_its_key() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let err = load(dir.path(), "[sky]\nimage = \"nowhere.exr\"\n").expect_err("no such file");
    assert_eq!(err.kind(), ErrorKind::Io);
    assert_eq!(err.line_column(), Some((3, 9)));
    insta::assert_snapshot!(shown(&err, dir.path()));
}

#[test]
fn a_sky_image_that_is_not_an_image_is_invalid_at_its_key() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    std::fs::write(dir.path().join("sky.png"), "not a PNG").expect("writes");
    let err = load(dir.path(), "[sky]\nimage = \"sky.png\"\n").expect_err("not an image");
    assert_eq!(err.kind(), ErrorKind::Invalid);
    assert_eq!(err.line_column(), Some((3, 9)));
    insta::assert_snapshot!(shown(&err, dir.path()));
}
