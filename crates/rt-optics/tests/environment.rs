//! The sky against what can be worked out by hand: the gradient's colours, an
//! equirectangular image's texels in the directions their centres map to, rotation,
//! a mirror and glass showing the sky, the furnace test of the sky light (a white
//! floor under a uniform sky shows the sky), and the sky light's shadows.

use rt_geom::{Aggregate, Plane, Shape, Solid, Sphere};
use rt_math::{DVec3, Ray};
use rt_optics::texture::Texels;
use rt_optics::{
    Camera, Environment, Light, Material, Rgb, Scene, SceneBuilder, TraceOptions,
    fresnel_reflectance,
};
use std::f64::consts::PI;

fn close(a: Rgb, b: Rgb, tol: f64) -> bool {
    (a - b).abs().max_element() <= tol
}

/// A `w x h` image whose texel `(x, y)` is `(x, y, 1)`, so each one is told apart.
fn numbered(w: u32, h: u32) -> Texels {
    let data: Vec<[f32; 3]> = (0..h)
        .flat_map(|y| (0..w).map(move |x| [x as f32, y as f32, 1.0]))
        .collect();
    Texels::new(w, h, data).expect("the right number of texels")
}

/// The direction of the centre of texel `(x, y)` of a `w x h` image in the sky's own
/// frame, by the documented map: `u = 1/2 + φ / 2π`, `v = 1/2 + θ / π`, the
/// longitude `φ` from `-z` towards `+x`, the elevation `θ` above the `xz` plane.
fn texel_direction(x: u32, y: u32, w: u32, h: u32) -> DVec3 {
    let u = (f64::from(x) + 0.5) / f64::from(w);
    let v = 1.0 - (f64::from(y) + 0.5) / f64::from(h);
    let phi = (u - 0.5) * 2.0 * PI;
    let theta = (v - 0.5) * PI;
    DVec3::new(
        theta.cos() * phi.sin(),
        theta.sin(),
        -theta.cos() * phi.cos(),
    )
}

/// A scene of `solids` and `materials` under `sky`, without lights.
fn scene(solids: Vec<Solid>, materials: Vec<Material>, sky: Environment) -> Scene {
    Scene {
        geometry: Aggregate::new(solids),
        materials,
        lights: Default::default(),
        background: Rgb::ZERO,
        environment: Some(sky),
        camera: Camera::Zoom { zoom: 1.0 },
        options: TraceOptions::default(),
    }
}

fn floor(tag: u32) -> Solid {
    Solid::leaf(Shape::Plane(Plane::through(DVec3::ZERO, DVec3::Y)), tag)
}

fn gradient() -> Environment {
    Environment::gradient(
        DVec3::Y,
        Rgb::new(0.1, 0.3, 0.9),
        Rgb::new(0.9, 0.8, 0.7),
        Rgb::new(0.2, 0.1, 0.0),
    )
}

#[test]
fn a_gradient_gives_its_colours_at_the_zenith_horizon_and_nadir() {
    let sky = gradient();
    let (zenith, horizon, nadir) = (
        Rgb::new(0.1, 0.3, 0.9),
        Rgb::new(0.9, 0.8, 0.7),
        Rgb::new(0.2, 0.1, 0.0),
    );
    assert_eq!(sky.radiance(DVec3::new(0.0, 7.0, 0.0)), zenith);
    assert_eq!(sky.radiance(DVec3::new(0.0, -0.5, 0.0)), nadir);
    for d in [DVec3::X, DVec3::NEG_Z, DVec3::new(3.0, 0.0, -4.0)] {
        assert_eq!(sky.radiance(d), horizon);
    }
    // Linear in the sine of the elevation: 30 degrees up is halfway.
    let up30 = DVec3::new(30f64.to_radians().cos(), 30f64.to_radians().sin(), 0.0);
    assert!(close(sky.radiance(up30), 0.5 * (zenith + horizon), 1e-15));
    let down30 = DVec3::new(up30.x, -up30.y, 0.0);
    assert!(close(sky.radiance(down30), 0.5 * (nadir + horizon), 1e-15));
    // A tilted up axis carries the zenith with it.
    let tilted = Environment::gradient(DVec3::new(0.0, 0.0, 2.0), zenith, horizon, nadir);
    assert_eq!(tilted.radiance(DVec3::Z), zenith);
    assert_eq!(tilted.radiance(DVec3::Y), horizon);
    assert_eq!(tilted.up(), DVec3::Z);
    // Scaled, every colour is.
    let bright = sky.clone().scaled(2.0);
    assert_eq!(bright.radiance(DVec3::Y), 2.0 * zenith);
    assert_eq!(bright.radiance(DVec3::NEG_Y), 2.0 * nadir);
}

