//! The Blinn-Phong highlight against the formula: its peak where the half vector
//! meets the normal, its height, its falloff and shadow, glass that shows it, and
//! materials without one shading exactly as before.

use rt_geom::{Aggregate, Plane, Shape, Solid, Sphere};
use rt_math::{DVec3, Ray};
use rt_optics::{Camera, Light, Material, Rgb, Scene, TraceOptions};

fn scene(solids: Vec<Solid>, materials: Vec<Material>, lights: Vec<Light>) -> Scene {
    let mut scene = Scene {
        geometry: Aggregate::new(solids),
        materials,
        lights: lights.into(),
        background: Rgb::ZERO,
        environment: None,
        camera: Camera::Zoom { zoom: 1.0 },
        options: TraceOptions::default(),
    };
    scene.prepare_shadows();
    scene
}

fn floor(tag: u32) -> Solid {
    Solid::leaf(Shape::Plane(Plane::through(DVec3::ZERO, DVec3::Z)), tag)
}

/// The light an eye at `eye` sees at `(x, 0, 0)` on the floor.
fn seen(scene: &Scene, eye: DVec3, x: f64) -> Rgb {
    let ray = Ray::new(eye, DVec3::new(x, 0.0, 0.0) - eye);
    scene.trace(&ray, Rgb::ONE, &mut Vec::new())
}

#[test]
fn the_highlight_peaks_where_the_half_vector_meets_the_normal_at_the_formula_s_height() {
    // A black floor with a highlight only, sunlight from the upper left at 45 degrees
    // (no falloff) and an eye up and to the right: the half vector is the normal at
    // the origin, where the eye sees the sun's mirror image.
    let specular = Rgb::new(0.8, 0.5, 0.2);
    let shiny = Material::matte(Rgb::ZERO).with_highlight(specular, 40.0);
    let sun = Light::Directional {
        direction: DVec3::new(1.0, 0.0, -1.0),
        colour: Rgb::new(1.0, 0.9, 0.8),
    };
    let scene = scene(vec![floor(0)], vec![shiny], vec![sun]);
    let eye = DVec3::new(1.0, 0.0, 1.0);
    let peak = seen(&scene, eye, 0.0);
    let expected = specular * Rgb::new(1.0, 0.9, 0.8);
    assert!(
        (peak - expected).abs().max_element() < 1e-12,
        "{peak} vs {expected}"
    );
    // Away from the origin it falls, on both sides, as (n . h)^40.
    let mut previous = peak.x;
    for i in 1..=20 {
        let x = 0.01 * f64::from(i);
        let right = seen(&scene, eye, x).x;
        let left = seen(&scene, eye, -x).x;
        assert!(right < previous && left < peak.x, "x = {x}");
        previous = right;
        // The formula at that point.
        let v = (eye - DVec3::new(x, 0.0, 0.0)).normalize();
        let l = DVec3::new(-1.0, 0.0, 1.0).normalize();
        let h = (v + l).normalize();
        let want = 0.8 * h.z.powf(40.0);
        assert!((right - want).abs() < 1e-12, "x = {x}: {right} vs {want}");
    }
}

#[test]
fn a_point_light_s_highlight_falls_off_and_is_shadowed_like_the_matte_term() {
    let plastic = Material::matte(Rgb::splat(0.5)).with_highlight(Rgb::splat(0.3), 20.0);
    let light = Light::Point {
        position: DVec3::new(-1.0, 0.0, 1.0),
        colour: Rgb::ONE,
    };
    let lit = scene(vec![floor(0)], vec![plastic.clone()], vec![light]);
    let eye = DVec3::new(1.0, 0.0, 1.0);
    // At the origin: matte 0.5 cos / d^2 with cos = 1/sqrt 2, d^2 = 2; highlight
    // 0.3 (n . h)^20 / d^2 with n . h = 1.
    let want = 0.5 * std::f64::consts::FRAC_1_SQRT_2 / 2.0 + 0.3 / 2.0;
    let got = seen(&lit, eye, 0.0);
    assert!(
        (got - Rgb::splat(want)).abs().max_element() < 1e-12,
        "{got} vs {want}"
    );
    // A ball between the light and the origin takes both terms away.
    let ball = Solid::leaf(
        Shape::Sphere(Sphere::new(DVec3::new(-0.5, 0.0, 0.5), 0.1)),
        1,
    );
    let shadowed = scene(
        vec![floor(0), ball],
        vec![plastic, Material::matte(Rgb::ONE)],
        vec![light],
    );
    assert_eq!(seen(&shadowed, eye, 0.0), Rgb::ZERO);
}

#[test]
fn glass_shows_its_highlight_and_no_highlight_changes_nothing() {
    let light = Light::Point {
        position: DVec3::new(-1.0, 0.0, 1.0),
        colour: Rgb::ONE,
    };
    let eye = DVec3::new(1.0, 0.0, 1.0);
    let glass = Material::glass(1.5);
    let plain = scene(vec![floor(0)], vec![glass.clone()], vec![light]);
    let shiny = scene(
        vec![floor(0)],
        vec![glass.with_highlight(Rgb::splat(0.6), 100.0)],
        vec![light],
    );
    let gain = seen(&shiny, eye, 0.0) - seen(&plain, eye, 0.0);
    assert!(
        (gain - Rgb::splat(0.3)).abs().max_element() < 1e-12,
        "{gain}"
    );
    // Zero strength is the material without a highlight, bit for bit.
    let matte = Material::matte(Rgb::new(0.3, 0.6, 0.9));
    let a = scene(vec![floor(0)], vec![matte.clone()], vec![light]);
    let b = scene(
        vec![floor(0)],
        vec![matte.with_highlight(Rgb::ZERO, 7.0)],
        vec![light],
    );
    for i in -10..=10 {
        let x = 0.1 * f64::from(i);
        assert_eq!(seen(&a, eye, x), seen(&b, eye, x));
    }
}
