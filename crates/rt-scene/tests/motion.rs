//! Motion blur (`[animation] shutter`, `motion-samples`): the smear of a moving
//! sphere is as wide as its motion while the shutter is open, its brightness the
//! fraction of that time a pixel sees it, the time slices are placed at the right
//! instants, and tiles cannot change a bit.

use rt_optics::{Compat, ImageSettings, PassPixel, Tile};
use rt_scene::{LoadedScene, parse, parse_frame};

/// The image's width and height (odd, so that the middle row's centre is on the
/// sphere's path, `y = 0`), and the camera's zoom.
const WIDTH: u32 = 200;
const HEIGHT: u32 = 21;
const ZOOM: f64 = 20.0;
/// The sphere: radius, distance in front of the camera, and where it is at frame 0.
const RADIUS: f64 = 1.0;
const DEPTH: f64 = 40.0;
const START: f64 = -7.0;
/// How far it moves along x in one frame.
const SPEED: f64 = 6.0;

/// A white matte sphere moving `SPEED` along x a frame, in front of black, lit from
/// the camera (so every part of it the camera sees is lit), with the shutter
/// `[open, close]` sampled at `samples` instants.
fn moving_sphere(open: f64, close: f64, samples: u32) -> String {
    format!(
        "version = 1\n\
         [image]\nwidth = {WIDTH}\nheight = {HEIGHT}\naa = 8\n\
         [camera]\nzoom = {ZOOM}\n\
         [animation]\nshutter = [{open}, {close}]\nmotion-samples = {samples}\n\
         [materials.white]\nmatte = [1, 1, 1]\n\
         [[objects]]\n\
         sphere = {{ center = [{START}, 0, -{DEPTH}], radius = {RADIUS} }}\n\
         material = \"white\"\n\
         animate = [{{ translate = [{SPEED}, 0, 0] }}]\n\
         [[lights]]\nposition = [0, 0, 0]\ncolor = [1, 1, 1]\n"
    )
}

/// The film x (in pixels from the left) of the left and right edges of the zoom
/// camera's image of a sphere of radius `RADIUS` centred on `(cx, 0, -DEPTH)`: the
/// rays from the eye tangent to it, at the angles `atan(cx / DEPTH) -+ asin(r / d)`
/// (`d` the distance to the centre), where the camera puts direction `(x, 0, -1)` at
/// film x `w / 2 + zoom min(w, h) x` ([`rt_optics::Camera::Zoom`]).
fn silhouette(cx: f64) -> (f64, f64) {
    let centre = (cx / DEPTH).atan();
    let half = (RADIUS / cx.hypot(DEPTH)).asin();
    let scale = ZOOM * f64::from(WIDTH.min(HEIGHT));
    let film = |angle: f64| 0.5 * f64::from(WIDTH) + scale * angle.tan();
    (film(centre - half), film(centre + half))
}

/// The columns of the middle row that are not black: first and last.
fn lit_columns(loaded: &LoadedScene) -> (u32, u32) {
    let film = loaded.renderer(loaded.image).render();
    let y = HEIGHT / 2;
    let lit: Vec<u32> = (0..WIDTH)
        .filter(|&x| film.pixel(x, y).iter().any(|&c| c > 0.0))
        .collect();
    assert!(!lit.is_empty(), "the sphere is not seen");
    (lit[0], lit[lit.len() - 1])
}

/// Checks that the lit columns span the film from `left` to `right` to within one
/// pixel at each end, and so that the smear's width is `right - left`.
#[track_caller]
fn assert_spans(loaded: &LoadedScene, left: f64, right: f64) {
    let (first, last) = lit_columns(loaded);
    // A pixel is lit if any of its samples sees the sphere: from the one holding
    // `left` to the one holding `right`.
    let width = f64::from(last + 1 - first);
    assert!(
        (f64::from(first) - left.floor()).abs() <= 1.0
            && (f64::from(last) - right.floor()).abs() <= 1.0,
        "lit from column {first} to {last}, expected {left:.2} to {right:.2}"
    );
    assert!(
        (width - (right - left)).abs() <= 1.0,
        "a smear {width} pixels wide, expected {:.2}",
        right - left
    );
}

