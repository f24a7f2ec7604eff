//! The optics model against what can be worked out by hand: the matte formula, a
//! mirror against the mirrored scene, a glass slab's transmission series, energy
//! conservation, total internal reflection, nested media, shadow rules, directional
//! and sphere lights, and the thin-lens camera.

use crate::common;

use common::surface;
use proptest::prelude::*;
use rt_geom::{Aggregate, Cuboid, Hit, Plane, Ring, SetOp, Shape, Solid, Sphere, Transform};
use rt_math::{DVec2, DVec3, Ray};
use rt_optics::sampling::lens_sample;
use rt_optics::{
    Camera, Film, ImageSettings, Light, LookAt, Material, Renderer, Rgb, Scene, ShadowRule,
    ThinLens, Tile, TraceOptions, fresnel_reflectance,
};

fn ball(center: DVec3, radius: f64, tag: u32) -> Solid {
    Solid::leaf(Shape::Sphere(Sphere::new(center, radius)), tag)
}

fn slab(a: DVec3, b: DVec3, tag: u32) -> Solid {
    Solid::leaf(Shape::Cuboid(Cuboid::from_corners(a, b)), tag)
}

fn half_space(point: DVec3, normal: DVec3, tag: u32) -> Solid {
    Solid::leaf(Shape::Plane(Plane::through(point, normal)), tag)
}

/// Clear glass (or water, ...): no matte, no gloss, fully transparent.
fn clear(ior: f64) -> Material {
    Material {
        matte: Rgb::ZERO,
        gloss: Rgb::ZERO,
        opacity: 0.0,
        ior,
        ..Material::DEFAULT
    }
}

/// An opaque perfect mirror.
fn mirror() -> Material {
    Material {
        matte: Rgb::ZERO,
        gloss: Rgb::ONE,
        ..Material::DEFAULT
    }
}

fn scene(solids: Vec<Solid>, materials: Vec<Material>, lights: Vec<Light>) -> Scene {
    Scene {
        geometry: Aggregate::new(solids),
        materials,
        lights: lights.into(),
        background: Rgb::ZERO,
        environment: None,
        camera: Camera::Zoom { zoom: 1.0 },
        options: TraceOptions::default(),
    }
}

fn render(scene: &Scene, width: u32, height: u32, aa: u32) -> Film {
    Renderer::new(scene, ImageSettings::new(width, height, aa)).render()
}

fn bits(film: &Film) -> Vec<[u32; 3]> {
    film.pixels().iter().map(|p| p.map(f32::to_bits)).collect()
}

/// A surface record for a point on a surface, for asking about the light there.
fn look_at(eye: DVec3, target: DVec3, vfov_degrees: f64) -> LookAt {
    LookAt {
        eye,
        target,
        up: DVec3::Y,
        vfov_degrees,
    }
}

/// A white matte sphere under one point light: every pixel is
/// `colour * max(0, n . L^) / |L|^2`, computed here from a plain quadratic, to the
/// precision of the `f32` film (the two `f64` values differ by rounding only, so their
/// `f32` roundings are equal or one ulp apart).
#[test]
fn matte_sphere_follows_cosine_and_inverse_square() {
    let (centre, radius) = (DVec3::new(0.0, 0.0, -10.0), 3.0);
    let (position, colour) = (DVec3::new(4.0, 6.0, -2.0), Rgb::new(20.0, 10.0, 5.0));
    let s = scene(
        vec![ball(centre, radius, 0)],
        vec![Material::DEFAULT],
        vec![Light::Point { position, colour }],
    );
    let (w, h) = (41, 41);
    let film = render(&s, w, h, 1);
    let (mut lit, mut dark) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let ray = s.camera.ray(f64::from(x) + 0.5, f64::from(y) + 0.5, w, h);
            let oc = ray.origin - centre;
            let a = ray.dir.length_squared();
            let b = oc.dot(ray.dir);
            let disc = b * b - a * (oc.length_squared() - radius * radius);
            if disc.abs() < 1e-9 * b * b {
                continue; // grazing: hit or miss is decided by rounding
            }
            let expected = if disc < 0.0 {
                Rgb::ZERO
            } else {
                let p = ray.at((-b - disc.sqrt()) / a);
                let n = (p - centre) / radius;
                let l = position - p;
                colour * n.dot(l.normalize()).max(0.0) / l.length_squared()
            };
            if expected.x > 0.0 {
                lit += 1;
            } else {
                dark += 1;
            }
            let got = film.pixel(x, y);
            for c in 0..3 {
                let e = expected[c] as f32;
                assert!(
                    (got[c] - e).abs() <= 1.2e-7 * e.abs(),
                    "pixel ({x}, {y}) channel {c}: {} vs {e}",
                    got[c]
                );
            }
        }
    }
    assert!(lit > 200 && dark > 200, "lit {lit}, dark {dark}");
}

/// A perfect mirror floor shows the mirrored scene. Scene A: two spheres above the
/// mirror `y = 0`, lit from straight above by a directional light. Scene B: no floor;
/// the spheres and their mirror images, lit from above and (for the images) from
/// straight below.
///
/// What is exactly comparable: Whitted tracing sends no light by way of a mirror, so
/// in A each sphere is lit by the real light only. In B each image must then be lit by
/// the mirrored light only: with vertical lights every sphere shadows its own image
/// from the opposite light (same footprint), so that holds. Pixels that see a sphere
/// or the sky directly then agree bit for bit (same ray, same hit, same light sum),
/// and so do sky pixels seen in the mirror (weight exactly 1 times the background).
/// Pixels of spheres seen in the mirror agree to rounding only: A's mirror ray starts
/// at the floor point stepped off by `1e-9 (1 + |p|)`, B's ray comes from the eye, so
/// their hit points differ in the last digits; we ask for `1e-6` relative.
#[test]
fn mirror_floor_shows_the_mirrored_scene() {
    let spheres = [
        (DVec3::new(0.5, 1.5, -8.0), 1.0, 0),
        (DVec3::new(-1.5, 1.0, -6.0), 0.6, 1),
    ];
    let materials = vec![
        Material::DEFAULT,
        Material::matte(Rgb::new(0.3, 0.8, 0.5)),
        mirror(),
    ];
    let down = Light::Directional {
        direction: DVec3::NEG_Y,
        colour: Rgb::new(0.9, 0.8, 0.7),
    };
    let up = Light::Directional {
        direction: DVec3::Y,
        colour: Rgb::new(0.9, 0.8, 0.7),
    };
    let camera = Camera::LookAt(look_at(
        DVec3::new(0.0, 2.0, 4.0),
        DVec3::new(0.0, 0.3, -8.0),
        50.0,
    ));
    let background = Rgb::new(0.1, 0.2, 0.3);

    let mut solids_a: Vec<Solid> = spheres.iter().map(|&(c, r, t)| ball(c, r, t)).collect();
    solids_a.push(half_space(DVec3::ZERO, DVec3::Y, 2));
    let mut a = scene(solids_a, materials.clone(), vec![down]);
    a.camera = camera;
    a.background = background;

    let flip = DVec3::new(1.0, -1.0, 1.0);
    let solids_b = spheres
        .iter()
        .flat_map(|&(c, r, t)| [ball(c, r, t), ball(c * flip, r, t)])
        .collect();
    let mut b = scene(solids_b, materials, vec![down, up]);
    b.camera = camera;
    b.background = background;

    let (w, h) = (64, 48);
    let (fa, fb) = (render(&a, w, h, 1), render(&b, w, h, 1));
    let (mut exact, mut mirrored_sphere) = (0, 0);
    let mut scratch = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let (pa, pb) = (fa.pixel(x, y), fb.pixel(x, y));
            if pa == pb {
                exact += 1;
            }
            for c in 0..3 {
                assert!(
                    (pa[c] - pb[c]).abs() <= 1e-6 * pb[c].abs() + 1e-7,
                    "pixel ({x}, {y}): {pa:?} vs {pb:?}"
                );
            }
            let ray = a.camera.ray(f64::from(x) + 0.5, f64::from(y) + 0.5, w, h);
            let hit = a
                .geometry
                .closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch);
            if hit.is_some_and(|h| h.tag == 2) && pa != background.as_vec3().to_array() {
                mirrored_sphere += 1;
            }
        }
    }
    assert!(
        mirrored_sphere > 60,
        "{mirrored_sphere} mirrored sphere pixels"
    );
    assert!(exact > (w * h) as usize / 2, "{exact} pixels bit for bit");
}

