//! The README's smallest complete program ("Using rt as a library"): a red ball
//! rendered to `ball.png` on 4 threads. `cargo test -p rt-render --example ball`
//! runs it and checks that the README shows this file's program, line for line.

use rt_geom::{Shape, Sphere};
use rt_math::DVec3;
use rt_optics::{ImageSettings, Light, Material, Renderer, Rgb, SceneBuilder, ToneMap};
use rt_render::{OutputFormat, PngCompression};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut b = SceneBuilder::new();
    b.material("red", Material::matte(Rgb::new(0.8, 0.2, 0.2)))?;
    b.shape(
        "ball",
        Shape::Sphere(Sphere::new(DVec3::new(0.0, 0.0, -5.0), 1.0)),
        "red",
    )?;
    b.object("ball")?;
    b.light(Light::Point {
        position: DVec3::new(0.0, 5.0, 0.0),
        colour: Rgb::ONE,
    });
    let scene = b.build();
    let rendered = rt_render::render(&Renderer::new(&scene, ImageSettings::new(320, 240, 2)), 4)?;
    let srgb = ToneMap::Srgb { exposure: 0.0 };
    rt_render::write_image(
        &rendered.film,
        &srgb,
        OutputFormat::Png,
        PngCompression::default(),
        4,
        "ball.png".as_ref(),
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    /// The README's program, as this file holds it above the tests.
    fn readme_program() -> String {
        let readme = include_str!("../../../README.md");
        let section = &readme[readme.find("## Using rt as a library").unwrap()..];
        let start = section.find("```rust\n").unwrap() + "```rust\n".len();
        let end = start + section[start..].find("```").unwrap();
        section[start..end].to_owned()
    }

    #[test]
    fn the_readme_program_is_this_file_and_writes_its_png() {
        let this = include_str!("ball.rs");
        let start = this.find("\n\n").unwrap() + 2;
        let program = &this[start..this.find("\n#[cfg(test)]").unwrap() + 1];
        assert_eq!(
            readme_program().trim_end(),
            program.trim_end(),
            "README.md and examples/ball.rs differ"
        );
        let dir = tempfile::tempdir().unwrap();
        std::env::set_current_dir(dir.path()).unwrap();
        super::main().unwrap();
        let png = std::fs::read(dir.path().join("ball.png")).unwrap();
        let image = image::load_from_memory(&png).unwrap().to_rgb8();
        assert_eq!(image.dimensions(), (320, 240));
        let centre = image.get_pixel(160, 120);
        assert!(centre[0] > centre[1], "the ball is red: {centre:?}");
    }
}
