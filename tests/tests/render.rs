//! Rendered scenes: snapshots at small size, and pixel values against the analytic
//! matte formula.

use rt_math::{DVec3, Ray};
use rt_optics::Light;
use tests::{image_snapshot, load_scene, render};

#[test]
fn sphere_scene_snapshot() {
    let loaded = load_scene("sphere");
    let film = render(&loaded, 96, 96, 1);
    insta::assert_snapshot!("sphere", image_snapshot(&film, &loaded.tonemap));
}

/// The gallery (the original program's demos and ours) at a fraction of their size.
#[test]
fn solid_gallery_snapshots() {
    for (name, w, h, aa) in [
        ("spheroid", 100, 100, 2),
        ("cuboid", 100, 100, 2),
        ("cylinder", 100, 100, 2),
        ("torus1", 140, 100, 2),
        ("donutbite", 100, 100, 2),
        ("intersection", 100, 100, 2),
        ("difference", 100, 100, 2),
        ("saturn", 200, 100, 2),
        ("block", 96, 120, 2),
        ("polyhedra", 200, 100, 2),
        ("overlap", 132, 100, 1),
        ("torus2", 140, 100, 2),
        ("multisphere", 132, 100, 1),
        ("kaleid", 120, 120, 1),
        ("bunny", 128, 96, 1),
        ("chessboard", 150, 90, 2),
        ("textured", 128, 80, 1),
        // Motion blur: 16 instants of the shutter over 2 x 2 samples a pixel.
        ("motionblur", 120, 75, 2),
        // Everything beyond the original's optics at once: visible sphere and area
        // lights, a spot, tinted and rough glass, rough steel, highlights, emission,
        // a gradient sky, motion blur and the filmic curve.
        ("stilllife", 96, 60, 2),
    ] {
        let loaded = load_scene(name);
        let film = render(&loaded, w, h, aa);
        insta::assert_snapshot!(name, image_snapshot(&film, &loaded.tonemap));
    }
}

/// Which pixels' centre rays hit a surface.
fn coverage(loaded: &rt_scene::LoadedScene, w: u32, h: u32) -> Vec<Vec<bool>> {
    let mut scratch = Vec::new();
    (0..h)
        .map(|y| {
            (0..w)
                .map(|x| {
                    let ray = loaded
                        .scene
                        .camera
                        .ray(f64::from(x) + 0.5, f64::from(y) + 0.5, w, h);
                    loaded
                        .scene
                        .geometry
                        .closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch)
                        .is_some()
                })
                .collect()
        })
        .collect()
}

/// Pixels whose ray misses although all eight neighbours' rays hit: the "speckles" a
/// tracer leaves where a root solver drops a hit.
fn isolated_misses(hit: &[Vec<bool>]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    for y in 1..hit.len() - 1 {
        for x in 1..hit[y].len() - 1 {
            let ring =
                (y - 1..=y + 1).all(|j| (x - 1..=x + 1).all(|i| (i, j) == (x, y) || hit[j][i]));
            if !hit[y][x] && ring {
                out.push((x, y));
            }
        }
    }
    out
}

/// Rendered tori have no speckles: at four times the original's size, no pixel ray
/// misses where all its neighbours hit.
#[test]
fn tori_have_no_speckles() {
    for name in ["torus1", "donutbite"] {
        let loaded = load_scene(name);
        let (w, h) = (4 * loaded.image.width, 4 * loaded.image.height);
        let hit = coverage(&loaded, w, h);
        let covered = hit.iter().flatten().filter(|b| **b).count();
        assert!(
            covered > (w * h / 5) as usize,
            "{name}: the torus fills the frame"
        );
        assert_eq!(isolated_misses(&hit), [], "{name}");
    }
}

#[test]
fn spheres_look_at_scene_snapshot() {
    let loaded = load_scene("spheres");
    let film = render(&loaded, 128, 80, 2);
    insta::assert_snapshot!("spheres", image_snapshot(&film, &loaded.tonemap));
}