/// A glass slab (`n = 1.5` in vacuum) at normal incidence before a lit wall. Each face
/// reflects `R = ((n1 - n2) / (n1 + n2))^2 = 0.04`; light bouncing `k` times back and
/// forth inside carries `(1 - R)^2 R^(2k)`, so the slab transmits `(1 - R)^2 / (1 - R^2)`
/// when the recursion follows every inner reflection, and the truncated series when
/// the depth limit or the intensity cutoff stops it.
#[test]
fn glass_slab_transmits_the_fresnel_series() {
    let wall = half_space(DVec3::new(0.0, 0.0, -10.0), DVec3::Z, 0);
    let glass = slab(
        DVec3::new(-50.0, -50.0, -6.0),
        DVec3::new(50.0, 50.0, -5.0),
        1,
    );
    let materials = vec![Material::DEFAULT, clear(1.5)];
    let light = Light::Point {
        position: DVec3::new(2.0, 3.0, -7.0),
        colour: Rgb::new(10.0, 20.0, 30.0),
    };
    let bare = scene(vec![wall.clone()], materials.clone(), vec![light]);
    let mut with = scene(vec![wall, glass], materials, vec![light]);
    let axis = Ray::new(DVec3::ZERO, DVec3::NEG_Z);
    let mut scratch = Vec::new();
    let behind = bare.trace(&axis, Rgb::ONE, &mut scratch);
    assert!(behind.min_element() > 0.0);
    let through = |s: &Scene, scratch: &mut Vec<Hit>| s.trace(&axis, Rgb::ONE, scratch) / behind;

    let r: f64 = ((1.0 - 1.5) / (1.0 + 1.5)) * ((1.0 - 1.5) / (1.0 + 1.5));
    assert!((fresnel_reflectance(1.0, 1.5, 1.0, 1.0) - r).abs() < 1e-16);
    let close = |got: Rgb, want: f64| (got - Rgb::splat(want)).abs().max_element() < 1e-12;

    // The original's limits: the ray after two inner reflections still carries
    // (1 - R) R^2 = 0.0015 > 0.001, the next one (1 - R) R^3 < 0.001 is dropped.
    let got = through(&with, &mut scratch);
    assert!(close(got, (1.0 - r).powi(2) * (1.0 + r * r)), "{got}");
    // The centre pixel of a render (whose ray is `axis`) is the same number, in f32.
    let film = render(&with, 21, 21, 1);
    let want = with.trace(&axis, Rgb::ONE, &mut scratch);
    assert_eq!(film.pixel(10, 10), want.as_vec3().to_array());

    // Every inner reflection followed: the whole geometric series.
    with.options.min_intensity = 0.0;
    with.options.max_depth = 200;
    let got = through(&with, &mut scratch);
    assert!(close(got, (1.0 - r).powi(2) / (1.0 - r * r)), "{got}");

    // Glass in a medium of its own index reflects nothing.
    with.options.ambient_ior = 1.5;
    assert!(close(through(&with, &mut scratch), 1.0));
    with.options.ambient_ior = 1.0;

    // Depth: the wall is reached by the third ray (depth 2).
    with.options.max_depth = 2;
    assert!(close(through(&with, &mut scratch), (1.0 - r).powi(2)));
    with.options.max_depth = 1;
    assert_eq!(through(&with, &mut scratch), Rgb::ZERO);
}

/// The Fresnel reflectance against Fresnel's sine and tangent laws,
/// `Rs = sin²(θi - θt) / sin²(θi + θt)`, `Rp = tan²(θi - θt) / tan²(θi + θt)`: the p term
/// vanishes at Brewster's angle `tan θB = n2 / n1`, and all is reflected at grazing.
#[test]
fn fresnel_reflectance_follows_the_sine_and_tangent_laws() {
    for (n1, n2) in [(1.0, 1.5), (1.5, 1.0), (1.333, 2.419)] {
        for degrees in [5.0, 20.0, 35.0, 40.0, 60.0, 80.0] {
            let ti = f64::to_radians(degrees);
            let sin_t = n1 / n2 * ti.sin();
            if sin_t >= 1.0 {
                continue;
            }
            let tt = sin_t.asin();
            let rs = ((ti - tt).sin() / (ti + tt).sin()).powi(2);
            let rp = ((ti - tt).tan() / (ti + tt).tan()).powi(2);
            let got = fresnel_reflectance(n1, n2, ti.cos(), tt.cos());
            assert!(
                (got - 0.5 * (rs + rp)).abs() < 1e-14,
                "{n1} {n2} {degrees}: {got}"
            );
        }
        let brewster = (n2 / n1).atan();
        let tt = (n1 / n2 * brewster.sin()).asin();
        let rs = ((brewster - tt).sin() / (brewster + tt).sin()).powi(2);
        let got = fresnel_reflectance(n1, n2, brewster.cos(), tt.cos());
        assert!((got - 0.5 * rs).abs() < 1e-14);
    }
    assert!((fresnel_reflectance(1.0, 1.5, 0.0, (1.0 - 1.0 / 2.25f64).sqrt()) - 1.0).abs() < 1e-15);
}

