//! Rough mirrors and rough glass (GGX microfacets): never more light than the smooth
//! surface, spread over directions that depend on the pixel and sample alone,
//! roughness 0 exactly smooth, and a blurred reflection.

use rt_geom::{Aggregate, Cuboid, Plane, Shape, Solid, Sphere};
use rt_math::{DVec3, Ray};
use rt_optics::{Camera, ImageSettings, Light, Material, Renderer, Rgb, Scene, TraceOptions};

fn scene(solids: Vec<Solid>, materials: Vec<Material>, background: Rgb) -> Scene {
    let mut scene = Scene {
        geometry: Aggregate::new(solids),
        materials,
        lights: Vec::<Light>::new().into(),
        background,
        camera: Camera::Zoom { zoom: 1.0 },
        options: TraceOptions::default(),
        environment: None,
    };
    scene.prepare_shadows();
    scene
}

fn floor() -> Solid {
    Solid::leaf(Shape::Plane(Plane::through(DVec3::ZERO, DVec3::Y)), 0)
}

fn seen(scene: &Scene, dir: DVec3, seed: u32) -> Rgb {
    let ray = Ray::new(DVec3::new(0.0, 1.0, 0.0), dir);
    scene.trace_seeded(&ray, seed, &mut Vec::new())
}

#[test]
fn a_rough_mirror_never_returns_more_than_the_smooth_one() {
    // Under a uniform sky (the background), a smooth mirror of gloss g returns g
    // times the sky; a rough one loses what its microfacets mask, and never gains.
    let sky = Rgb::splat(1.0);
    let gloss = Rgb::new(0.9, 0.6, 0.3);
    let smooth = scene(vec![floor()], vec![Material::mirror(gloss)], sky);
    for elevation in [80.0f64, 45.0, 20.0, 5.0] {
        let e = elevation.to_radians();
        let dir = DVec3::new(e.cos(), -e.sin(), 0.0);
        let perfect = seen(&smooth, dir, 1);
        assert_eq!(perfect, gloss * sky);
        for roughness in [0.05, 0.3, 0.7, 1.0] {
            let rough = scene(
                vec![floor()],
                vec![Material::mirror(gloss).with_roughness(roughness, 32)],
                sky,
            );
            for seed in [0, 7, 123_456] {
                let got = seen(&rough, dir, seed);
                assert!(
                    (got - perfect).max_element() <= 1e-12,
                    "roughness {roughness} at {elevation}: {got} > {perfect}"
                );
                // Straight on and slightly rough, almost nothing is lost.
                if elevation >= 45.0 && roughness <= 0.05 {
                    assert!(got.x > 0.98 * perfect.x, "{got}");
                }
            }
        }
    }
}

#[test]
fn rough_glass_keeps_at_most_the_smooth_glass_s_light() {
    // A clear slab in a uniform background: a smooth slab passes and reflects all
    // of it (up to the recursion's cut-offs); a rough one at most that.
    let sky = Rgb::splat(1.0);
    let slab = || {
        Solid::leaf(
            Shape::Cuboid(Cuboid::from_corners(
                DVec3::new(-50.0, -1.0, -50.0),
                DVec3::new(50.0, 0.0, 50.0),
            )),
            0,
        )
    };
    let smooth = scene(vec![slab()], vec![Material::glass(1.5)], sky);
    let dir = DVec3::new(0.5, -1.0, 0.2);
    let all = seen(&smooth, dir, 0);
    assert!(all.x > 0.99 && all.x <= 1.0 + 1e-12, "{all}");
    for roughness in [0.1, 0.5] {
        let rough = scene(
            vec![slab()],
            vec![Material::glass(1.5).with_roughness(roughness, 16)],
            sky,
        );
        let got = seen(&rough, dir, 99);
        assert!(
            got.x <= all.x + 1e-12 && got.x > 0.5,
            "roughness {roughness}: {got}"
        );
    }
}

