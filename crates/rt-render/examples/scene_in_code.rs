//! A scene built in code and rendered with rt-render: the original program's first
//! demo (`scenes/sphere.toml`: a red matte sphere under a green-yellow light, seen by
//! the zoom camera), with no scene file. Its image is bit for bit the one the TOML
//! file renders (`cargo test -p rt-render --example scene_in_code` checks it).
//!
//! Run it with `cargo run --release -p rt-render --example scene_in_code [OUT.png]`.

use rt_geom::{Shape, Sphere};
use rt_math::DVec3;
use rt_optics::{
    Camera, Compat, ImageSettings, Light, Material, Renderer, Rgb, Scene, SceneBuilder, ToneMap,
};
use rt_render::{OutputFormat, PngCompression};

/// The scene of `scenes/sphere.toml`.
fn sphere_scene() -> Scene {
    let mut b = SceneBuilder::new();
    b.material("red", Material::matte(Rgb::new(0.6, 0.2, 0.2)))
        .expect("a new name");
    b.shape(
        "ball",
        Shape::Sphere(Sphere::new(DVec3::new(0.0, 0.0, -40.0), 5.5)),
        "red",
    )
    .expect("a known material");
    b.object("ball").expect("a declared solid");
    b.light(Light::Point {
        position: DVec3::new(-30.0, 120.0, 10.0),
        colour: Rgb::new(0.5, 1.0, 0.3),
    });
    b.camera(Camera::Zoom { zoom: 3.0 });
    b.build()
}

/// Its image: 400 x 400, one sample a pixel, by the original program's rules.
fn settings() -> ImageSettings {
    ImageSettings::new(400, 400, 1).with_compat(Compat::Original)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "sphere-in-code.png".into());
    let scene = sphere_scene();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let rendered = rt_render::render(&Renderer::new(&scene, settings()), threads)?;
    rt_render::write_image(
        &rendered.film,
        &ToneMap::OriginalNormalize,
        OutputFormat::Png,
        PngCompression::default(),
        threads,
        std::path::Path::new(&out),
    )?;
    println!("wrote {out}: {} samples", rendered.samples);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scene_in_code_renders_the_bits_of_the_scene_file() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/sphere.toml");
        let loaded = rt_scene::load(&path).expect("the demo loads");
        assert_eq!(loaded.image, settings());
        let from_file = rt_render::render(&Renderer::new(&loaded.scene, loaded.image), 2).unwrap();
        let in_code = rt_render::render(&Renderer::new(&sphere_scene(), settings()), 2).unwrap();
        assert!(from_file.film.max_component() > 0.0);
        assert!(in_code.film == from_file.film, "the images differ");
        // And so are the PNG files, tone map included.
        let png = |film| {
            rt_render::png_bytes(
                film,
                &ToneMap::OriginalNormalize,
                PngCompression::default(),
                1,
            )
            .unwrap()
        };
        assert!(png(&in_code.film) == png(&from_file.film));
    }
}