/// Materials with the balance rule (`matte + gloss <= 1`), any opacity and index.
fn any_material() -> impl Strategy<Value = Material> {
    let unit = || prop_oneof![Just(0.0), Just(1.0), 0.0..=1.0f64];
    (
        [unit(), unit(), unit()],
        [unit(), unit(), unit()],
        unit(),
        unit(),
        1.0..2.5f64,
    )
        .prop_map(|(m, g, balance, opacity, ior)| Material {
            opacity,
            ior,
            ..Material::balanced(Rgb::from(m), Rgb::from(g), balance)
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Energy is never created. Every surface splits a ray's intensity into
    /// `opacity * matte` (lit by the lights), `T R + opacity * gloss` (mirror) and
    /// `(1 - R) T` (refraction), which sum to at most 1 under the balance rule; so no
    /// pixel exceeds the larger of the background and the most light any surface point
    /// can receive, `Σ colour / d_min^2` (`d_min`: the light's distance to the nearest
    /// surface). With no light, that is a furnace: nothing brighter than the sky.
    #[test]
    fn energy_is_never_created(
        materials in prop::collection::vec(any_material(), 4),
        with_light in any::<bool>(),
        transparent_shadows in any::<bool>(),
    ) {
        let spheres = [
            (DVec3::new(-1.2, 0.0, -6.0), 1.0),
            (DVec3::new(1.2, 0.3, -6.5), 0.8),
            (DVec3::new(0.0, -1.2, -5.0), 0.7),
        ];
        let bite = Solid::csg(
            SetOp::Difference,
            ball(spheres[2].0, spheres[2].1, 2),
            slab(DVec3::new(-0.3, -1.5, -5.5), DVec3::new(0.3, -0.6, -4.0), 3),
        );
        let solids = vec![
            ball(spheres[0].0, spheres[0].1, 0),
            ball(spheres[1].0, spheres[1].1, 1),
            bite,
            half_space(DVec3::new(0.0, -2.0, 0.0), DVec3::Y, 3),
        ];
        let (position, colour) = (DVec3::new(0.0, 4.0, -3.0), Rgb::new(20.0, 30.0, 10.0));
        let lights = if with_light { vec![Light::Point { position, colour }] } else { vec![] };
        let mut s = scene(solids, materials, lights);
        s.background = Rgb::new(0.4, 0.6, 0.8);
        s.camera = Camera::Zoom { zoom: 1.2 };
        if transparent_shadows {
            s.options.shadows = ShadowRule::Transparent;
        }
        let d_min = spheres
            .iter()
            .map(|&(c, r)| (position - c).length() - r)
            .fold(position.y + 2.0, f64::min);
        let brightest = if with_light { colour / (d_min * d_min) } else { Rgb::ZERO };
        let bound = s.background.max(brightest);
        let film = render(&s, 16, 12, 1);
        for p in film.pixels() {
            for c in 0..3 {
                prop_assert!(f64::from(p[c]) <= bound[c] * (1.0 + 1e-6), "{p:?} > {bound}");
            }
        }
    }
}

/// The lossless furnace: clear glass and a perfect mirror under a uniform sky pass
/// all of it on (less what the cutoff and depth limit drop), and never more.
#[test]
fn lossless_furnace_keeps_the_sky() {
    let solids = vec![
        ball(DVec3::new(-1.2, 0.0, -6.0), 1.0, 0),
        ball(DVec3::new(1.2, 0.3, -6.5), 0.8, 1),
        slab(DVec3::new(-0.5, -1.5, -5.5), DVec3::new(0.5, -0.6, -4.0), 0),
        half_space(DVec3::new(0.0, -2.0, 0.0), DVec3::Y, 2),
    ];
    let mut s = scene(solids, vec![clear(1.55), clear(2.4), mirror()], vec![]);
    s.background = Rgb::new(0.4, 0.6, 0.8);
    let film = render(&s, 24, 18, 1);
    let mut lowest = f64::INFINITY;
    for p in film.pixels() {
        for c in 0..3 {
            let ratio = f64::from(p[c]) / s.background[c];
            assert!(ratio <= 1.0 + 1e-6, "{p:?}");
            lowest = lowest.min(ratio);
        }
    }
    assert!(lowest > 0.95, "the darkest pixel keeps {lowest} of the sky");
}

/// Total internal reflection: a ray inside glass (`n = 1.5`, critical angle 41.8°)
/// meeting the surface at 60° is reflected entirely. The glass is the half-space
/// `y <= 0`, with a lit white ball above where a refracted ray would go.
#[test]
fn total_internal_reflection_reflects_everything() {
    let solids = vec![
        half_space(DVec3::ZERO, DVec3::Y, 0),
        ball(DVec3::new(0.0, 8.0, 0.0), 6.0, 1),
    ];
    let light = Light::Point {
        position: DVec3::new(0.0, 1.0, 0.0),
        colour: Rgb::splat(5.0),
    };
    let mut s = scene(solids, vec![clear(1.5), Material::DEFAULT], vec![light]);
    s.background = Rgb::new(0.25, 0.5, 0.75);
    let mut scratch = Vec::new();
    let ray_at = |degrees: f64| {
        let a = f64::to_radians(degrees);
        Ray::new(
            DVec3::new(-3.0, -1.0, 0.0),
            DVec3::new(a.sin(), a.cos(), 0.0),
        )
    };

    let ray = ray_at(60.0);
    let hit = s
        .geometry
        .closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch)
        .unwrap();
    assert!(!hit.entering);
    let bounce = s.bounce(&ray, &hit, 1.5);
    assert_eq!(bounce.refracted, None);
    assert_eq!(bounce.reflectance, 1.0);
    assert_eq!(bounce.reflected_weight, Rgb::ONE);
    let a = 60f64.to_radians();
    assert!((bounce.reflected.dir - DVec3::new(a.sin(), -a.cos(), 0.0)).length() < 1e-15);
    // The mirror ray runs down into the glass for ever: the sky, at full weight.
    assert_eq!(
        s.trace_in(&ray, Rgb::ONE, 1.5, 0, &mut scratch),
        s.background
    );

    // Either side of the critical angle.
    let critical = (1.0f64 / 1.5).asin().to_degrees();
    for (degrees, total) in [(critical - 0.01, false), (critical + 0.01, true)] {
        let ray = ray_at(degrees);
        let hit = s
            .geometry
            .closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch)
            .unwrap();
        assert_eq!(s.bounce(&ray, &hit, 1.5).refracted.is_none(), total);
    }

    // Below it, Snell's law and the Fresnel split; the lit ball shows through.
    let ray = ray_at(20.0);
    let hit = s
        .geometry
        .closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch)
        .unwrap();
    let bounce = s.bounce(&ray, &hit, 1.5);
    let refraction = bounce.refracted.unwrap();
    let sin_t = 1.5 * 20f64.to_radians().sin();
    let cos_t = (1.0 - sin_t * sin_t).sqrt();
    assert!((refraction.ray.dir - DVec3::new(sin_t, cos_t, 0.0)).length() < 1e-14);
    assert_eq!(refraction.ior, 1.0);
    let r = fresnel_reflectance(1.5, 1.0, 20f64.to_radians().cos(), cos_t);
    assert!((bounce.reflectance - r).abs() < 1e-15 && r > 0.0 && r < 0.2);
    assert!((refraction.weight - (1.0 - r)).abs() < 1e-15);
    let seen = s.trace_in(&ray, Rgb::ONE, 1.5, 0, &mut scratch);
    assert!(seen.x > r * s.background.x + 0.01, "{seen}");
}

