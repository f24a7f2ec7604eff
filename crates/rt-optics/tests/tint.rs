//! Coloured glass by Beer-Lambert: light through a slab of known thickness keeps
//! `exp(-absorption thickness)` per channel, and a clear material changes nothing.

use rt_geom::{Aggregate, Cuboid, Shape, Solid};
use rt_math::{DVec3, Ray};
use rt_optics::{Camera, Material, Rgb, Scene, TraceOptions};

/// A slab `z` in `-thickness..0`, wide in x and y, of `material`, against a white
/// background, in air of index 1.
fn slab(material: Material, thickness: f64) -> Scene {
    let cuboid = Cuboid::from_corners(
        DVec3::new(-100.0, -100.0, -thickness),
        DVec3::new(100.0, 100.0, 0.0),
    );
    Scene {
        geometry: Aggregate::new(vec![Solid::leaf(Shape::Cuboid(cuboid), 0)]),
        materials: vec![material],
        lights: Default::default(),
        background: Rgb::ONE,
        environment: None,
        camera: Camera::Zoom { zoom: 1.0 },
        options: TraceOptions {
            ambient_ior: 1.0,
            ..TraceOptions::default()
        },
    }
}

fn through(scene: &Scene, dir: DVec3) -> Rgb {
    scene.trace(
        &Ray::new(DVec3::new(0.0, 0.0, 5.0), dir),
        Rgb::ONE,
        &mut Vec::new(),
    )
}

#[test]
fn a_slab_of_known_thickness_transmits_the_beer_lambert_fraction() {
    // Index 1 inside too: no bending and no Fresnel reflection, so all that is lost
    // is absorbed.
    let tint = Rgb::new(0.8, 0.5, 0.25);
    let glass = Material::glass(1.0).with_tint(tint, 1.0);
    for thickness in [0.5, 1.0, 2.0, 3.0] {
        let got = through(&slab(glass.clone(), thickness), DVec3::NEG_Z);
        let want = Rgb::new(
            tint.x.powf(thickness),
            tint.y.powf(thickness),
            tint.z.powf(thickness),
        );
        // To the rays' offsets off the surfaces (a few 1e-9 of travel).
        assert!(
            (got - want).abs().max_element() < 1e-8,
            "thickness {thickness}: {got} vs {want}"
        );
    }
    // A slanted ray travels thickness / cos inside.
    let dir = DVec3::new(0.6, 0.0, -0.8);
    let got = through(&slab(glass, 1.0), dir);
    let want = 0.8f64.powf(1.0 / 0.8);
    assert!((got.x - want).abs() < 1e-8, "{got}");
}

#[test]
fn clear_glass_is_untouched_and_a_tint_of_one_absorbs_nothing() {
    let clear = through(&slab(Material::glass(1.0), 2.0), DVec3::NEG_Z);
    assert_eq!(clear, Rgb::ONE);
    let white = Material::glass(1.0).with_tint(Rgb::ONE, 1.0);
    assert_eq!(white.absorption, Rgb::ZERO);
    assert_eq!(through(&slab(white, 2.0), DVec3::NEG_Z), Rgb::ONE);
    // Real glass: the tint multiplies what the clear slab gives.
    let clear = through(&slab(Material::glass(1.5), 2.0), DVec3::NEG_Z);
    let tinted = through(
        &slab(
            Material::glass(1.5).with_tint(Rgb::new(0.5, 1.0, 1.0), 1.0),
            2.0,
        ),
        DVec3::NEG_Z,
    );
    assert!(
        tinted.x < clear.x && tinted.y == clear.y,
        "{tinted} vs {clear}"
    );
}
