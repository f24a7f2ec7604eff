//! Lights you can see and glowing materials: a visible light's radiance, seen
//! directly, in a mirror and through glass, is the one whose illumination of a small
//! patch matches a point light of the same power; the parallelogram light's soft
//! light; `emission` seen but not sampled; invisible lights stay unseen.

use crate::common;

use common::surface;
use rt_geom::{Aggregate, Plane, Shape, Solid};
use rt_math::{DVec3, Ray};
use rt_optics::sampling::spherical_fibonacci;
use rt_optics::{Camera, Light, Material, Rgb, Scene, TraceOptions};

fn scene(solids: Vec<Solid>, materials: Vec<Material>, lights: Vec<Light>) -> Scene {
    let mut scene = Scene {
        geometry: Aggregate::new(solids),
        materials,
        lights: lights.into(),
        background: Rgb::ZERO,
        camera: Camera::Zoom { zoom: 1.0 },
        options: TraceOptions::default(),
        environment: None,
    };
    scene.prepare_shadows();
    scene
}

fn trace(scene: &Scene, from: DVec3, dir: DVec3) -> Rgb {
    scene.trace(&Ray::new(from, dir), Rgb::ONE, &mut Vec::new())
}

/// The illumination of a white patch at `point` facing `normal` by what it *sees*:
/// `(1 / π) ∫ L(ω) cos θ dω` over its hemisphere, with `L` traced along each of
/// `n` spherical Fibonacci directions (equal solid angles `4 π / n`). This is what
/// the matte term must equal if the seen radiance and the sampled light agree.
fn seen_illumination(scene: &Scene, point: DVec3, normal: DVec3, n: u32) -> Rgb {
    let mut sum = Rgb::ZERO;
    for i in 0..n {
        let w = spherical_fibonacci(i, n);
        let cos = w.dot(normal);
        if cos > 0.0 {
            sum += trace(scene, point, w) * cos;
        }
    }
    sum * (4.0 / f64::from(n))
}

fn close(a: Rgb, b: Rgb, rel: f64) -> bool {
    (a - b).abs().max_element() <= rel * b.abs().max_element()
}

#[test]
fn a_visible_sphere_light_shows_the_radiance_of_a_point_light_of_its_power() {
    let colour = Rgb::new(20.0, 10.0, 5.0);
    let (centre, r) = (DVec3::new(0.0, 0.0, 10.0), 0.5);
    let light = Light::Sphere {
        centre,
        radius: r,
        colour,
        samples: 1024,
        visible: true,
    };
    let s = scene(vec![], vec![], vec![light]);
    // Seen straight on and off centre: colour / r².
    let le = colour / (r * r);
    assert_eq!(light.radiance(), le);
    assert_eq!(trace(&s, DVec3::ZERO, DVec3::Z), le);
    assert_eq!(trace(&s, DVec3::ZERO, DVec3::new(0.03, 0.02, 1.0)), le);
    assert_eq!(trace(&s, DVec3::ZERO, DVec3::new(0.2, 0.0, 1.0)), Rgb::ZERO);
    // From inside the ball nothing is seen of it.
    assert_eq!(trace(&s, centre, DVec3::X), Rgb::ZERO);

    // A patch facing it at distance d: the point light of the same colour gives
    // colour / d². The sampled ball (1024 points) gives it to 0.1%, and the light
    // the patch sees (the radiance times the solid angle, by quadrature over
    // 400,000 directions, of which about 250 meet the ball) to 1.5%.
    let d = 10.0;
    let point_light = colour / (d * d);
    let at = surface(DVec3::ZERO, DVec3::Z);
    let sampled = s.direct_light(&at, &mut Vec::new());
    assert!(
        close(sampled, point_light, 1e-3),
        "{sampled} vs {point_light}"
    );
    let seen = seen_illumination(&s, DVec3::ZERO, DVec3::Z, 400_000);
    assert!(close(seen, point_light, 0.015), "{seen} vs {point_light}");
    // The closed form of what it sees: (1/π) Le π sin² α = Le (r / d)².
    assert!(close(le * (r / d).powi(2), point_light, 1e-12));
}