#[test]
fn an_image_sky_shows_each_texel_where_its_centre_maps() {
    let (w, h) = (8, 4);
    let sky = Environment::image(numbered(w, h), DVec3::Y, 0.0, 1.0);
    for y in 0..h {
        for x in 0..w {
            let got = sky.radiance(texel_direction(x, y, w, h));
            let want = Rgb::new(f64::from(x), f64::from(y), 1.0);
            assert!(close(got, want, 1e-9), "texel ({x}, {y}): {got}");
        }
    }
    // The centre of the image is straight ahead of the default camera, -z (between
    // the four middle texels), and +x a quarter turn to the right, u = 3/4.
    assert!(close(
        sky.radiance(DVec3::NEG_Z),
        Rgb::new(3.5, 1.5, 1.0),
        1e-12
    ));
    assert!(close(
        sky.radiance(DVec3::X),
        Rgb::new(5.5, 1.5, 1.0),
        1e-12
    ));
    // Longitude wraps: straight behind (+z) is the blend of the first and last
    // columns; the poles are the top and bottom rows.
    assert!(close(
        sky.radiance(DVec3::Z),
        Rgb::new(3.5, 1.5, 1.0),
        1e-12
    ));
    assert_eq!(sky.radiance(DVec3::Y).y, 0.0);
    assert_eq!(sky.radiance(DVec3::NEG_Y).y, 3.0);
    // Strength multiplies.
    let bright = Environment::image(numbered(w, h), DVec3::Y, 0.0, 2.5);
    assert!(close(
        bright.radiance(DVec3::X),
        2.5 * Rgb::new(5.5, 1.5, 1.0),
        1e-12
    ));
}

#[test]
fn rotation_turns_the_image_about_its_up_axis_and_up_tilts_it() {
    let (w, h) = (8, 4);
    let plain = Environment::image(numbered(w, h), DVec3::Y, 0.0, 1.0);
    // As rotate-y = 90 turns a solid: -z goes to -x, +x to -z.
    let turned = Environment::image(numbered(w, h), DVec3::Y, 90.0, 1.0);
    for y in 0..h {
        for x in 0..w {
            let d = texel_direction(x, y, w, h);
            let moved = DVec3::new(d.z, d.y, -d.x);
            assert!(
                close(turned.radiance(moved), plain.radiance(d), 1e-9),
                "texel ({x}, {y})"
            );
        }
    }
    assert!(close(
        turned.radiance(DVec3::NEG_X),
        plain.radiance(DVec3::NEG_Z),
        1e-12
    ));
    // With up along +z, the top row is seen along +z, and the image's centre (its
    // frame's -z) turns to +y by the shortest turn from +y to +z.
    let tilted = Environment::image(numbered(w, h), DVec3::Z, 0.0, 1.0);
    assert!(close(tilted.up(), DVec3::Z, 1e-15));
    assert!(close(
        tilted.radiance(DVec3::Z),
        plain.radiance(DVec3::Y),
        1e-12
    ));
    assert!(close(
        tilted.radiance(DVec3::Y),
        plain.radiance(DVec3::NEG_Z),
        1e-12
    ));
}