/// The acceptance test of issue 21: the smear of a sphere moving across the image is
/// as wide as the sphere plus its motion during the shutter (half a frame, here 3
/// units, about 32 pixels), to within a pixel; with a shutter of zero length it is
/// the sphere's own width, at the sphere's place at that instant.
#[test]
fn smear_width_equals_the_motion_during_the_shutter() {
    let open_half = parse(&moving_sphere(0.0, 0.5, 64), "half.toml").unwrap();
    assert_eq!(open_half.motion.len(), 64);
    let (left, _) = silhouette(START);
    let (_, right) = silhouette(START + 0.5 * SPEED);
    assert_spans(&open_half, left, right);
    assert!(right - left > 50.0, "{left} to {right}");

    // The shutter open from a quarter to three quarters: the same length of smear,
    // moved on by a quarter of the frame's motion.
    let later = parse(&moving_sphere(0.25, 0.75, 64), "later.toml").unwrap();
    let (left, _) = silhouette(START + 0.25 * SPEED);
    let (_, right) = silhouette(START + 0.75 * SPEED);
    assert_spans(&later, left, right);

    // A shutter of zero length: one slice, the sphere sharp where it is then.
    let instant = parse(&moving_sphere(0.25, 0.25, 64), "instant.toml").unwrap();
    assert_eq!(instant.motion.len(), 1);
    let (left, right) = silhouette(START + 0.25 * SPEED);
    assert_spans(&instant, left, right);
    // 2r at 10.5 pixels a unit, a little more off the axis.
    assert!(
        (right - left - 2.0 * RADIUS * 10.5).abs() < 0.5,
        "{left} {right}"
    );

    // Frame 1's shutter starts where frame 1 is.
    let source = moving_sphere(0.0, 0.5, 64);
    let frame_one = parse_frame(&source, "one.toml", 1).unwrap();
    let (left, _) = silhouette(START + SPEED);
    let (_, right) = silhouette(START + 1.5 * SPEED);
    assert_spans(&frame_one, left, right);
}

/// The brightness of the smear is the fraction of the shutter a pixel sees the
/// sphere: measured by the albedo pass (1 on the white sphere, 0 on black), along
/// the middle row, it rises linearly from 0 over the sphere's width, stays at
/// `2r / D` (the sphere covers a point for `2r` of its motion `D`) and falls again.
/// Tolerance 0.05: 64 samples a pixel over 64 instants leave each pixel's fraction
/// about one instant (1/64) from the exact one, and a pixel's samples are spread
/// over its width.
#[test]
fn smear_brightness_is_the_fraction_of_the_shutter_covered() {
    let loaded = parse(&moving_sphere(0.0, 0.5, 64), "ramp.toml").unwrap();
    let renderer = loaded.renderer(loaded.image);
    let y = HEIGHT / 2;
    let row = Tile {
        x: 0,
        y,
        width: WIDTH,
        height: 1,
    };
    let mut passes = vec![PassPixel::default(); WIDTH as usize];
    renderer.render_passes(row, &mut passes);
    let travel = 0.5 * SPEED;
    let scale = ZOOM * f64::from(WIDTH.min(HEIGHT)) / DEPTH;
    let mut ramp = 0;
    for (x, pass) in passes.iter().enumerate() {
        // The point of the sphere's path (its plane, nearly) this pixel's centre sees.
        let at = (x as f64 + 0.5 - 0.5 * f64::from(WIDTH)) / scale;
        // The stretch of the centre's path from which the sphere covers it.
        let from = (at - RADIUS).max(START);
        let to = (at + RADIUS).min(START + travel);
        let expected = ((to - from) / travel).max(0.0);
        let measured = f64::from(pass.albedo[0]);
        assert!(
            (measured - expected).abs() <= 0.05,
            "column {x}: covered {measured:.3} of the shutter, expected {expected:.3}"
        );
        if expected > 0.05 && expected < 0.6 {
            ramp += 1;
        }
    }
    // The ramps at both ends are each about the sphere's width, 21 pixels.
    assert!(ramp > 25, "only {ramp} columns on the ramps");
}