#[test]
fn roughness_zero_is_the_smooth_surface_and_patterns_follow_the_seed() {
    let gloss = Rgb::splat(0.8);
    let ball = || {
        Solid::leaf(
            Shape::Sphere(Sphere::new(DVec3::new(6.0, 1.0, 0.0), 0.3)),
            1,
        )
    };
    let materials = |m: Material| vec![m, Material::matte(Rgb::ZERO).with_emission(Rgb::ONE)];
    let dir = DVec3::new(3.0, -1.0, 0.0);
    let smooth = scene(
        vec![floor(), ball()],
        materials(Material::mirror(gloss)),
        Rgb::ZERO,
    );
    let zero = scene(
        vec![floor(), ball()],
        materials(Material::mirror(gloss).with_roughness(0.0, 8)),
        Rgb::ZERO,
    );
    // The smooth mirror shows the glowing ball.
    assert_eq!(seen(&smooth, dir, 0), gloss);
    for seed in [0, 1, 2] {
        assert_eq!(seen(&smooth, dir, seed), seen(&zero, dir, seed));
    }
    // A rough one: the same seed, the same bits; another seed, other directions.
    let rough = scene(
        vec![floor(), ball()],
        materials(Material::mirror(gloss).with_roughness(0.4, 4)),
        Rgb::ZERO,
    );
    assert_eq!(seen(&rough, dir, 5), seen(&rough, dir, 5));
    let values: Vec<f64> = (0..8).map(|s| seen(&rough, dir, s).x).collect();
    assert!(values.windows(2).any(|w| w[0] != w[1]), "{values:?}");
}

#[test]
fn a_rough_mirror_blurs_a_reflection_and_renders_the_same_in_any_tiling() {
    // A glowing ball over a mirror floor, seen in the mirror: the smooth mirror
    // shows a sharp disc (pixels are 0 or the full glow times gloss, but for
    // edges), the rough one a blur: lower peak, wider spread, the same total to
    // within the masking loss.
    let gloss = Rgb::splat(1.0);
    let ball = Solid::leaf(
        Shape::Sphere(Sphere::new(DVec3::new(0.0, 1.0, -6.0), 0.5)),
        1,
    );
    let mirror_floor = Solid::leaf(
        Shape::Plane(Plane::through(DVec3::new(0.0, -1.0, 0.0), DVec3::Y)),
        0,
    );
    let glow = Material::matte(Rgb::ZERO).with_emission(Rgb::ONE);
    let render = |mirror: Material| {
        let mut s = scene(
            vec![mirror_floor.clone(), ball.clone()],
            vec![mirror, glow.clone()],
            Rgb::ZERO,
        );
        s.camera = Camera::Zoom { zoom: 1.0 };
        let film = Renderer::new(&s, ImageSettings::new(48, 48, 2)).render();
        // The lower half of the image: the floor and the reflection in it.
        let mut row_sums = Vec::new();
        for y in 30..48 {
            row_sums.push((0..48).map(|x| f64::from(film.pixel(x, y)[0])).sum::<f64>());
        }
        (film, row_sums)
    };
    let (sharp, sharp_rows) = render(Material::mirror(gloss));
    let (blurred, blurred_rows) = render(Material::mirror(gloss).with_roughness(0.3, 8));
    let lit = |rows: &[f64]| rows.iter().filter(|&&r| r > 1e-3).count();
    let peak = |film: &rt_optics::Film| {
        (0..48 * 48)
            .map(|i| film.pixel(i % 48, i / 48)[0])
            .fold(0.0f32, f32::max)
    };
    let (sharp_total, blurred_total): (f64, f64) =
        (sharp_rows.iter().sum(), blurred_rows.iter().sum());
    assert!(
        sharp_total > 1.0,
        "the reflection is in the lower half: {sharp_total}"
    );
    assert!(
        lit(&blurred_rows) > lit(&sharp_rows),
        "{blurred_rows:?} vs {sharp_rows:?}"
    );
    assert!(blurred_total <= sharp_total * 1.05 && blurred_total > 0.5 * sharp_total);
    assert!(peak(&sharp) >= peak(&blurred));
    // Tiles and threads cannot change it: pixel by pixel equals the whole render.
    let s = scene(
        vec![mirror_floor, ball],
        vec![Material::mirror(gloss).with_roughness(0.3, 8), glow],
        Rgb::ZERO,
    );
    let r = Renderer::new(&s, ImageSettings::new(48, 48, 2));
    for (x, y) in [(24, 40), (20, 36), (30, 44)] {
        assert_eq!(r.pixel(x, y), blurred.pixel(x, y));
    }
}
