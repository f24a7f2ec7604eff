//! The spot light's profile at chosen angles: full inside its radius, nothing past
//! its falloff, the smooth step between, `cos^tightness` across, and a point light's
//! falloff and shadow otherwise.

use crate::common;

use common::surface;
use rt_geom::{Aggregate, Hit, Plane, Shape, Solid, Sphere};
use rt_math::DVec3;
use rt_optics::{Camera, Light, Material, Rgb, Scene, TraceOptions};

fn scene(solids: Vec<Solid>, lights: Vec<Light>) -> Scene {
    let mut scene = Scene {
        geometry: Aggregate::new(solids),
        materials: vec![Material::matte(Rgb::ONE)],
        lights: lights.into(),
        background: Rgb::ZERO,
        environment: None,
        camera: Camera::Zoom { zoom: 1.0 },
        options: TraceOptions::default(),
    };
    scene.prepare_shadows();
    scene
}

/// A point of the floor `y = 0`, facing up.
fn floor_at(x: f64) -> Hit {
    surface(DVec3::new(x, 0.0, 0.0), DVec3::Y)
}

/// The floor point at `degrees` from the axis of a lamp 5 above the origin.
fn at_angle(degrees: f64) -> f64 {
    5.0 * degrees.to_radians().tan()
}

#[test]
fn the_profile_at_chosen_angles() {
    let lamp = DVec3::new(0.0, 5.0, 0.0);
    let (radius, falloff) = (20.0_f64, 40.0_f64);
    for tightness in [0.0, 10.0] {
        let spot = Light::spot(lamp, DVec3::NEG_Y, Rgb::ONE, radius, falloff, tightness);
        let point = Light::Point {
            position: lamp,
            colour: Rgb::ONE,
        };
        let (spot_scene, point_scene) = (scene(vec![], vec![spot]), scene(vec![], vec![point]));
        for degrees in [0.0, 10.0, 19.9, 25.0, 30.0, 35.0, 39.9, 40.1, 60.0] {
            let hit = floor_at(at_angle(degrees));
            let lit = spot_scene.direct_light(&hit, &mut Vec::new()).x;
            let bare = point_scene.direct_light(&hit, &mut Vec::new()).x;
            let c = degrees.to_radians().cos();
            let edge = if degrees <= radius {
                1.0
            } else if degrees >= falloff {
                0.0
            } else {
                let s = (c - falloff.to_radians().cos())
                    / (radius.to_radians().cos() - falloff.to_radians().cos());
                s * s * (3.0 - 2.0 * s)
            };
            let want = bare * edge * c.powf(tightness);
            assert!(
                (lit - want).abs() <= 1e-12 * bare,
                "{degrees} degrees, tightness {tightness}: {lit} vs {want}"
            );
            if degrees < radius && tightness == 0.0 {
                assert_eq!(lit, bare, "inside the radius it is the point light");
            }
        }
    }
}

#[test]
fn the_profile_falls_smoothly_and_a_solid_shadows_it() {
    let lamp = DVec3::new(0.0, 5.0, 0.0);
    let spot = Light::spot(lamp, DVec3::NEG_Y, Rgb::ONE, 15.0, 35.0, 0.0);
    let open = scene(vec![], vec![spot]);
    let mut previous = f64::INFINITY;
    for i in 0..=40 {
        let lit = open
            .direct_light(&floor_at(at_angle(f64::from(i))), &mut Vec::new())
            .x;
        assert!(lit <= previous, "{i} degrees");
        previous = lit;
    }
    assert_eq!(previous, 0.0);
    let ball = Solid::leaf(
        Shape::Sphere(Sphere::new(DVec3::new(0.0, 2.5, 0.0), 0.5)),
        0,
    );
    let floor = Solid::leaf(Shape::Plane(Plane::through(DVec3::ZERO, DVec3::Y)), 0);
    let shadowed = scene(vec![ball, floor], vec![spot]);
    assert_eq!(
        shadowed.direct_light(&floor_at(0.0), &mut Vec::new()),
        Rgb::ZERO
    );
    assert!(
        shadowed
            .direct_light(&floor_at(at_angle(12.0)), &mut Vec::new())
            .x
            > 0.0
    );
}