#[test]
fn a_visible_light_is_seen_in_a_mirror_and_through_glass_and_hidden_behind_solids() {
    let colour = Rgb::splat(8.0);
    let light = Light::Sphere {
        centre: DVec3::new(0.0, 4.0, 0.0),
        radius: 1.0,
        colour,
        samples: 16,
        visible: true,
    };
    let le = light.radiance();
    // A mirror floor at y = 0 of gloss 0.5, seen from (0, 2, 4) at the point whose
    // mirror ray goes to the light's centre (0, 4, 0): (0, 0, 8/3).
    let mirror = Material::mirror(Rgb::splat(0.5));
    let floor = Solid::leaf(Shape::Plane(Plane::through(DVec3::ZERO, DVec3::Y)), 0);
    let s = scene(vec![floor], vec![mirror], vec![light]);
    let eye = DVec3::new(0.0, 2.0, 4.0);
    let at_floor = DVec3::new(0.0, 0.0, 4.0 - 4.0 / 3.0);
    let seen = trace(&s, eye, at_floor - eye);
    assert!(close(seen, le * 0.5, 1e-12), "{seen} vs {}", le * 0.5);

    // Through a clear slab of glass at normal incidence: the Fresnel losses of two
    // faces and no more, (1 - R)² at least (inter-reflections add a little).
    let glass = Material::glass(1.5);
    let slab = Solid::leaf(
        Shape::Cuboid(rt_geom::Cuboid::from_corners(
            DVec3::new(-5.0, 1.5, -5.0),
            DVec3::new(5.0, 2.0, 5.0),
        )),
        0,
    );
    let s = scene(vec![slab.clone()], vec![glass], vec![light]);
    let seen = trace(&s, DVec3::ZERO, DVec3::Y);
    let r = (0.5f64 / 2.5).powi(2);
    let through = le * (1.0 - r).powi(2);
    assert!(
        seen.x >= through.x * (1.0 - 1e-9) && seen.x <= through.x * 1.01,
        "{seen} vs {through}"
    );

    // An opaque slab hides it.
    let s = scene(vec![slab], vec![Material::matte(Rgb::ZERO)], vec![light]);
    assert_eq!(trace(&s, DVec3::ZERO, DVec3::Y), Rgb::ZERO);

    // Not visible: rays pass through, as before.
    let hidden = Light::Sphere {
        centre: DVec3::new(0.0, 4.0, 0.0),
        radius: 1.0,
        colour,
        samples: 16,
        visible: false,
    };
    let s = scene(vec![], vec![], vec![hidden]);
    assert_eq!(trace(&s, DVec3::ZERO, DVec3::Y), Rgb::ZERO);
}