/// The slices are the sphere at the shutter's instants: the first at the frame, the
/// last (a shutter open for the whole frame) exactly the next frame, and each
/// between them moved in proportion; a scene without animation has none.
#[test]
fn slices_are_placed_at_the_shutters_instants() {
    let source = moving_sphere(0.0, 1.0, 5);
    let loaded = parse_frame(&source, "slices.toml", 2).unwrap();
    assert_eq!(loaded.motion.len(), 5);
    let centre = |scene: &rt_optics::Scene| scene.geometry.bounds().center();
    for (i, slice) in loaded.motion.iter().enumerate() {
        let expected = START + SPEED * (2.0 + i as f64 / 4.0);
        let c = centre(slice);
        assert!(
            (c.x - expected).abs() < 1e-9 && c.y.abs() < 1e-9,
            "slice {i}: {c}"
        );
    }
    assert_eq!(centre(&loaded.motion[0]), centre(&loaded.scene));
    let next = parse_frame(&source, "slices.toml", 3).unwrap();
    assert_eq!(centre(&loaded.motion[4]), centre(&next.scene));

    // The image of the first slice alone is the frame's image, bit for bit.
    let image = ImageSettings::new(40, 9, 2);
    let still = rt_optics::Renderer::new(&loaded.scene, image).render();
    let first = rt_optics::Renderer::new(&loaded.motion[0], image).render();
    assert_eq!(still.pixels(), first.pixels());

    // Without `animate` steps the shutter changes nothing.
    let still = source.replace("animate = [{ translate = [6, 0, 0] }]\n", "");
    assert!(still.len() < source.len());
    let still = parse(&still, "still.toml").unwrap();
    assert!(still.motion.is_empty());
    assert_eq!(still.warnings.len(), 1);
    assert_eq!(still.warnings[0].kind, rt_scene::WarningKind::NoAnimation);
    assert!(
        still.warnings[0]
            .message
            .contains("`shutter` has nothing to blur"),
        "{}",
        still.warnings[0]
    );
    assert!(loaded.warnings.is_empty());
}

/// Turns and scales take their part too: half a frame of `rotate-y = 90` is 45
/// degrees, and of `scale = 4` is a factor 2 (`4^0.5`).
#[test]
fn rotations_and_scales_are_interpolated() {
    let src = "version = 1\n\
               [animation]\nshutter = [0.5, 0.5]\n\
               [[objects]]\n\
               cuboid = { center = [0, 0, -10], half-size = [2, 1, 1] }\n\
               animate = [{ rotate-y = 90 }, { scale = 4 }]\n";
    let loaded = parse(src, "turn.toml").unwrap();
    let bounds = loaded.motion[0].geometry.bounds();
    // Turned 45 degrees about y: x and z extents (2 + 1) / sqrt(2), then doubled.
    let half = 0.5 * (bounds.max - bounds.min);
    let turned = 3.0 / 2f64.sqrt() * 2.0;
    assert!(
        (half.x - turned).abs() < 1e-9 && (half.z - turned).abs() < 1e-9,
        "{half}"
    );
    assert!((half.y - 2.0).abs() < 1e-9, "{half}");
}