#[test]
fn a_mirror_shows_the_sky_in_the_mirrored_direction() {
    let gloss = Rgb::new(0.9, 0.6, 0.3);
    let sky = Environment::image(numbered(16, 8), DVec3::Y, 30.0, 1.0);
    let s = scene(vec![floor(0)], vec![Material::mirror(gloss)], sky.clone());
    for dir in [
        DVec3::new(1.0, -1.0, -0.5),
        DVec3::new(-0.2, -0.3, -1.0),
        DVec3::new(0.7, -0.05, 0.4),
    ] {
        let ray = Ray::new(DVec3::new(0.0, 1.0, 0.0), dir);
        let got = s.trace(&ray, Rgb::ONE, &mut Vec::new());
        let reflected = DVec3::new(dir.x, -dir.y, dir.z);
        let want = gloss * sky.radiance(reflected);
        assert!(close(got, want, 1e-9), "{dir}: {got} vs {want}");
        // Without the mirror, the ray sees the sky straight on.
        let open = scene(vec![], vec![], sky.clone());
        assert_eq!(
            open.trace(&ray, Rgb::ONE, &mut Vec::new()),
            sky.radiance(dir)
        );
    }
}

#[test]
fn glass_shows_the_sky_refracted_and_reflected_by_fresnel() {
    // Inside glass of index 1.5 filling y < 0, a ray rises towards the surface at 20
    // degrees from its normal: it leaves bent by Snell's law, and what the surface
    // reflects goes down through the glass to the sky below.
    let n = 1.5;
    let glass = Material::glass(n);
    let s = scene(vec![floor(0)], vec![glass], gradient());
    let sky = gradient();
    let theta_i = 20f64.to_radians();
    let dir = DVec3::new(theta_i.sin(), theta_i.cos(), 0.0);
    let ray = Ray::new(DVec3::new(0.0, -1.0, 0.0), dir);
    let got = s.trace_in(&ray, Rgb::ONE, n, 0, &mut Vec::new());
    let sin_t = n * theta_i.sin();
    let cos_t = (1.0 - sin_t * sin_t).sqrt();
    let refracted = DVec3::new(sin_t, cos_t, 0.0);
    let reflected = DVec3::new(dir.x, -dir.y, 0.0);
    let r = fresnel_reflectance(n, 1.0, theta_i.cos(), cos_t);
    let want = (1.0 - r) * sky.radiance(refracted) + r * sky.radiance(reflected);
    assert!(close(got, want, 1e-9), "{got} vs {want}");
    assert!(r > 0.0 && r < 0.2, "{r}");
}

/// What a ray straight down onto the white floor of `scene` at `(x, 0, z)` sees.
fn floor_at(scene: &Scene, x: f64, z: f64) -> Rgb {
    let ray = Ray::new(DVec3::new(x, 1.0, z), DVec3::NEG_Y);
    scene.trace(&ray, Rgb::ONE, &mut Vec::new())
}

/// A white matte half-space below the plane through the origin with normal
/// `normal`, under a uniform sky of `radiance` lit through `samples` directions,
/// and what it shows at the origin (seen along its normal).
fn furnace(normal: DVec3, radiance: Rgb, samples: u32) -> Rgb {
    let mut b = SceneBuilder::new();
    b.material("white", Material::matte(Rgb::ONE))
        .expect("a new name");
    b.shape(
        "ground",
        Shape::Plane(Plane::through(DVec3::ZERO, normal)),
        "white",
    )
    .expect("a known material");
    b.object("ground").expect("a declared solid");
    b.environment(Environment::uniform(radiance), samples);
    let s = b.build();
    let n = normal.normalize();
    s.trace(&Ray::new(n, -n), Rgb::ONE, &mut Vec::new())
}