#[test]
fn an_area_light_shows_pi_c_over_a_and_lights_like_what_it_shows() {
    // A 2 x 1 panel at z = 6 facing down (-z = edge_u x edge_v).
    let colour = Rgb::new(30.0, 20.0, 10.0);
    let (edge_u, edge_v) = (DVec3::new(0.0, 1.0, 0.0), DVec3::new(2.0, 0.0, 0.0));
    assert!(edge_u.cross(edge_v).z < 0.0);
    let light = Light::Area {
        corner: DVec3::new(-1.0, -0.5, 6.0),
        edge_u,
        edge_v,
        colour,
        samples_u: 16,
        samples_v: 16,
        visible: true,
    };
    let s = scene(vec![], vec![], vec![light]);
    let le = colour * (std::f64::consts::PI / 2.0);
    assert!(close(light.radiance(), le, 1e-15));
    assert!(close(trace(&s, DVec3::ZERO, DVec3::Z), le, 1e-15));
    assert!(close(
        trace(&s, DVec3::ZERO, DVec3::new(0.9, 0.45, 6.0)),
        le,
        1e-15
    ));
    assert_eq!(trace(&s, DVec3::ZERO, DVec3::new(1.1, 0.0, 6.0)), Rgb::ZERO);
    // From behind it is not seen (and does not light).
    assert_eq!(trace(&s, DVec3::new(0.0, 0.0, 9.0), -DVec3::Z), Rgb::ZERO);
    let behind = surface(DVec3::new(0.0, 0.0, 9.0), -DVec3::Z);
    assert_eq!(s.direct_light(&behind, &mut Vec::new()), Rgb::ZERO);

    // What a patch under it sees, integrated, matches the sampled light (256 CMJ
    // points) to 1.5%, at two places, straight under it and off to the side.
    for (p, n) in [
        (DVec3::ZERO, DVec3::Z),
        (
            DVec3::new(2.0, 1.0, 1.0),
            DVec3::new(-0.3, 0.0, 1.0).normalize(),
        ),
    ] {
        let sampled = s.direct_light(&surface(p, n), &mut Vec::new());
        let seen = seen_illumination(&s, p, n, 400_000);
        assert!(close(seen, sampled, 0.015), "at {p}: {seen} vs {sampled}");
    }
    // Far away on its axis it lights as a point light of its colour.
    let far = 400.0;
    let on_axis = s.direct_light(
        &surface(DVec3::new(0.0, 0.0, 6.0 - far), DVec3::Z),
        &mut Vec::new(),
    );
    assert!(close(on_axis, colour / (far * far), 1e-4), "{on_axis}");
}

#[test]
fn an_area_light_casts_soft_shadows() {
    // A wide panel above a floor, a small blocker between: the floor under the
    // blocker's edge is partly lit, between the full light and the umbra.
    let light = Light::Area {
        corner: DVec3::new(-2.0, 10.0, -2.0),
        edge_u: DVec3::new(4.0, 0.0, 0.0),
        edge_v: DVec3::new(0.0, 0.0, 4.0),
        colour: Rgb::splat(100.0),
        samples_u: 8,
        samples_v: 8,
        visible: false,
    };
    assert!(DVec3::new(4.0, 0.0, 0.0).cross(DVec3::new(0.0, 0.0, 4.0)).y < 0.0);
    let blocker = Solid::leaf(
        Shape::Cuboid(rt_geom::Cuboid::from_corners(
            DVec3::new(-10.0, 4.0, -10.0),
            DVec3::new(0.0, 4.5, 10.0),
        )),
        0,
    );
    let s = scene(vec![blocker], vec![Material::DEFAULT], vec![light]);
    let lit = |x: f64| {
        s.direct_light(&surface(DVec3::new(x, 0.0, 0.0), DVec3::Y), &mut Vec::new())
            .x
    };
    let (umbra, penumbra, full) = (lit(-3.0), lit(0.0), lit(3.0));
    assert_eq!(umbra, 0.0);
    assert!(
        penumbra > 0.2 * full && penumbra < 0.8 * full,
        "{umbra} {penumbra} {full}"
    );
}

#[test]
fn emission_is_seen_but_lights_nothing() {
    let glow = Rgb::new(3.0, 2.0, 1.0);
    let ball = Solid::leaf(
        Shape::Sphere(rt_geom::Sphere::new(DVec3::new(0.0, 0.0, -5.0), 1.0)),
        0,
    );
    let floor = Solid::leaf(
        Shape::Plane(Plane::through(DVec3::new(0.0, -1.0, 0.0), DVec3::Y)),
        1,
    );
    let materials = vec![
        Material::matte(Rgb::ZERO).with_emission(glow),
        Material::matte(Rgb::ONE),
    ];
    let s = scene(vec![ball, floor], materials, vec![]);
    assert_eq!(trace(&s, DVec3::ZERO, -DVec3::Z), glow);
    // No light source: the floor beside the ball is black.
    assert_eq!(
        trace(&s, DVec3::ZERO, DVec3::new(2.0, -1.0, -5.0)),
        Rgb::ZERO
    );
    // Zero emission is none.
    assert_eq!(Material::DEFAULT.with_emission(Rgb::ZERO).emission, None);
}