/// The sphere scene's pixels equal `matte * light * max(0, n.L^) / |L|^2`, computed
/// here from scratch (the original's sample direction, quadratic, normal) rather than
/// with the tracer's code.
#[test]
fn sphere_pixels_match_the_matte_formula() {
    let loaded = load_scene("sphere");
    let (w, h) = (80, 80);
    let film = render(&loaded, w, h, 1);
    let (centre, radius) = (DVec3::new(0.0, 0.0, -40.0), 5.5);
    let matte = DVec3::new(0.6, 0.2, 0.2);
    let Light::Point { position, colour } = loaded.scene.lights[0] else {
        panic!("the sphere scene's light is a point light");
    };
    let mut lit = 0;
    let mut background = 0;
    for (x, y) in [
        (40, 40),
        (20, 20),
        (60, 30),
        (30, 60),
        (10, 40),
        (70, 70),
        (0, 0),
        (41, 5),
    ] {
        // The original's sample (x, y) at aa = 1: direction
        // ((x - W/2) / Z, (H/2 - y) / Z, -1) with Z = zoom min(W, H), zoom 3.
        let z = 3.0 * f64::from(w.min(h));
        let dir = DVec3::new(
            (f64::from(x) - f64::from(w) / 2.0) / z,
            (f64::from(h) / 2.0 - f64::from(y)) / z,
            -1.0,
        );
        let ray = Ray::new(DVec3::ZERO, dir);
        let expected = match sphere_hit(&ray, centre, radius) {
            Some(t) => {
                let p = ray.at(t);
                let n = (p - centre) / radius;
                let l = position - p;
                let cos = n.dot(l.normalize()).max(0.0);
                if cos > 0.0 {
                    lit += 1;
                } else {
                    background += 1;
                }
                matte * colour * cos / l.length_squared()
            }
            None => {
                background += 1;
                DVec3::ZERO
            }
        };
        let got = film.pixel(x, y);
        for c in 0..3 {
            let e = expected[c] as f32;
            assert!(
                (got[c] - e).abs() <= 4.0 * f32::EPSILON * e.abs().max(f32::MIN_POSITIVE),
                "pixel ({x}, {y}) channel {c}: got {}, expected {e}",
                got[c]
            );
        }
    }
    // The chosen pixels must exercise both the lit surface and the black rest.
    assert!(
        lit >= 4 && background >= 2,
        "lit {lit}, background {background}"
    );
}

fn sphere_hit(ray: &Ray, centre: DVec3, radius: f64) -> Option<f64> {
    let oc = ray.origin - centre;
    let a = ray.dir.dot(ray.dir);
    let b = 2.0 * oc.dot(ray.dir);
    let c = oc.dot(oc) - radius * radius;
    let disc = b * b - 4.0 * a * c;
    (disc >= 0.0).then(|| (-b - disc.sqrt()) / (2.0 * a))
}

/// The image does not depend on how it is cut into tiles, by either set of image
/// formation rules: under the original's (`kaleid`, whose middle column ties and is
/// healed from neighbouring samples that may lie in another tile), the healed samples
/// and the largest sample are the same for any tiling too.
#[test]
fn tiles_do_not_change_pixels() {
    for (name, compat, (width, height, aa)) in [
        ("spheres", rt_optics::Compat::Rt, (70, 45, 2)),
        ("kaleid", rt_optics::Compat::Original, (60, 60, 2)),
    ] {
        let loaded = load_scene(name);
        let image = rt_optics::ImageSettings::new(width, height, aa).with_compat(compat);
        let renderer = rt_optics::Renderer::new(&loaded.scene, image);
        let whole = renderer.render();
        assert_eq!(
            whole.sample_peak().is_some(),
            compat == rt_optics::Compat::Original
        );
        for size in [1, 7, 16, 64] {
            let mut film = renderer.film();
            let mut report = rt_optics::TileReport::default();
            for tile in film.tiles(size) {
                let mut buf = vec![[0.0; 3]; tile.len()];
                report = report.merge(renderer.render_tile(tile, &mut buf));
                film.put_tile(tile, &buf);
            }
            assert_eq!(
                report.sample_peak,
                whole.sample_peak(),
                "{name}: tile size {size}"
            );
            film.set_sample_peak(report.sample_peak);
            assert_eq!(film, whole, "{name}: tile size {size}");
            let mut banded = renderer.film();
            for (tile, pixels) in banded.bands_mut(size) {
                renderer.render_tile(tile, pixels);
            }
            banded.set_sample_peak(whole.sample_peak());
            assert_eq!(banded, whole, "{name}: bands of {size} rows");
        }
    }
}