/// Follows a ray's refractions (the scene must be clear, with no total reflection on
/// the way): each leg's ray and the index of the medium it travels in.
fn refracted_path(s: &Scene, mut ray: Ray, mut ior: f64) -> Vec<(Ray, f64)> {
    let mut scratch = Vec::new();
    let mut legs = vec![(ray, ior)];
    while let Some(hit) = s
        .geometry
        .closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch)
    {
        let refraction = s.bounce(&ray, &hit, ior).refracted.expect("no TIR here");
        (ray, ior) = (refraction.ray, refraction.ior);
        legs.push((ray, ior));
        assert!(legs.len() < 20, "the ray should leave");
    }
    legs
}

/// Glass inside water, as parallel slabs: the medium index is carried along, so each
/// leg obeys `n_i sin θ_i = sin θ_0`, the ray leaves parallel to how it came in, and
/// its offset is `Σ thickness_i tan θ_i`. Had the medium been forgotten at the inner
/// faces (ambient instead of water), the glass leg would have `sin θ = sin θ_0 /
/// (1.333 * 1.55)` and the last water leg `sin θ_0`. Listing order does not matter:
/// the innermost solid names the medium.
#[test]
fn glass_inside_water_slabs_carry_the_medium() {
    let water = || {
        slab(
            DVec3::new(-20.0, -20.0, -12.0),
            DVec3::new(20.0, 20.0, -2.0),
            1,
        )
    };
    let glass = || {
        slab(
            DVec3::new(-10.0, -10.0, -8.0),
            DVec3::new(10.0, 10.0, -5.0),
            2,
        )
    };
    let materials = vec![Material::DEFAULT, clear(1.333), clear(1.55)];
    for solids in [vec![water(), glass()], vec![glass(), water()]] {
        let s = scene(solids, materials.clone(), vec![]);
        let a0 = 30f64.to_radians();
        let dir = DVec3::new(a0.sin(), 0.0, -a0.cos());
        let legs = refracted_path(&s, Ray::new(DVec3::ZERO, dir), 1.0);
        let iors: Vec<f64> = legs.iter().map(|l| l.1).collect();
        assert_eq!(iors, [1.0, 1.333, 1.55, 1.333, 1.0]);
        for (ray, n) in &legs {
            let d = ray.dir.normalize();
            assert!((n * d.x - a0.sin()).abs() < 1e-14, "n {n}: sin {}", d.x);
        }
        let (last, _) = legs[4];
        assert!((last.dir.normalize() - dir).length() < 1e-14);
        let tan = |n: f64| {
            let s = a0.sin() / n;
            s / (1.0 - s * s).sqrt()
        };
        let x_exit = 2.0 * tan(1.0) + 7.0 * tan(1.333) + 3.0 * tan(1.55);
        assert!((last.origin.x - x_exit).abs() < 1e-8, "{}", last.origin.x);
        assert!((last.origin.z + 12.0).abs() < 1e-7);
    }
}

/// Glass inside water, as concentric balls (among decoys, so the scene's tree answers
/// the containment queries): the indices go 1, 1.333, 1.55, 1.333, 1, and each leg
/// keeps Bouguer's invariant `n |(o - c) x d^|` (Snell's law in a spherically
/// symmetric medium: `n r sin θ` is constant along the ray).
#[test]
fn glass_inside_water_balls_carry_the_medium() {
    let centre = DVec3::new(0.0, 0.0, -10.0);
    let mut solids = vec![ball(centre, 3.0, 1), ball(centre, 1.2, 2)];
    for i in 0..10 {
        solids.push(ball(
            DVec3::new(f64::from(i) * 3.0 - 15.0, 20.0, -30.0),
            1.0,
            0,
        ));
    }
    let s = scene(
        solids,
        vec![Material::DEFAULT, clear(1.333), clear(1.55)],
        vec![],
    );
    let start = Ray::new(DVec3::ZERO, DVec3::new(0.04, 0.05, -1.0));
    let legs = refracted_path(&s, start, 1.0);
    let iors: Vec<f64> = legs.iter().map(|l| l.1).collect();
    assert_eq!(iors, [1.0, 1.333, 1.55, 1.333, 1.0]);
    let invariant =
        |(ray, n): &(Ray, f64)| n * (ray.origin - centre).cross(ray.dir.normalize()).length();
    let b0 = invariant(&legs[0]);
    assert!(b0 > 0.5);
    // Each leg starts 1e-8 off the surface (along the radius), which moves the
    // invariant by about that much.
    for leg in &legs {
        assert!(
            (invariant(leg) - b0).abs() < 1e-7,
            "{} vs {b0}",
            invariant(leg)
        );
    }
}

/// The material at a point: innermost solid, set operators, complements, groups,
/// meshes, transforms.
#[test]
fn tag_at_names_the_material_inside() {
    let c = DVec3::ZERO;
    let big = ball(c, 3.0, 1);
    let small = ball(c, 1.0, 2);
    let both = Aggregate::new(vec![big.clone(), small.clone()]);
    assert_eq!(both.tag_at(DVec3::new(0.5, 0.0, 0.0)), Some(2));
    assert_eq!(both.tag_at(DVec3::new(2.0, 0.0, 0.0)), Some(1));
    assert_eq!(both.tag_at(DVec3::new(4.0, 0.0, 0.0)), None);
    let sea = Aggregate::new(vec![half_space(c, DVec3::Y, 3), small.clone()]);
    assert_eq!(sea.tag_at(DVec3::new(0.0, -0.5, 0.0)), Some(2));
    assert_eq!(sea.tag_at(DVec3::new(0.0, -1.5, 0.0)), Some(3));

    let hole = Solid::csg(SetOp::Difference, big.clone(), small.clone());
    assert_eq!(hole.tag_at(DVec3::new(2.0, 0.0, 0.0)), Some(1));
    assert_eq!(hole.tag_at(DVec3::new(0.5, 0.0, 0.0)), None);
    let union = Solid::csg(SetOp::Union, small.clone(), big.clone());
    assert_eq!(union.tag_at(DVec3::new(0.5, 0.0, 0.0)), Some(2));
    assert_eq!(union.tag_at(DVec3::new(2.0, 0.0, 0.0)), Some(1));
    let lens = Solid::csg(SetOp::Intersection, big.clone(), ball(DVec3::X, 3.0, 4));
    assert_eq!(lens.tag_at(DVec3::new(-2.5, 0.0, 0.0)), None);
    assert_eq!(lens.tag_at(DVec3::new(0.5, 0.0, 0.0)), Some(1));
    assert_eq!(
        small.clone().complement().tag_at(DVec3::new(5.0, 0.0, 0.0)),
        None
    );
    let group = Solid::group(vec![small.clone(), big.clone()]);
    assert_eq!(group.tag_at(DVec3::new(2.0, 0.0, 0.0)), Some(1));
    let moved = small.transformed(Transform::translate(DVec3::new(10.0, 0.0, 0.0)));
    assert_eq!(moved.tag_at(DVec3::new(10.5, 0.0, 0.0)), Some(2));
    assert_eq!(moved.tag_at(DVec3::new(0.5, 0.0, 0.0)), None);
    let ico = rt_geom::mesh::polyhedra::icosahedron(c, 1.0)
        .unwrap()
        .with_tag(5)
        .build()
        .unwrap();
    let ico = Solid::Mesh(std::sync::Arc::new(ico));
    assert_eq!(ico.tag_at(DVec3::new(0.1, 0.2, 0.0)), Some(5));
    assert_eq!(ico.tag_at(DVec3::new(3.0, 0.0, 0.0)), None);
    let disc = Solid::leaf(Shape::Ring(Ring::disc(2.0)), 6);
    assert_eq!(disc.tag_at(DVec3::ZERO), None);
}