/// Tiles of any shape, adaptive supersampling and the original's image formation
/// (with its tie repair, which traces neighbouring samples in their own slices) give
/// the bits of the whole image.
#[test]
fn tiles_give_the_bits_of_the_whole_image() {
    let loaded = parse(&moving_sphere(0.0, 0.5, 7), "tiles.toml").unwrap();
    let base = ImageSettings::new(48, 21, 3);
    let adaptive = ImageSettings {
        adaptive: Some(0.05),
        ..base
    };
    for image in [base, adaptive, base.with_compat(Compat::Original)] {
        let renderer = loaded.renderer(image);
        let whole = renderer.render();
        for (tw, th) in [(1, 1), (5, 3), (17, 21), (48, 2)] {
            for ty in (0..image.height).step_by(th as usize) {
                for tx in (0..image.width).step_by(tw as usize) {
                    let tile = Tile {
                        x: tx,
                        y: ty,
                        width: tw.min(image.width - tx),
                        height: th.min(image.height - ty),
                    };
                    let mut out = vec![[0.0f32; 3]; tile.len()];
                    renderer.render_tile(tile, &mut out);
                    for (k, pixel) in out.iter().enumerate() {
                        let x = tile.x + k as u32 % tile.width;
                        let y = tile.y + k as u32 / tile.width;
                        assert_eq!(
                            pixel.map(f32::to_bits),
                            whole.pixel(x, y).map(f32::to_bits),
                            "{image:?}: pixel ({x}, {y}) in tile {tile:?}"
                        );
                        assert_eq!(*pixel, renderer.pixel(x, y));
                    }
                }
            }
        }
    }
}

/// The mesh inside a solid placed by transforms.
fn mesh_of(solid: &rt_geom::Solid) -> &std::sync::Arc<rt_geom::Mesh> {
    match solid {
        rt_geom::Solid::Transformed(placed) => mesh_of(&placed.1),
        rt_geom::Solid::Mesh(mesh) => mesh,
        other => panic!("not a placed mesh: {other:?}"),
    }
}

/// Every time slice shares the frame's meshes, from a file and written in place:
/// the file is read once, and no triangle or BVH is built again.
#[test]
fn slices_share_the_frames_meshes() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("tetra.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .unwrap();
    let src = "version = 1\n\
               [animation]\nshutter = [0, 1]\nmotion-samples = 4\n\
               [[objects]]\nmesh = { file = \"tetra.obj\" }\n\
               animate = [{ translate = [1, 0, 0] }]\n\
               [[objects]]\n\
               mesh = { points = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], \
                        faces = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]] }\n\
               animate = [{ rotate-y = 10 }]\n";
    let name = dir.path().join("meshes.toml");
    let loaded = parse(src, &name.display().to_string()).unwrap();
    assert_eq!(loaded.motion.len(), 4);
    let frame: Vec<_> = loaded.scene.geometry.solids().map(mesh_of).collect();
    for slice in &loaded.motion {
        for (solid, mesh) in slice.geometry.solids().zip(&frame) {
            assert!(std::sync::Arc::ptr_eq(mesh_of(solid), mesh));
        }
    }
}

/// An object that does not move (no `animate` steps in it or in a named solid it
/// uses) is the frame's own in every slice; one that uses a moving named solid moves.
#[test]
fn objects_that_do_not_move_are_shared() {
    let src = "version = 1\n\
               [animation]\nshutter = [0, 1]\nmotion-samples = 3\n\
               [solids.spinner]\ncuboid = { half-size = [1, 1, 1] }\n\
               animate = [{ rotate-y = 30 }]\n\
               [solids.still]\ncuboid = { half-size = [1, 1, 1] }\n\
               [solids.pair]\ngroup = [\"still\", \"spinner\"]\n\
               [[objects]]\nsolid = \"still\"\ntransform = [{ translate = [0, 0, -10] }]\n\
               [[objects]]\nsolid = \"pair\"\ntransform = [{ translate = [3, 0, -10] }]\n";
    let loaded = parse(src, "shared.toml").unwrap();
    assert_eq!(loaded.motion.len(), 3);
    let placed = |solid: &rt_geom::Solid| match solid {
        rt_geom::Solid::Transformed(placed) => std::sync::Arc::as_ptr(placed),
        other => panic!("not placed: {other:?}"),
    };
    let frame: Vec<_> = loaded.scene.geometry.solids().map(placed).collect();
    for slice in &loaded.motion[1..] {
        let ptrs: Vec<_> = slice.geometry.solids().map(placed).collect();
        assert_eq!(ptrs[0], frame[0], "the still cube is shared");
        assert_ne!(ptrs[1], frame[1], "the pair holds a spinning cube");
    }
}
