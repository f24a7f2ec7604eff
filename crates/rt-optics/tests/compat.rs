//! The original program's image formation ([`Compat::Original`]) against values
//! worked out from its rules: tie healing on a scene made to tie, the sample maximum
//! that `normalize` divides by, and its truncation.

use rt_geom::{Aggregate, Cuboid, Shape, Solid, Sphere};
use rt_math::DVec3;
use rt_optics::{
    Camera, Compat, Film, ImageSettings, Light, Material, Renderer, Rgb, Scene, ToneMap,
    TraceOptions,
};

fn slab(a: DVec3, b: DVec3, tag: u32) -> Solid {
    Solid::leaf(Shape::Cuboid(Cuboid::from_corners(a, b)), tag)
}

fn matte(r: f64, g: f64, b: f64) -> Material {
    Material {
        matte: Rgb::new(r, g, b),
        ..Material::DEFAULT
    }
}

fn scene(solids: Vec<Solid>, materials: Vec<Material>) -> Scene {
    Scene {
        geometry: Aggregate::new(solids),
        materials,
        lights: vec![Light::Point {
            position: DVec3::new(1.0, 2.0, 0.0),
            colour: Rgb::ONE,
        }]
        .into(),
        background: Rgb::new(0.1, 0.2, 0.3),
        environment: None,
        camera: Camera::Zoom { zoom: 1.0 },
        options: TraceOptions::default(),
    }
}

/// A white box whose front face (z = -10) a smaller red box shares over
/// `|x|, |y| <= 1`: seen head-on, every ray through the shared square meets two
/// faces at exactly the same distance.
fn coincident_faces() -> Scene {
    scene(
        vec![
            slab(
                DVec3::new(-3.0, -3.0, -12.0),
                DVec3::new(3.0, 3.0, -10.0),
                0,
            ),
            slab(
                DVec3::new(-1.0, -1.0, -11.0),
                DVec3::new(1.0, 1.0, -10.0),
                1,
            ),
        ],
        vec![matte(1.0, 1.0, 1.0), matte(1.0, 0.0, 0.0)],
    )
}

const SIZE: u32 = 24;

/// The sample `(i, j)` of a `SIZE` x `SIZE` image at one sample a pixel, traced
/// alone by the original's camera and recursion: `None` if it is a tie.
fn alone(scene: &Scene, i: u64, j: u64) -> Option<Rgb> {
    let ray = scene.camera.corner_ray(i, j, SIZE, SIZE, 1);
    scene.trace_original(&ray, &mut Vec::new())
}

fn close(a: [f32; 3], b: Rgb) -> bool {
    a.iter()
        .zip(b.to_array())
        .all(|(&x, y)| (f64::from(x) - y).abs() <= 1e-6 * y.abs().max(1.0))
}

#[test]
fn coincident_faces_seen_head_on_are_ties_healed_from_their_neighbours() {
    let scene = coincident_faces();
    // Sample i looks along x = (i - 12) / 24 at z = -1, so it meets z = -10 at
    // x = 10 (i - 12) / 24: the shared square |x| <= 1 holds i = 10..=14, and the
    // same for rows.
    let shared = |k: u64| (10..=14).contains(&k);
    for i in 0..u64::from(SIZE) {
        for j in 0..u64::from(SIZE) {
            assert_eq!(
                alone(&scene, i, j).is_none(),
                shared(i) && shared(j),
                "sample ({i}, {j})"
            );
        }
    }

    let settings = ImageSettings::new(SIZE, SIZE, 1).with_compat(Compat::Original);
    let film = Renderer::new(&scene, settings).render();
    let mut healed_black = 0;
    let mut healed_lit = 0;
    for j in 0..SIZE {
        for i in 0..SIZE {
            let (si, sj) = (u64::from(i), u64::from(j));
            // The original's rule, from the samples traced alone: a tie becomes the
            // mean of the non-tied samples among its 3 x 3 neighbours, black if none.
            let expected = alone(&scene, si, sj).unwrap_or_else(|| {
                let mut sum = Rgb::ZERO;
                let mut n = 0.0;
                for ni in si.saturating_sub(1)..=(si + 1).min(u64::from(SIZE) - 1) {
                    for nj in sj.saturating_sub(1)..=(sj + 1).min(u64::from(SIZE) - 1) {
                        if let Some(c) = alone(&scene, ni, nj) {
                            sum += c;
                            n += 1.0;
                        }
                    }
                }
                if n > 0.0 { sum / n } else { Rgb::ZERO }
            });
            let got = film.pixel(i, j);
            assert!(
                close(got, expected),
                "pixel ({i}, {j}): {got:?} against {expected:?}"
            );
            if shared(si) && shared(sj) {
                if got == [0.0; 3] {
                    healed_black += 1;
                } else {
                    healed_lit += 1;
                }
            }
        }
    }
    // The inner 3 x 3 has only ties around it; the ring of 16 borders the white box.
    assert_eq!((healed_black, healed_lit), (9, 16));
    // The ring's repair is the white box's colour, not the red one's: its
    // neighbours outside the square see only the white box.
    let ring = film.pixel(10, 12);
    assert!(
        ring[0] > 0.0 && (ring[0] - ring[1]).abs() < 1e-6,
        "{ring:?}"
    );

    // rt's own rules take either face: the middle is lit.
    let rt = Renderer::new(&scene, ImageSettings::new(SIZE, SIZE, 1)).render();
    assert!(rt.pixel(12, 12)[0] > 0.0);
}