/// A transparent disc in a water ball does not trap the ray in the disc's index: a
/// surface with no inside leaves the medium as it was.
#[test]
fn a_clear_disc_keeps_the_medium() {
    let disc = Solid::leaf(Shape::Ring(Ring::disc(2.0)), 2)
        .transformed(Transform::translate(DVec3::new(0.0, 0.0, -10.0)));
    let s = scene(
        vec![ball(DVec3::new(0.0, 0.0, -10.0), 4.0, 1), disc],
        vec![Material::DEFAULT, clear(1.333), clear(1.9)],
        vec![],
    );
    let legs = refracted_path(&s, Ray::new(DVec3::ZERO, DVec3::new(0.05, 0.0, -1.0)), 1.0);
    let iors: Vec<f64> = legs.iter().map(|l| l.1).collect();
    assert_eq!(iors, [1.0, 1.333, 1.333, 1.0]);
}

/// Shadows. The floor point under a light, with something in between: the opaque
/// rule blocks it whatever it is; the transparent rule multiplies by the transparency
/// `T = 1 - opacity` once per surface crossed: `T²` through a slab, `T` through a disc
/// (one surface), `T` from inside a clear ball (the shadow ray leaves it once); an
/// opaque solid still blocks.
#[test]
fn shadows_block_or_attenuate() {
    let floor_point = surface(DVec3::ZERO, DVec3::Y);
    let light = Light::Point {
        position: DVec3::new(0.0, 5.0, 0.0),
        colour: Rgb::new(25.0, 50.0, 75.0),
    };
    let tinted = Material {
        opacity: 0.4,
        ..Material::DEFAULT
    };
    let materials = vec![Material::DEFAULT, tinted, Material::DEFAULT];
    let mut scratch = Vec::new();
    let open =
        scene(vec![], materials.clone(), vec![light]).direct_light(&floor_point, &mut scratch);
    assert!((open - Rgb::new(1.0, 2.0, 3.0)).abs().max_element() < 1e-14);
    let t = 1.0 - 0.4;
    let cases = [
        (
            slab(DVec3::new(-2.0, 2.0, -2.0), DVec3::new(2.0, 2.5, 2.0), 1),
            t * t,
        ),
        (
            Solid::leaf(Shape::Ring(Ring::disc(1.0)), 1)
                .transformed(Transform::rotate_about(DVec3::ZERO, DVec3::X, 90.0).unwrap())
                .transformed(Transform::translate(DVec3::new(0.0, 2.0, 0.0))),
            t,
        ),
        (ball(DVec3::ZERO, 1.0, 1), t),
        (ball(DVec3::new(0.0, 2.0, 0.0), 0.5, 2), 0.0),
    ];
    for (blocker, factor) in cases {
        let mut s = scene(vec![blocker], materials.clone(), vec![light]);
        assert_eq!(s.direct_light(&floor_point, &mut scratch), Rgb::ZERO);
        s.options.shadows = ShadowRule::Transparent;
        let got = s.direct_light(&floor_point, &mut scratch);
        assert!(
            (got - open * factor).abs().max_element() < 1e-12,
            "{got} vs {factor}"
        );
    }
}

/// A directional light: `colour * max(0, n . (-direction^))`, no falloff, shadowed by
/// anything along the way to infinity.
#[test]
fn directional_light_has_no_falloff() {
    let colour = Rgb::new(0.5, 1.0, 2.0);
    let light = Light::Directional {
        direction: DVec3::new(1.0, -2.0, 0.0),
        colour,
    };
    let mut scratch = Vec::new();
    let s = scene(vec![], vec![Material::DEFAULT], vec![light]);
    let cos = 2.0 / 5f64.sqrt();
    for point in [DVec3::ZERO, DVec3::new(100.0, -50.0, 3.0)] {
        let got = s.direct_light(&surface(point, DVec3::Y), &mut scratch);
        assert!((got - colour * cos).abs().max_element() < 1e-14);
    }
    assert_eq!(
        s.direct_light(&surface(DVec3::ZERO, DVec3::NEG_Y), &mut scratch),
        Rgb::ZERO
    );
    // A ball far up the light's path still shadows.
    let far = ball(DVec3::new(-500.0, 1000.0, 0.0), 1.0, 0);
    let s = scene(vec![far], vec![Material::DEFAULT], vec![light]);
    assert_eq!(
        s.direct_light(&surface(DVec3::ZERO, DVec3::Y), &mut scratch),
        Rgb::ZERO
    );
}

/// A sphere light: a point light when degenerate, a point light's value from far away
/// (to the quadrature error of its samples), and a penumbra between full light and
/// full shadow under an occluder.
#[test]
fn sphere_light_casts_a_penumbra() {
    let colour = Rgb::splat(36.0);
    let centre = DVec3::new(0.0, 6.0, 0.0);
    let area = Light::Sphere {
        centre,
        radius: 1.0,
        colour,
        samples: 128,
        visible: false,
    };
    let point = Light::Point {
        position: centre,
        colour,
    };
    let mut scratch = Vec::new();
    let light_at = |s: &Scene, x: f64, scratch: &mut Vec<Hit>| {
        s.direct_light(&surface(DVec3::new(x, 0.0, 0.0), DVec3::Y), scratch)
            .x
    };

    // Degenerate: bit for bit the point light.
    let degenerate = [
        Light::Sphere {
            centre,
            radius: 0.0,
            colour,
            samples: 64,
            visible: false,
        },
        Light::Sphere {
            centre,
            radius: 1.0,
            colour,
            samples: 1,
            visible: false,
        },
    ];
    let as_point = scene(vec![], vec![Material::DEFAULT], vec![point]);
    for light in degenerate {
        let s = scene(vec![], vec![Material::DEFAULT], vec![light]);
        for x in [0.0, 1.0, 7.0] {
            assert_eq!(
                light_at(&s, x, &mut scratch),
                light_at(&as_point, x, &mut scratch)
            );
        }
    }

    // Far away it shines like its centre.
    let open = scene(vec![], vec![Material::DEFAULT], vec![area]);
    for x in [0.0, 20.0, 60.0] {
        let (a, p) = (
            light_at(&open, x, &mut scratch),
            light_at(&as_point, x, &mut scratch),
        );
        assert!((a / p - 1.0).abs() < 0.02, "x {x}: {a} vs {p}");
    }

    // An opaque ball between: umbra under it, full light far out, penumbra between.
    let shaded = scene(
        vec![ball(DVec3::new(0.0, 2.0, 0.0), 1.0, 0)],
        vec![Material::DEFAULT],
        vec![area],
    );
    assert_eq!(light_at(&shaded, 0.0, &mut scratch), 0.0);
    assert_eq!(
        light_at(&shaded, 8.0, &mut scratch),
        light_at(&open, 8.0, &mut scratch)
    );
    let mut penumbra = 0;
    for k in 0..=160 {
        let x = f64::from(k) * 0.05;
        let (got, full) = (
            light_at(&shaded, x, &mut scratch),
            light_at(&open, x, &mut scratch),
        );
        assert!((0.0..=full).contains(&got));
        if got > 0.02 * full && got < 0.98 * full {
            penumbra += 1;
        }
    }
    assert!(penumbra > 10, "{penumbra} points in the penumbra");
    // The point light's shadow is hard: no penumbra at all.
    let hard = scene(
        vec![ball(DVec3::new(0.0, 2.0, 0.0), 1.0, 0)],
        vec![Material::DEFAULT],
        vec![point],
    );
    for k in 0..=160 {
        let x = f64::from(k) * 0.05;
        let got = light_at(&hard, x, &mut scratch);
        assert!(got == 0.0 || got == light_at(&as_point, x, &mut scratch));
    }
}