#[test]
fn a_white_floor_under_a_uniform_sky_shows_the_sky() {
    let radiance = Rgb::new(0.5, 0.7, 0.9);
    // Facing up, the Fibonacci rows are the midpoint rule in cos θ, exact for the
    // cosine (even sample counts).
    for samples in [2, 16, 64, 256] {
        let got = furnace(DVec3::Y, radiance, samples);
        assert!(close(got, radiance, 1e-12), "{samples}: {got}");
    }
    // Other normals: the quadrature's error. Through the renderer for a few...
    let normals = [
        DVec3::X,
        DVec3::NEG_Z,
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::new(0.3, 0.8, -0.5),
        DVec3::new(-0.7, -0.2, 0.4),
        DVec3::NEG_Y,
    ];
    for (samples, tol) in [(64, 0.016), (256, 0.0025)] {
        for n in normals {
            let got = furnace(n, radiance, samples);
            let error = ((got - radiance) / radiance).abs().max_element();
            assert!(error < tol, "{samples} samples, normal {n}: {got}, {error}");
        }
    }
    // ... and by the lights' own sum for 2,000 normals spread over the sphere: the
    // bounds the module docs state.
    let sky = Environment::uniform(Rgb::ONE);
    for (samples, tol) in [(64, 0.016), (256, 0.0025), (1024, 0.0005)] {
        let lights = sky.lights(samples);
        for i in 0..2000 {
            let n = rt_optics::sampling::spherical_fibonacci(i, 2000);
            let sum: f64 = lights
                .iter()
                .map(|light| match *light {
                    Light::Directional { direction, colour } => {
                        colour.x * n.dot(-direction).max(0.0)
                    }
                    _ => 0.0,
                })
                .sum();
            assert!(
                (sum - 1.0).abs() < tol,
                "{samples} samples, normal {n}: {sum}"
            );
        }
    }
}

#[test]
fn no_light_samples_add_no_lights_and_black_directions_are_left_out() {
    let zenith_only = Environment::gradient(DVec3::Y, Rgb::ONE, Rgb::ZERO, Rgb::ZERO);
    assert!(zenith_only.lights(0).is_empty());
    // Half the Fibonacci points lie above the horizon; the rest see black.
    let lights = zenith_only.lights(64);
    assert_eq!(lights.len(), 32);
    for light in &lights {
        let Light::Directional { direction, colour } = *light else {
            panic!("a sky light is directional: {light:?}");
        };
        // Travelling down, with the sky's radiance from where it comes, weighted.
        assert!(direction.y < 0.0);
        assert!(close(
            colour,
            4.0 / 64.0 * zenith_only.radiance(-direction),
            1e-15
        ));
    }
}

#[test]
fn the_sky_light_is_shadowed_by_what_hides_the_sky() {
    // A ball of radius r whose centre is d above the floor hides a cap of half-angle
    // α, sin α = r / d, around the zenith of the point below it: under a uniform sky
    // that point loses the cosine-weighted share of the cap, sin² α, of its light.
    let (r, d) = (1.0, 2.0);
    let radiance = Rgb::splat(0.8);
    let mut b = SceneBuilder::new();
    b.material("white", Material::matte(Rgb::ONE))
        .expect("a new name");
    b.shape(
        "ground",
        Shape::Plane(Plane::through(DVec3::ZERO, DVec3::Y)),
        "white",
    )
    .expect("a known material");
    b.shape(
        "ball",
        Shape::Sphere(Sphere::new(DVec3::new(0.0, d, 0.0), r)),
        "white",
    )
    .expect("a known material");
    b.object("ground").expect("a declared solid");
    b.object("ball").expect("a declared solid");
    b.environment(Environment::uniform(radiance), 4096);
    let s = b.build();
    let under = (0.0f64, 0.0);
    // Look at the point under the ball from beside it (the ball is in the way from
    // straight above).
    let eye = DVec3::new(3.0, 0.5, 0.0);
    let target = DVec3::new(under.0, 0.0, under.1);
    let got = s.trace(&Ray::new(eye, target - eye), Rgb::ONE, &mut Vec::new());
    let sin2 = (r / d) * (r / d);
    let want = radiance * (1.0 - sin2);
    // The cap holds about 270 of the 4096 directions; measured 0.04% off.
    assert!(close(got, want, 0.002 * radiance.x), "{got} vs {want}");
    // Far away the floor sees nearly all the sky, and more than under the ball.
    let far = floor_at(&s, 50.0, 0.0);
    assert!(far.x > got.x && far.x > 0.99 * radiance.x, "{far}");
}