#[test]
fn the_sample_peak_is_the_largest_sample_before_averaging() {
    // A ball's silhouette at 3 x 3 samples a pixel: the brightest pixel averages
    // samples, the peak is the brightest of them.
    let scene = Scene {
        background: Rgb::ZERO,
        environment: None,
        ..scene(
            vec![Solid::leaf(
                Shape::Sphere(Sphere::new(DVec3::new(0.0, 0.0, -10.0), 2.0)),
                0,
            )],
            vec![matte(0.9, 0.7, 0.5)],
        )
    };
    let (w, h, aa) = (9u32, 7u32, 3u32);
    let settings = ImageSettings::new(w, h, aa).with_compat(Compat::Original);
    let film = Renderer::new(&scene, settings).render();
    let mut peak = 0.0f64;
    for si in 0..u64::from(w * aa) {
        for sj in 0..u64::from(h * aa) {
            let ray = scene.camera.corner_ray(si, sj, w, h, aa);
            let colour = scene
                .trace_original(&ray, &mut Vec::new())
                .expect("no ties");
            peak = peak.max(colour.max_element());
        }
    }
    assert_eq!(film.sample_peak(), Some(peak as f32));
    assert!(
        film.max_component() < peak as f32,
        "{} {}",
        film.max_component(),
        peak
    );
}

#[test]
fn original_normalize_divides_by_the_sample_peak_and_truncates() {
    let mut film = Film::new(6, 1);
    let peak = 2.0f32;
    let values = [
        peak,                 // the peak itself: 255
        0.5 * peak,           // 127.5: 127 (rounding would give 128)
        peak * 254.9 / 255.0, // 254.9: 254
        peak * 0.999 / 255.0, // 0.999: 0
        0.0,                  // 0
        1.5,                  // 191.25: 191
    ];
    for (pixel, &v) in film.pixels_mut().iter_mut().zip(&values) {
        *pixel = [v, 0.0, v];
    }
    film.set_sample_peak(Some(peak));
    let bytes = ToneMap::OriginalNormalize.to_rgb8(&film);
    let red: Vec<u8> = bytes.chunks(3).map(|p| p[0]).collect();
    assert_eq!(red, [255, 127, 254, 0, 0, 191]);
    assert!(bytes.chunks(3).all(|p| p[1] == 0 && p[0] == p[2]));

    // The largest pixel is 2.0 here too; with a larger sample peak, all darken.
    film.set_sample_peak(Some(4.0));
    let darker = ToneMap::OriginalNormalize.to_rgb8(&film);
    assert_eq!(darker[0], 127);

    // Without a recorded peak, the largest pixel component (2.0) is the maximum.
    film.set_sample_peak(None);
    assert_eq!(ToneMap::OriginalNormalize.to_rgb8(&film), bytes);
}