/// A scene with every stochastic-looking feature: a sphere light, transparent shadows,
/// glass, a mirror and a thin lens.
fn showcase() -> Scene {
    let solids = vec![
        ball(DVec3::new(-1.0, 0.0, -6.0), 1.0, 1),
        ball(DVec3::new(1.3, -0.3, -7.5), 0.7, 2),
        half_space(DVec3::new(0.0, -1.0, 0.0), DVec3::Y, 0),
    ];
    let materials = vec![
        Material::matte(Rgb::new(0.8, 0.7, 0.6)),
        clear(1.55),
        Material {
            opacity: 0.5,
            ..Material::balanced(Rgb::new(0.9, 0.2, 0.2), Rgb::ONE, 0.3)
        },
    ];
    let lights = vec![
        Light::Sphere {
            centre: DVec3::new(2.0, 5.0, -3.0),
            radius: 1.5,
            colour: Rgb::splat(30.0),
            samples: 24,
            visible: false,
        },
        Light::Directional {
            direction: DVec3::new(-0.3, -1.0, -0.2),
            colour: Rgb::splat(0.2),
        },
    ];
    let mut s = scene(solids, materials, lights);
    s.background = Rgb::new(0.05, 0.1, 0.2);
    s.options.shadows = ShadowRule::Transparent;
    s.camera = Camera::ThinLens(ThinLens {
        view: look_at(DVec3::new(0.0, 0.5, 1.0), DVec3::new(0.0, 0.0, -6.0), 45.0),
        aperture_radius: 0.15,
        focus_distance: 7.0,
    });
    s
}

/// Renders are the same bits on every run and however the image is cut up.
#[test]
fn renders_are_identical_across_runs_and_tiles() {
    let s = showcase();
    let renderer = Renderer::new(&s, ImageSettings::new(37, 23, 2));
    let whole = renderer.render();
    assert_eq!(bits(&whole), bits(&renderer.render()));
    let mut tiled = renderer.film();
    for tile in tiled.tiles(7) {
        let mut out = vec![[0.0; 3]; tile.len()];
        renderer.render_tile(tile, &mut out);
        tiled.put_tile(tile, &out);
    }
    assert_eq!(bits(&whole), bits(&tiled));
    let mut banded = renderer.film();
    for (tile, out) in banded.bands_mut(5) {
        renderer.render_tile(tile, out);
    }
    assert_eq!(bits(&whole), bits(&banded));
    // One pixel alone, too.
    let (x, y) = (17, 11);
    let single = Tile {
        x,
        y,
        width: 1,
        height: 1,
    };
    let mut out = [[0.0; 3]];
    renderer.render_tile(single, &mut out);
    assert_eq!(out[0], whole.pixel(x, y));
    assert!(whole.max_component() > 0.0);
}

/// The thin lens: every lens position's ray through a film position meets the plane
/// of focus at the pinhole ray's point (sharp), and misses it elsewhere (blur).
#[test]
fn thin_lens_focuses_its_plane() {
    let view = look_at(DVec3::new(1.0, 2.0, 3.0), DVec3::new(0.0, 0.0, -10.0), 40.0);
    let focus_distance = 8.0;
    let camera = Camera::ThinLens(ThinLens {
        view,
        aperture_radius: 0.5,
        focus_distance,
    });
    let forward = (view.target - view.eye).normalize();
    let plane_at = |d: f64| half_space(view.eye + d * forward, -forward, 0);
    let in_focus = Aggregate::new(vec![plane_at(focus_distance)]);
    let beyond = Aggregate::new(vec![plane_at(2.0 * focus_distance)]);
    let (w, h) = (64, 48);
    let mut scratch = Vec::new();
    let mut lens_points: Vec<DVec2> = (0..64).map(|k| lens_sample(5, 3, k, 8)).collect();
    lens_points.extend([DVec2::X, DVec2::NEG_Y, DVec2::new(0.6, 0.8), DVec2::ZERO]);
    for (fx, fy) in [(32.0, 24.0), (0.5, 0.5), (63.2, 10.7), (5.0, 47.9)] {
        let pinhole = camera.ray(fx, fy, w, h);
        assert_eq!(pinhole, Camera::LookAt(view).ray(fx, fy, w, h));
        let sharp = in_focus
            .closest_hit(&pinhole, 0.0, f64::INFINITY, &mut scratch)
            .unwrap()
            .point;
        let far = beyond
            .closest_hit(&pinhole, 0.0, f64::INFINITY, &mut scratch)
            .unwrap()
            .point;
        let mut spread: f64 = 0.0;
        for &lens in &lens_points {
            let ray = camera.ray_through_lens(fx, fy, lens, w, h);
            let offset = ray.origin - view.eye;
            assert!(offset.length() <= 0.5 + 1e-12 && offset.dot(forward).abs() < 1e-12);
            let p = in_focus
                .closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch)
                .unwrap()
                .point;
            assert!((p - sharp).length() < 1e-12, "{p} vs {sharp}");
            let q = beyond
                .closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch)
                .unwrap()
                .point;
            spread = spread.max((q - far).length());
        }
        // Twice the focus distance: the blur circle has the aperture's radius.
        assert!(spread > 0.45 && spread < 0.5 + 1e-9, "spread {spread}");
    }
}

/// With a zero aperture the thin lens is the pinhole camera, bit for bit, image and
/// all.
#[test]
fn zero_aperture_is_the_pinhole_camera() {
    let mut s = showcase();
    let Camera::ThinLens(lens) = s.camera else {
        unreachable!("the showcase has a thin lens");
    };
    let settings = ImageSettings::new(32, 24, 3);
    s.camera = Camera::LookAt(lens.view);
    let pinhole = Renderer::new(&s, settings).render();
    s.camera = Camera::ThinLens(ThinLens {
        aperture_radius: 0.0,
        ..lens
    });
    assert!(!s.camera.has_aperture());
    let closed = Renderer::new(&s, settings).render();
    assert_eq!(bits(&pinhole), bits(&closed));
    let ray = s
        .camera
        .ray_through_lens(3.3, 4.4, DVec2::new(0.7, -0.2), 32, 24);
    assert_eq!(ray, Camera::LookAt(lens.view).ray(3.3, 4.4, 32, 24));
    // And an open lens does change the picture.
    s.camera = Camera::ThinLens(lens);
    assert_ne!(bits(&pinhole), bits(&Renderer::new(&s, settings).render()));
}