/// Speckles in the kaleidoscope, where the original repaired 97 "ambiguous" samples.
///
/// The check: with luminance `L` scaled so the image's brightest pixel is 1, a pixel is
/// a speckle if it differs from the median of its 3x3 neighbourhood by more than 0.2
/// *and* lies outside the range of its eight neighbours by more than 0.05. A pixel on
/// a true edge (a silhouette, a mirror seam, a facet border) lies between the values
/// on the edge's two sides, so only isolated outliers count. Zero are allowed.
#[test]
fn kaleidoscope_has_no_speckles() {
    let loaded = load_scene("kaleid");
    let (w, h) = (loaded.image.width, loaded.image.height);
    let film = render(&loaded, w, h, 1);
    let lum: Vec<f64> = film
        .pixels()
        .iter()
        .map(|p| 0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2]))
        .collect();
    let max = lum.iter().copied().fold(0.0, f64::max);
    assert!(max > 0.0);
    let at = |x: u32, y: u32| lum[(y * w + x) as usize] / max;
    let mut speckles = Vec::new();
    let mut lit = 0;
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let centre = at(x, y);
            if centre > 0.0 {
                lit += 1;
            }
            let mut ring: Vec<f64> = (-1i32..=1)
                .flat_map(|dy| (-1i32..=1).map(move |dx| (dx, dy)))
                .filter(|&d| d != (0, 0))
                .map(|(dx, dy)| at(x.wrapping_add_signed(dx), y.wrapping_add_signed(dy)))
                .collect();
            let (lo, hi) = ring.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
                (lo.min(*v), hi.max(*v))
            });
            let isolated = centre > hi + 0.05 || centre < lo - 0.05;
            ring.push(centre);
            ring.sort_by(f64::total_cmp);
            let median = ring[4];
            if (centre - median).abs() > 0.2 && isolated {
                speckles.push((x, y));
            }
        }
    }
    assert!(
        lit > (w * h / 4) as usize,
        "the kaleidoscope fills the frame"
    );
    assert_eq!(speckles, [], "isolated outliers");
}

/// The kaleidoscope's ambiguous samples, by the original's rules: where the two upper
/// mirrors meet, in the column `x = 0` of its 600 x 600 samples, a ray hits both
/// mirrors' inner faces at the same point. The seam is the line `x = 0`,
/// `y = 2 (s - b) = 2/sqrt(3)` (the inner faces lie `s - b` from the axis), and the
/// mirrors end at `z = -20`; sample row `j` looks up at `y/z = (300 - j) / 3600`, so it
/// meets the seam on the mirrors for `j <= 300 - 3600 (2/sqrt(3)) / 20 = 92.15`: rows
/// 0 to 92, 93 samples. (The inventory counts 97 in this column; its scene and the
/// geometry above give 93, and no other sample ties at any depth.)
#[test]
fn kaleidoscope_ties_lie_in_the_middle_column() {
    let loaded = load_scene("kaleid");
    let (w, h) = (loaded.image.width, loaded.image.height);
    assert_eq!((w, h, loaded.image.aa), (600, 600, 1));
    let camera = loaded.scene.camera;
    let mut scratch = Vec::new();
    let mut ambiguous = Vec::new();
    for sj in 0..u64::from(h) {
        for si in 0..u64::from(w) {
            let ray = camera.corner_ray(si, sj, w, h, 1);
            if loaded.scene.trace_original(&ray, &mut scratch).is_none() {
                ambiguous.push((si, sj));
            }
        }
    }
    let off_column: Vec<_> = ambiguous.iter().filter(|&&(si, _)| si != 300).collect();
    assert_eq!(
        off_column,
        Vec::<&(u64, u64)>::new(),
        "ties off the column x = 0"
    );
    let rows: Vec<u64> = ambiguous.iter().map(|&(_, sj)| sj).collect();
    assert_eq!(
        rows,
        (0..=92).collect::<Vec<u64>>(),
        "rows of the column that tie"
    );
}

/// A compact mesh (`compact = true`) renders the same image as the default layout
/// (the bunny is shaded smoothly, with normals averaged from its faces, in both);
/// without `smooth = true` the image differs.
#[test]
fn compact_meshes_render_the_same_image() {
    let path = tests::repo_root().join("scenes/bunny.toml");
    let text = std::fs::read_to_string(&path).expect("scenes/bunny.toml is readable");
    let from = r#"mesh = { file = "models/bunny.obj", smooth = true }"#;
    assert!(text.contains(from), "the bunny scene names its mesh file");
    let compact_text = text.replace(
        from,
        r#"mesh = { file = "models/bunny.obj", smooth = true, compact = true }"#,
    );
    let flat_text = text.replace(from, r#"mesh = { file = "models/bunny.obj" }"#);
    let name = path.to_string_lossy();
    let default = rt_scene::parse(&text, &name).unwrap_or_else(|e| panic!("{}", e.one_line()));
    let compact =
        rt_scene::parse(&compact_text, &name).unwrap_or_else(|e| panic!("{}", e.one_line()));
    let flat = rt_scene::parse(&flat_text, &name).unwrap_or_else(|e| panic!("{}", e.one_line()));
    let (a, b) = (render(&default, 96, 72, 1), render(&compact, 96, 72, 1));
    assert_eq!(
        image_snapshot(&a, &default.tonemap),
        image_snapshot(&b, &compact.tonemap)
    );
    let c = render(&flat, 96, 72, 1);
    assert_ne!(
        image_snapshot(&a, &default.tonemap),
        image_snapshot(&c, &flat.tonemap)
    );
}