/// The sky's lights light a surface with a highlight as they light it without one,
/// and add no highlight (a sky has no point to show; K of them would leave K
/// spots), while a directional light of the scene's own still casts one.
#[test]
fn sky_lights_cast_no_highlight_but_the_scene_s_own_lights_do() {
    let sky = Environment::uniform(Rgb::splat(0.5));
    let plain = Material::matte(Rgb::splat(0.5));
    let shiny = plain.clone().with_highlight(Rgb::splat(0.8), 20.0);
    let sun = Light::Directional {
        direction: DVec3::new(1.0, -1.0, 0.0),
        colour: Rgb::ONE,
    };
    let build = |material: Material, own: Vec<Light>| {
        let mut b = SceneBuilder::new();
        b.material("m", material).expect("a new name");
        b.shape(
            "floor",
            Shape::Plane(Plane::through(DVec3::ZERO, DVec3::Y)),
            "m",
        )
        .expect("a new name");
        b.object("floor").expect("declared");
        for light in own {
            b.light(light);
        }
        b.environment(sky.clone(), 64);
        b.build()
    };
    // Seen from the mirror direction of the sun, where its highlight peaks.
    let ray = Ray::new(DVec3::new(1.0, 1.0, 0.0), DVec3::new(-1.0, -1.0, 0.0));
    let seen = |s: &Scene| s.trace(&ray, Rgb::ONE, &mut Vec::new());
    let (sky_plain, sky_shiny) = (build(plain.clone(), vec![]), build(shiny.clone(), vec![]));
    assert_eq!(sky_shiny.lights.first_sky(), 0);
    assert_eq!(seen(&sky_plain), seen(&sky_shiny));
    let (sun_plain, sun_shiny) = (build(plain, vec![sun]), build(shiny, vec![sun]));
    assert_eq!(sun_shiny.lights.first_sky(), 1);
    let gain = seen(&sun_shiny) - seen(&sun_plain);
    // The sun's highlight peak: specular * colour, with no falloff.
    assert!(close(gain, Rgb::splat(0.8), 1e-9), "{gain}");
}

/// The albedo pass of a ray that escapes is the sky's colour there (clamped), not
/// the unused background.
#[test]
fn the_albedo_pass_sees_the_sky() {
    let sky = gradient();
    let mut s = scene(vec![], vec![], sky.clone());
    s.background = Rgb::new(1.0, 0.0, 1.0);
    s.camera = Camera::Zoom { zoom: 1.0 };
    let renderer = rt_optics::Renderer::new(&s, rt_optics::ImageSettings::new(4, 4, 1));
    let tile = rt_optics::Tile {
        x: 0,
        y: 0,
        width: 4,
        height: 4,
    };
    let mut out = vec![rt_optics::PassPixel::default(); 16];
    renderer.render_passes(tile, &mut out);
    let ray = s.camera.ray(1.5, 0.5, 4, 4);
    let expected = sky.radiance(ray.dir).clamp(Rgb::ZERO, Rgb::ONE);
    let got = out[1].albedo;
    for c in 0..3 {
        assert!(
            (f64::from(got[c]) - expected[c]).abs() < 1e-6,
            "{got:?} vs {expected}"
        );
    }
}