/// Adaptive supersampling: the same bits however the image is cut up and whether a
/// pixel is asked alone; every pixel is either exactly its full-supersampling value
/// (refined) or exactly its probe sample, the single-sample render at the probe
/// positions (for odd `aa`, the pixel centres: the `aa = 1` image); fewer samples
/// are traced; and the image stays close to the full one.
#[test]
fn adaptive_supersampling_refines_edges_only() {
    // A pinhole: with a lens, the probe's lens position depends on `aa`.
    let mut s = showcase();
    s.camera = Camera::LookAt(look_at(
        DVec3::new(0.0, 0.5, 1.0),
        DVec3::new(0.0, 0.0, -6.0),
        45.0,
    ));
    let full_settings = ImageSettings::new(45, 31, 3);
    let full = Renderer::new(&s, full_settings).render();
    let centres = Renderer::new(&s, ImageSettings::new(45, 31, 1)).render();
    let adaptive = Renderer::new(
        &s,
        ImageSettings {
            adaptive: Some(0.05),
            ..full_settings
        },
    );
    let whole = adaptive.render();
    let (mut traced, mut probe_rows) = (0, 0);
    let mut banded = adaptive.film();
    for (tile, out) in banded.bands_mut(4) {
        traced += adaptive.render_tile(tile, out).samples;
        probe_rows += u64::from((tile.y + tile.height + 1).min(31) - tile.y.saturating_sub(1));
    }
    assert_eq!(bits(&whole), bits(&banded));
    let mut tiled = adaptive.film();
    for tile in tiled.tiles(5) {
        let mut out = vec![[0.0; 3]; tile.len()];
        adaptive.render_tile(tile, &mut out);
        tiled.put_tile(tile, &out);
    }
    assert_eq!(bits(&whole), bits(&tiled));
    // Pixels equal to both (flat background) could be either.
    let (mut refined, mut probed, mut either) = (0, 0, 0);
    for y in 0..31 {
        for x in 0..45 {
            let p = whole.pixel(x, y);
            assert_eq!(p, adaptive.pixel(x, y), "({x}, {y}) alone");
            if p == full.pixel(x, y) {
                refined += 1;
                either += u64::from(p == centres.pixel(x, y));
            } else {
                assert_eq!(p, centres.pixel(x, y), "({x}, {y})");
                probed += 1;
            }
        }
    }
    assert!(
        refined > 50 && probed > 200,
        "{refined} refined, {probed} probed"
    );
    // The probes of bands of 4 rows, with a row above and below, plus 8 more samples
    // for each refined pixel.
    let probes = probe_rows * 45;
    assert!(
        (probes + (refined - either) * 8..=probes + refined * 8).contains(&traced),
        "{traced} samples: {probes} probes, {refined} refined of which {either} also probes"
    );
    assert!(traced < adaptive.sample_count() * 3 / 5, "{traced} samples");
    let max = full.max_component();
    let worst = full
        .pixels()
        .iter()
        .zip(whole.pixels())
        .map(|(a, b)| (0..3).map(|c| (a[c] - b[c]).abs()).fold(0.0, f32::max))
        .fold(0.0, f32::max);
    assert!(worst < 0.25 * max, "worst difference {worst} of {max}");
}

/// The same points and triangles as `m`, without vertex normals.
fn flat_copy(m: &rt_geom::Mesh) -> rt_geom::Mesh {
    let mut b = rt_geom::MeshBuilder::new();
    for (i, &p) in m.points().iter().enumerate() {
        b.add_point(i, p).unwrap();
    }
    for t in 0..m.triangle_count() {
        b.add_triangle(m.triangle(t)).unwrap();
    }
    b.build().unwrap()
}

/// Renders 20 x 20 rays at a unit sphere around `centre` lit by a white point light at
/// `light`, and returns the number of lit hits (away from the terminator) and the
/// worst relative difference there between `s`'s colour and the true sphere's
/// `n . L^ / |L|²` at the hit point.
fn radial_shading_error(s: &Scene, centre: DVec3, light: DVec3) -> (usize, f64) {
    let mut scratch = Vec::new();
    let (mut worst, mut seen) = (0.0f64, 0);
    for k in 0..400 {
        let (u, v) = (
            f64::from(k % 20) / 20.0 - 0.5,
            f64::from(k / 20) / 20.0 - 0.5,
        );
        let ray = Ray::new(DVec3::ZERO, centre + DVec3::new(2.2 * u, 2.2 * v, 0.0));
        let Some(hit) = s
            .geometry
            .closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch)
        else {
            continue;
        };
        let to_light = light - hit.point;
        let truth =
            (hit.point - centre).normalize().dot(to_light.normalize()) / to_light.length_squared();
        if truth <= 1e-3 {
            continue; // the terminator, where facets cast their own shadows
        }
        seen += 1;
        let got = s.trace(&ray, Rgb::ONE, &mut scratch).x;
        worst = worst.max((got - truth).abs() / truth);
    }
    (seen, worst)
}

/// Smooth shading: a geodesic sphere with its radial vertex normals, moved and turned,
/// lit by one point light, is shaded with the radial direction at each hit point
/// (Phong's interpolation of radial normals over a flat triangle gives exactly that
/// direction), so to rounding as `n . L^ / |L|²` of a true sphere there, where the same
/// triangles shaded flat are off by tens of percent; and a glass one, bending rays
/// about its smooth normals, shows a floor behind it much as a glass ball does.
#[test]
fn vertex_normals_shade_meshes_smoothly() {
    use rt_geom::mesh::polyhedra;
    let smooth = polyhedra::icosphere(DVec3::ZERO, 1.0, 2)
        .unwrap()
        .build()
        .unwrap();
    let flat = flat_copy(&smooth);
    assert!(smooth.vertex_normals().is_some() && flat.vertex_normals().is_none());
    let centre = DVec3::new(0.3, -0.2, -6.0);
    let place = |mesh: rt_geom::Mesh| {
        Solid::Mesh(std::sync::Arc::new(mesh))
            .transformed(
                Transform::rotate_about(DVec3::ZERO, DVec3::new(1.0, 2.0, 0.5), 33.0).unwrap(),
            )
            .transformed(Transform::translate(centre))
    };
    let light = DVec3::new(4.0, 5.0, 2.0);
    let lit = |mesh| {
        scene(
            vec![place(mesh)],
            vec![Material::matte(Rgb::ONE)],
            vec![Light::Point {
                position: light,
                colour: Rgb::ONE,
            }],
        )
    };
    let (smooth_scene, flat_scene) = (lit(smooth), lit(flat));
    let (seen, worst_smooth) = radial_shading_error(&smooth_scene, centre, light);
    let (_, worst_flat) = radial_shading_error(&flat_scene, centre, light);
    assert!(seen > 100, "{seen} lit pixels");
    assert!(worst_smooth < 1e-9, "smooth: {worst_smooth}");
    assert!(worst_flat > 0.1, "flat: {worst_flat}");

    // Glass: the view through it of a lit floor, against a true glass ball's.
    let mut scratch = Vec::new();
    let glass = |solid: Solid| {
        scene(
            vec![solid, half_space(DVec3::new(0.0, -1.2, 0.0), DVec3::Y, 1)],
            vec![clear(1.5), Material::matte(Rgb::ONE)],
            vec![Light::Point {
                position: light,
                colour: Rgb::splat(40.0),
            }],
        )
    };
    let mesh_of = |normals: bool| {
        let m = polyhedra::icosphere(DVec3::ZERO, 1.0, 3)
            .unwrap()
            .build()
            .unwrap();
        if normals { m } else { flat_copy(&m) }
    };
    let ball = glass(ball(centre, 1.0, 0));
    let smooth = glass(place(mesh_of(true)));
    let flat = glass(place(mesh_of(false)));
    let (mut off_smooth, mut off_flat, mut total) = (0.0, 0.0, 0.0);
    for k in 0..900 {
        let (u, v) = (
            f64::from(k % 30) / 30.0 - 0.5,
            f64::from(k / 30) / 30.0 - 0.5,
        );
        let ray = Ray::new(DVec3::ZERO, centre + DVec3::new(1.6 * u, 1.6 * v, 0.0));
        let truth = ball.trace(&ray, Rgb::ONE, &mut scratch).x;
        total += truth;
        off_smooth += (smooth.trace(&ray, Rgb::ONE, &mut scratch).x - truth).abs();
        off_flat += (flat.trace(&ray, Rgb::ONE, &mut scratch).x - truth).abs();
    }
    // Measured: 0.8% and 13% of the total.
    assert!(total > 0.0);
    assert!(
        off_smooth < 0.02 * total && off_smooth * 5.0 < off_flat,
        "smooth {off_smooth}, flat {off_flat} of {total}"
    );
}

/// Smooth shading anywhere in a solid's tree: the smooth geodesic sphere of
/// [`vertex_normals_shade_meshes_smoothly`] as a member of a group, the second operand
/// of a union, and deep inside groups and set operations under transforms at every
/// level, each time beside a flat copy of itself (another mesh, numbered before it),
/// is shaded with the radial direction to rounding. A hit that found the wrong mesh
/// would be shaded flat, off by tens of percent.
#[test]
fn meshes_shade_smoothly_inside_groups_and_set_operations() {
    use rt_geom::mesh::polyhedra;
    let smooth = std::sync::Arc::new(
        polyhedra::icosphere(DVec3::ZERO, 1.0, 2)
            .unwrap()
            .build()
            .unwrap(),
    );
    let flat = std::sync::Arc::new(flat_copy(&smooth));
    let centre = DVec3::new(0.3, -0.2, -6.0);
    let turn = Transform::rotate_about(DVec3::ZERO, DVec3::new(1.0, 2.0, 0.5), 33.0).unwrap();
    // The smooth sphere about the origin, turned; the flat one far off, behind and
    // below (out of the light's way).
    let sphere = || Solid::Mesh(std::sync::Arc::clone(&smooth)).transformed(turn);
    let far = || {
        Solid::Mesh(std::sync::Arc::clone(&flat))
            .transformed(Transform::translate(DVec3::new(-6.0, -6.0, -10.0)))
    };
    let cube = || {
        Solid::leaf(Shape::Cuboid(Cuboid::from_half_sizes(0.3, 0.3, 0.3)), 0)
            .transformed(Transform::translate(DVec3::new(5.0, -5.0, -8.0)))
    };
    let nudge = Transform::rotate_about(DVec3::ZERO, DVec3::Z, 17.0).unwrap();
    let cases = [
        ("group", Solid::group(vec![far(), sphere()])),
        ("union", Solid::csg(SetOp::Union, far(), sphere())),
        (
            "nested",
            Solid::group(vec![
                cube(),
                Solid::csg(
                    SetOp::Union,
                    far(),
                    Solid::group(vec![far(), sphere().transformed(nudge)])
                        .transformed(nudge.then(&nudge).then(&nudge)),
                ),
            ]),
        ),
    ];
    let light = DVec3::new(4.0, 5.0, 2.0);
    for (name, solid) in cases {
        let s = scene(
            vec![solid.transformed(Transform::translate(centre))],
            vec![Material::matte(Rgb::ONE)],
            vec![Light::Point {
                position: light,
                colour: Rgb::ONE,
            }],
        );
        let (seen, worst) = radial_shading_error(&s, centre, light);
        assert!(seen > 100, "{name}: {seen} lit pixels");
        assert!(worst < 1e-9, "{name}: off by {worst}");
    }
}

/// The intensity cutoff applies to the matte term as it does to rays: light that
/// would reach the eye with a weight `opacity * matte * intensity` whose every
/// component is below `min_intensity` is not gathered (no shadow rays are cast for
/// it), and is gathered from the cutoff up, or for any weight with the cutoff off.
#[test]
fn a_matte_term_below_the_intensity_cutoff_is_dropped() {
    // The axis ray meets the ball at (0, 0, -4) head on, 5 from the light: the light
    // there is 25 / 5^2 = 1, so a lit pixel is the matte weight itself.
    let light = Light::Point {
        position: DVec3::new(0.0, 0.0, 1.0),
        colour: Rgb::splat(25.0),
    };
    let axis = Ray::new(DVec3::ZERO, DVec3::NEG_Z);
    let mut scratch = Vec::new();
    let seen = |matte: f64, opacity: f64, min_intensity: f64, scratch: &mut Vec<Hit>| {
        let material = Material {
            matte: Rgb::new(matte, 0.0, 0.0),
            opacity,
            ..Material::DEFAULT
        };
        let mut s = scene(
            vec![ball(DVec3::new(0.0, 0.0, -5.0), 1.0, 0)],
            vec![material],
            vec![light],
        );
        s.options.min_intensity = min_intensity;
        s.trace(&axis, Rgb::ONE, scratch)
    };
    let close = |got: Rgb, want: f64| (got - Rgb::new(want, 0.0, 0.0)).abs().max_element() < 1e-12;
    // Opaque: the weight is the matte colour.
    assert_eq!(seen(0.0009, 1.0, 0.001, &mut scratch), Rgb::ZERO);
    assert!(close(seen(0.001, 1.0, 0.001, &mut scratch), 0.001));
    assert!(close(seen(0.0011, 1.0, 0.001, &mut scratch), 0.0011));
    assert!(close(seen(0.0009, 1.0, 0.0, &mut scratch), 0.0009));
    // Half transparent: the weight is halved, so a matte of 0.0019 is dropped (the ray
    // through the ball still goes on, and finds nothing behind it).
    assert_eq!(seen(0.0019, 0.5, 0.001, &mut scratch), Rgb::ZERO);
    assert!(close(seen(0.0021, 0.5, 0.001, &mut scratch), 0.5 * 0.0021));
}
