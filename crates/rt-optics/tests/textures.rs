//! Textures against values worked out by hand: the original program's chess board
//! square by square (also through its demo's transforms), the 3D checker's parity and
//! its faces on cell boundaries, image texture coordinates and bilinear values, and
//! renders: textured ones the same bits however the image is cut up, untextured ones
//! the same bits as before textures.

use rt_geom::{Aggregate, Cuboid, Hit, Plane, Shape, Solid, Sphere, Transform};
use rt_math::{DVec3, Ray};
use rt_optics::texture::{Axis, Checker3d, ChessBoard, ImageTexture, Texels, UvMapping};
use rt_optics::{
    Camera, Film, ImageSettings, Light, Material, Renderer, Rgb, Scene, Texture, TraceOptions,
};

/// The chessboard demo's colours.
const LIGHT: Rgb = Rgb::new(0.75, 0.70, 0.10);
const DARK: Rgb = Rgb::new(0.30, 0.30, 0.40);
const BORDER: Rgb = Rgb::new(0.50, 0.30, 0.10);

/// The chessboard demo's board: inner 4, borders 1 and 1, thickness 0.25.
fn demo_board() -> (ChessBoard, Cuboid) {
    (
        ChessBoard::new(4.0, LIGHT, DARK, BORDER),
        Cuboid::from_half_sizes(2.0 + 1.0, 2.0 + 1.0, 0.125),
    )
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

fn bits(film: &Film) -> Vec<[u32; 3]> {
    film.pixels().iter().map(|p| p.map(f32::to_bits)).collect()
}

fn closest(solid: &Solid, ray: &Ray) -> Option<Hit> {
    solid.closest_hit(ray, 0.0, f64::INFINITY, &mut Vec::new())
}

/// The centre of square `i` (0..8) along one side of the demo board.
fn square_centre(i: u32) -> f64 {
    -2.0 + 0.5 * (f64::from(i) + 0.5)
}

/// Every square of the top face, at its centre: dark exactly when `ix + iy` is even,
/// 32 of each, the corner at `(-x, -y)` dark and the one at `(+x, -y)` light.
#[test]
fn chess_squares_follow_the_originals_parity() {
    let (board, _) = demo_board();
    let mut dark = 0;
    for ix in 0..8 {
        for iy in 0..8 {
            let p = DVec3::new(square_centre(ix), square_centre(iy), 0.125);
            assert_eq!(board.square_at(p, DVec3::Z), Some((ix, iy)));
            let expected = if (ix + iy) % 2 == 0 { DARK } else { LIGHT };
            assert_eq!(board.colour_at(p, DVec3::Z), expected, "square {ix}, {iy}");
            dark += u32::from(expected == DARK);
        }
    }
    assert_eq!(dark, 32);
    let at = |x: f64, y: f64| board.colour_at(DVec3::new(x, y, 0.125), DVec3::Z);
    assert_eq!(at(-1.75, -1.75), DARK);
    assert_eq!(at(1.75, -1.75), LIGHT);
    assert_eq!(at(1.75, 1.75), DARK);
}

/// Square edges, the border band, the sides and the bottom.
#[test]
fn chess_border_sides_and_bottom_have_the_border_colour() {
    let (board, cuboid) = demo_board();
    let top = |x: f64, y: f64| board.colour_at(DVec3::new(x, y, 0.125), DVec3::Z);
    // A square's lower edge belongs to it: x = 0 starts square 4, just below is 3.
    assert_eq!(
        board.square_at(DVec3::new(0.0, -1.75, 0.125), DVec3::Z),
        Some((4, 0))
    );
    assert_eq!(top(0.0, -1.75), DARK);
    assert_eq!(top(-1e-12, -1.75), LIGHT);
    // The squares end strictly inside |x|, |y| < inner / 2, as in the original.
    assert_eq!(top(2.0 - 1e-9, 0.1), LIGHT); // square (7, 4)
    for (x, y) in [(2.0, 0.1), (-2.0, 0.1), (0.1, 2.0), (0.1, -2.0), (2.5, 0.0)] {
        assert_eq!(top(x, y), BORDER, "({x}, {y})");
    }
    assert_eq!(top(-2.9, -2.9), BORDER);
    // The sides and the bottom, even right under or beside the squares.
    let faces = [
        (DVec3::new(3.0, 0.1, 0.0), DVec3::X),
        (DVec3::new(-3.0, 0.1, 0.1), DVec3::NEG_X),
        (DVec3::new(0.1, 3.0, 0.124), DVec3::Y),
        (DVec3::new(0.1, -3.0, -0.1), DVec3::NEG_Y),
        (DVec3::new(-1.75, -1.75, -0.125), DVec3::NEG_Z),
    ];
    for (p, n) in faces {
        assert!(cuboid.contains(p));
        assert_eq!(board.colour_at(p, n), BORDER, "{p} facing {n}");
    }
    // The top is "facing up" within 1e-6 of the cosine: a hair's tilt still counts.
    let tilted = DVec3::new(1e-4, 0.0, 1.0).normalize();
    assert_eq!(
        board.colour_at(DVec3::new(-1.75, -1.75, 0.125), tilted),
        DARK
    );
    let sloped = DVec3::new(1.0, 0.0, 1.0).normalize();
    assert_eq!(
        board.colour_at(DVec3::new(-1.75, -1.75, 0.125), sloped),
        BORDER
    );
}

/// The board with another up axis: on a floor facing `+y`, the squares run along z
/// then x (the cyclic order), and the other faces get the border.
#[test]
fn chess_follows_its_axis() {
    let (board, _) = demo_board();
    let floor = board.with_axis(Axis::Y);
    let at = |z: f64, x: f64, n: DVec3| floor.colour_at(DVec3::new(x, -1.0, z), n);
    assert_eq!(at(-1.75, -1.75, DVec3::Y), DARK);
    assert_eq!(at(1.75, -1.75, DVec3::Y), LIGHT);
    assert_eq!(
        floor.square_at(DVec3::new(-1.75, 0.0, 1.25), DVec3::Y),
        Some((6, 0))
    );
    assert_eq!(at(-1.75, -1.75, DVec3::Z), BORDER);
    let sideways = board.with_axis(Axis::X);
    assert_eq!(
        sideways.square_at(DVec3::new(0.0, 1.25, -1.75), DVec3::X),
        Some((6, 0))
    );
}

/// The chessboard demo's board, placed as in the demo (rotated z 11, then x -62, moved
/// to (-0.35, 0.1, -20)), seen from the eye: a camera ray at each square's centre hits
/// the top face there and reports the square's own colour, and rays at the border
/// band and the front side get the border. So `Hit::local` undoes the demo's
/// transforms exactly enough for the pattern.
#[test]
fn chess_board_seen_through_the_demos_transforms() {
    let (board, cuboid) = demo_board();
    let placement = Transform::rotate_about(DVec3::ZERO, DVec3::Z, 11.0)
        .unwrap()
        .then(&Transform::rotate_about(DVec3::ZERO, DVec3::X, -62.0).unwrap())
        .then(&Transform::translate(DVec3::new(-0.35, 0.1, -20.0)));
    let solid = Solid::leaf(Shape::Cuboid(cuboid), 0).transformed(placement);
    let texture = Texture::Chess(board);
    let seen = |local: DVec3| {
        let target = placement.point_to_world(local);
        let hit = closest(&solid, &Ray::new(DVec3::ZERO, target)).unwrap();
        (
            (hit.local - local).length(),
            texture.colour_at_hit(&hit, None),
        )
    };
    for ix in 0..8 {
        for iy in 0..8 {
            let (miss, colour) = seen(DVec3::new(square_centre(ix), square_centre(iy), 0.125));
            assert!(miss < 1e-9, "square {ix}, {iy} seen {miss} off");
            assert_eq!(colour, if (ix + iy) % 2 == 0 { DARK } else { LIGHT });
        }
    }
    assert_eq!(seen(DVec3::new(2.5, 0.0, 0.125)).1, BORDER);
    // The side nearest the eye after the tilt is the -y side.
    let (miss, colour) = seen(DVec3::new(0.1, -3.0, 0.0));
    assert!(miss < 1e-9);
    assert_eq!(colour, BORDER);
}

/// Cell parity at cell centres, negative cells included.
#[test]
fn checker_colours_cells_by_parity() {
    let (a, b) = (Rgb::new(1.0, 0.0, 0.0), Rgb::new(0.0, 0.0, 1.0));
    let checker = Checker3d { size: 0.5, a, b };
    for i in -3i32..3 {
        for j in -3..3 {
            for k in -3..3 {
                let centre = 0.5 * (DVec3::new(f64::from(i), f64::from(j), f64::from(k)) + 0.5);
                // Any unit normal: the inward step is far smaller than half a cell.
                let colour = checker.colour_at(centre, DVec3::new(0.6, 0.0, 0.8));
                let even = (i + j + k).rem_euclid(2) == 0;
                assert_eq!(colour, if even { a } else { b }, "cell {i} {j} {k}");
            }
        }
    }
}

/// Faces that lie exactly on cell boundaries take the cell behind them, every time:
/// a box from 0 to 1 in a checker of side 1 is all cell (0, 0, 0) whatever its
/// placement and whichever face a ray meets, from outside or inside; the box from
/// -1 to 0 is all cell (-1, -1, -1). In a finer checker (side 1/4) each face point has
/// the colour of the point a little way inside.
#[test]
fn checker_faces_on_cell_boundaries_take_the_cell_behind() {
    let (a, b) = (Rgb::new(1.0, 0.0, 0.0), Rgb::new(0.0, 0.0, 1.0));
    let coarse = Checker3d { size: 1.0, a, b };
    let fine = Checker3d { size: 0.25, a, b };
    let placements = [
        Transform::IDENTITY,
        Transform::rotate_about(DVec3::new(0.3, -0.2, 0.1), DVec3::new(1.0, 2.0, 3.0), 37.0)
            .unwrap()
            .then(&Transform::translate(DVec3::new(-7.25, 3.5, -40.0))),
        Transform::scale_about(DVec3::ZERO, DVec3::new(3.0, 0.5, 1.5))
            .unwrap()
            .then(&Transform::translate(DVec3::new(1e3, -1e3, 5e2))),
    ];
    let mut checked = 0;
    for placement in placements {
        for (corner, expected) in [(DVec3::ZERO, a), (DVec3::NEG_ONE, b)] {
            let cuboid = Cuboid::from_corners(corner, corner + 1.0);
            let solid = Solid::leaf(Shape::Cuboid(cuboid), 0).transformed(placement);
            let centre = placement.point_to_world(corner + 0.5);
            for i in 0..400u32 {
                // Rays from a shell around the box at points of the Fibonacci sphere,
                // aimed at a spread of points inside it.
                let dir = rt_optics::sampling::spherical_fibonacci(i, 400);
                let aim = corner
                    + 0.5
                    + 0.45 * rt_optics::sampling::spherical_fibonacci(i * 7 % 400, 400);
                let origin = centre + 10.0 * dir;
                let ray = Ray::new(origin, placement.point_to_world(aim) - origin);
                let mut hits = Vec::new();
                solid.append_hits(&ray, 0.0, f64::INFINITY, &mut hits);
                assert_eq!(hits.len(), 2);
                for hit in &hits {
                    assert_eq!(coarse.colour_at(hit.local, hit.local_normal), expected);
                    let inside = hit.local - 0.05 * hit.local_normal;
                    let cell = (inside / 0.25).floor();
                    let in_face = (inside / 0.25 - cell)
                        .min_element()
                        .min((cell + 1.0 - inside / 0.25).min_element());
                    if in_face > 1e-6 {
                        assert_eq!(
                            fine.colour_at(hit.local, hit.local_normal),
                            fine.colour_at(inside, hit.local_normal),
                            "{hit:?}"
                        );
                        checked += 1;
                    }
                }
            }
        }
    }
    assert!(checked > 4000, "{checked}");
}

/// A 2 x 2 image: red, green on top; blue, white below.
fn quad_image() -> Texels {
    Texels::new(
        2,
        2,
        vec![
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
        ],
    )
    .unwrap()
}

fn close(a: Rgb, b: Rgb) -> bool {
    (a - b).abs().max_element() < 1e-12
}

/// Planar coordinates, and bilinear values at texel centres, between them and across
/// the wrap.
#[test]
fn planar_image_lookup_is_bilinear_and_repeats() {
    let (red, green, blue, white) = (Rgb::X, Rgb::Y, Rgb::Z, Rgb::ONE);
    // One copy spans 2 x 2 units of the xy plane, bottom-left corner at (1, 1).
    let mapping = UvMapping::planar(DVec3::new(1.0, 1.0, 0.0), 2.0 * DVec3::X, 2.0 * DVec3::Y);
    let uv = mapping.uv(DVec3::new(2.0, 2.5, 7.0)).expect("a projection");
    assert!((uv.x - 0.5).abs() < 1e-15 && (uv.y - 0.75).abs() < 1e-15);
    let texture = ImageTexture {
        texels: quad_image(),
        mapping,
    };
    let at = |x: f64, y: f64| texture.colour_at(DVec3::new(1.0 + x, 1.0 + y, 0.3));
    // Texel centres are at u, v = 1/4 and 3/4, that is x, y = 0.5 and 1.5.
    assert!(close(at(0.5, 1.5), red));
    assert!(close(at(1.5, 1.5), green));
    assert!(close(at(0.5, 0.5), blue));
    assert!(close(at(1.5, 0.5), white));
    // The middle blends all four; a quarter of the way from red to green, 3 : 1.
    assert!(close(at(1.0, 1.0), Rgb::splat(0.5)));
    assert!(close(at(0.75, 1.5), Rgb::new(0.75, 0.25, 0.0)));
    // Half way up from the blue-white row to the red-green row, at a quarter across.
    let lower = 0.75 * blue + 0.25 * white;
    let upper = Rgb::new(0.75, 0.25, 0.0);
    assert!(close(at(0.75, 1.0), 0.5 * (lower + upper)));
    // At the left edge the right column wraps round: red and green half and half.
    assert!(close(at(0.0, 1.5), Rgb::new(0.5, 0.5, 0.0)));
    // And at the top edge the bottom row: red and blue.
    assert!(close(at(0.5, 2.0), Rgb::new(0.5, 0.0, 0.5)));
    // The image repeats, in negative directions too.
    for (dx, dy) in [(2.0, 0.0), (-4.0, 2.0), (6.0, -8.0)] {
        assert!(close(at(0.75 + dx, 1.0 + dy), 0.5 * (lower + upper)));
    }
    // Non-finite coordinates read as 0 instead of spreading NaN.
    assert!(texture.colour_at(DVec3::splat(f64::NAN)).is_finite());
}

/// Longitude and latitude: a texel centre hit exactly, the seam at +x blended across,
/// and the poles clamped to the top and bottom rows.
#[test]
fn spherical_image_lookup_follows_longitude_and_latitude() {
    // 4 x 2: the top row is the northern hemisphere.
    let data: Vec<[f32; 3]> = (0..8).map(|i| [i as f32 / 8.0, 0.0, 1.0]).collect();
    let texels = Texels::new(4, 2, data).unwrap();
    let texel = |x: u32, y: u32| texels.texel(x, y);
    let center = DVec3::new(1.0, 2.0, 3.0);
    let texture = ImageTexture {
        texels: texels.clone(),
        mapping: UvMapping::Spherical { center },
    };
    let at = |dir: DVec3| texture.colour_at(center + 2.0 * dir.normalize());
    // Longitude 45° (u = 1/8), latitude 45° N (v = 3/4): the centre of texel (0, 0).
    let uv = texture
        .mapping
        .uv(center + DVec3::new(0.5, 0.5, 0.5f64.sqrt()))
        .expect("a projection");
    assert!((uv.x - 0.125).abs() < 1e-15 && (uv.y - 0.75).abs() < 1e-15);
    assert!(close(at(DVec3::new(0.5, 0.5, 0.5f64.sqrt())), texel(0, 0)));
    // Longitude 225°, 45° S: texel (2, 1).
    assert!(close(
        at(DVec3::new(-0.5, -0.5, -(0.5f64.sqrt()))),
        texel(2, 1)
    ));
    // On the equator at +x: the seam, columns 3 and 0, rows 0 and 1, a quarter each.
    let seam = 0.25 * (texel(3, 0) + texel(0, 0) + texel(3, 1) + texel(0, 1));
    assert!(close(at(DVec3::X), seam));
    // Just either side of the seam nearly the same colour: no jump across it.
    let above = at(DVec3::new(1.0, 1e-9, 0.0));
    let below = at(DVec3::new(1.0, -1e-9, 0.0));
    assert!((above - below).abs().max_element() < 1e-8);
    // The poles: the top row (u = 0 there), and the bottom row, not wrapped round.
    assert!(close(at(DVec3::Z), 0.5 * (texel(3, 0) + texel(0, 0))));
    assert!(close(at(DVec3::NEG_Z), 0.5 * (texel(3, 1) + texel(0, 1))));
    // A traced sphere placed anywhere shows its own pattern.
    let placement = Transform::rotate_about(DVec3::ZERO, DVec3::new(1.0, -1.0, 0.5), 70.0)
        .unwrap()
        .then(&Transform::translate(DVec3::new(0.0, 0.0, -30.0)));
    let ball = Solid::leaf(Shape::Sphere(Sphere::new(center, 2.0)), 0).transformed(placement);
    let aim = placement.point_to_world(center + DVec3::new(0.3, -0.2, 0.1));
    let hit = closest(&ball, &Ray::new(DVec3::ZERO, aim)).unwrap();
    let expected = texture.colour_at(hit.local);
    assert!(((hit.local - center).length() - 2.0).abs() < 1e-12);
    assert_eq!(Texture::Image(texture).colour_at_hit(&hit, None), expected);
}

#[test]
fn texels_must_fill_the_image() {
    assert!(Texels::new(2, 2, vec![[0.0; 3]; 3]).is_none());
    assert!(Texels::new(0, 0, Vec::<[f32; 3]>::new()).is_none());
    let image = Texels::new(3, 1, vec![[0.5; 3]; 3]).unwrap();
    assert_eq!(
        (image.width(), image.height(), image.data().len()),
        (3, 1, 3)
    );
    // Debug output names the size, not a million texels.
    assert_eq!(format!("{image:?}"), "Texels { width: 3, height: 1, .. }");
}

/// The chessboard demo's board and spheres, with a checker ball and an image on the
/// floor, two of them glossy through a gloss texture: every texture in one scene.
fn textured_scene() -> Scene {
    let (board, cuboid) = demo_board();
    let placement = Transform::rotate_about(DVec3::ZERO, DVec3::Z, 11.0)
        .unwrap()
        .then(&Transform::rotate_about(DVec3::ZERO, DVec3::X, -62.0).unwrap())
        .then(&Transform::translate(DVec3::new(-0.35, 0.1, -20.0)));
    let floor = Plane::through(DVec3::new(0.0, -3.0, 0.0), DVec3::Y);
    let data: Vec<[f32; 3]> = (0..12)
        .map(|i| [(i % 4) as f32 / 3.0, (i / 4) as f32 / 2.0, 0.5])
        .collect();
    let image = Texture::Image(ImageTexture {
        texels: Texels::new(4, 3, data).unwrap(),
        mapping: UvMapping::planar(DVec3::ZERO, 2.5 * DVec3::X, -1.5 * DVec3::Z),
    });
    let checker = Texture::Checker3d(Checker3d {
        size: 0.3,
        a: Rgb::new(0.9, 0.9, 0.9),
        b: Rgb::new(0.2, 0.5, 0.2),
    });
    let solids = vec![
        Solid::leaf(Shape::Cuboid(cuboid), 0).transformed(placement),
        Solid::leaf(
            Shape::Sphere(Sphere::new(DVec3::new(-1.8, 0.0, -17.0), 0.72)),
            1,
        ),
        Solid::leaf(
            Shape::Sphere(Sphere::new(DVec3::new(1.8, 0.0, -17.0), 0.72)),
            2,
        ),
        Solid::leaf(Shape::Plane(floor), 3),
    ];
    let materials = vec![
        Material::DEFAULT.with_matte_texture(Texture::Chess(board)),
        Material::balanced(Rgb::new(0.4, 0.5, 0.7), Rgb::new(0.8, 1.0, 0.7), 0.5)
            .with_matte_texture(checker.clone())
            .with_gloss_texture(checker),
        Material {
            opacity: 0.17,
            ..Material::balanced(Rgb::new(0.4, 0.5, 0.7), Rgb::new(0.8, 1.0, 0.7), 0.95)
        },
        Material::balanced(Rgb::ONE, Rgb::ONE, 0.2)
            .with_matte_texture(image.clone())
            .with_gloss_texture(image),
    ];
    let lights = vec![
        Light::Point {
            position: DVec3::new(-45.0, 25.0, 50.0),
            colour: Rgb::new(0.4, 0.4, 0.1) * 2500.0,
        },
        Light::Point {
            position: DVec3::new(5.0, 90.0, 40.0),
            colour: Rgb::new(0.5, 0.5, 1.5) * 2500.0,
        },
    ];
    let mut s = scene(solids, materials, lights);
    s.camera = Camera::Zoom { zoom: 4.5 };
    s
}

/// A textured render is the same bits on every run and however it is cut up, and its
/// textures show (the board's three colours make at least three distinct hues).
#[test]
fn textured_renders_are_identical_across_runs_and_tiles() {
    let s = textured_scene();
    let renderer = Renderer::new(&s, ImageSettings::new(60, 36, 2));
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
    // The same scene without textures renders differently.
    let mut plain = textured_scene();
    for m in &mut plain.materials {
        m.matte_texture = None;
        m.gloss_texture = None;
    }
    let untextured = Renderer::new(&plain, renderer.image()).render();
    assert_ne!(bits(&whole), bits(&untextured));
}

/// What a material without textures renders is unchanged by textures' existence: a
/// texture of one colour `c` on a white material gives the same bits as the plain
/// colour `c` (matte and gloss alike), so the plain path still computes exactly
/// `opacity * matte * intensity * E`, as the other optics tests check by formula.
#[test]
fn untextured_and_uniformly_textured_renders_agree() {
    let c = Rgb::new(0.8, 0.3, 0.55);
    let uniform = Texture::Checker3d(Checker3d {
        size: 1.0,
        a: c,
        b: c,
    });
    let solids = || {
        vec![
            Solid::leaf(
                Shape::Sphere(Sphere::new(DVec3::new(-1.0, 0.0, -8.0), 1.5)),
                0,
            ),
            Solid::leaf(
                Shape::Sphere(Sphere::new(DVec3::new(1.5, 0.5, -9.0), 1.0)),
                1,
            ),
            Solid::leaf(
                Shape::Plane(Plane::through(DVec3::NEG_Y * 1.5, DVec3::Y)),
                0,
            ),
        ]
    };
    let lights = vec![Light::Point {
        position: DVec3::new(3.0, 8.0, 2.0),
        colour: Rgb::splat(90.0),
    }];
    let plain = scene(
        solids(),
        vec![Material::matte(c), Material::balanced(Rgb::ONE, c, 0.6)],
        lights.clone(),
    );
    let textured = scene(
        solids(),
        vec![
            Material::DEFAULT.with_matte_texture(uniform.clone()),
            Material::balanced(Rgb::ONE, Rgb::ONE, 0.6).with_gloss_texture(uniform),
        ],
        lights,
    );
    let image = ImageSettings::new(40, 30, 2);
    let a = Renderer::new(&plain, image).render();
    let b = Renderer::new(&textured, image).render();
    assert!(a.max_component() > 0.0);
    assert_eq!(bits(&a), bits(&b));
}

/// An image placed by a mesh's texture coordinates shows as a projection does when
/// the coordinates are that projection at the corners (the planar map is affine, so
/// interpolation across each triangle reproduces it): a turned, glossy floor of
/// 8 x 8 quads, rendered once mapped by `uv` and once by the same planar map. Where
/// a hit has no coordinates (a sphere), the texture reads white.
#[test]
fn mesh_coordinates_place_an_image_as_its_projection_does() {
    let data: Vec<[f32; 3]> = (0..12)
        .map(|i| [(i % 4) as f32 / 3.0, (i / 4) as f32 / 2.0, 0.5])
        .collect();
    let texels = Texels::new(4, 3, data).unwrap();
    let planar = UvMapping::planar(DVec3::new(0.3, 0.0, 0.2), 1.5 * DVec3::X, -1.1 * DVec3::Z);
    let n = 8;
    let mut b = rt_geom::MeshBuilder::new();
    let at = |i: usize, j: usize| {
        DVec3::new(
            -6.0 + 12.0 * i as f64 / n as f64,
            0.0,
            2.0 - 14.0 * j as f64 / n as f64,
        )
    };
    for j in 0..=n {
        for i in 0..=n {
            b.add_point(j * (n + 1) + i, at(i, j)).unwrap();
        }
    }
    for j in 0..n {
        for i in 0..n {
            let k = j * (n + 1) + i;
            // Counter-clockwise seen from above (+y).
            let corners = [k, k + 1, k + n + 2, k + n + 1];
            let uvs = corners.map(|c| planar.uv(at(c % (n + 1), c / (n + 1))).unwrap());
            b.add_face_with_uvs(&corners, &uvs, None).unwrap();
        }
    }
    let floor = std::sync::Arc::new(b.build().unwrap());
    let turn = Transform::rotate_about(DVec3::ZERO, DVec3::new(0.2, 1.0, 0.1), 25.0)
        .unwrap()
        .then(&Transform::translate(DVec3::new(0.0, -2.0, -6.0)));
    let ball = Solid::leaf(
        Shape::Sphere(Sphere::new(DVec3::new(1.0, -1.0, -8.0), 1.0)),
        1,
    );
    let lights = vec![Light::Point {
        position: DVec3::new(-3.0, 8.0, 2.0),
        colour: Rgb::splat(120.0),
    }];
    let with = |mapping: UvMapping, ball_mapping: Option<UvMapping>| {
        let image = |mapping| {
            Texture::Image(ImageTexture {
                texels: texels.clone(),
                mapping,
            })
        };
        let floor_material = Material::balanced(Rgb::ONE, Rgb::ONE, 0.3)
            .with_matte_texture(image(mapping))
            .with_gloss_texture(image(mapping));
        let ball_material = Material::balanced(Rgb::new(0.9, 0.4, 0.3), Rgb::ONE, 0.4);
        let ball_material = match ball_mapping {
            Some(m) => ball_material.with_matte_texture(image(m)),
            None => ball_material,
        };
        let solids = vec![
            Solid::Mesh(std::sync::Arc::clone(&floor)).transformed(turn),
            ball.clone(),
        ];
        let mut s = scene(solids, vec![floor_material, ball_material], lights.clone());
        s.camera = Camera::Zoom { zoom: 0.8 };
        s
    };
    let image = ImageSettings::new(48, 36, 2);
    let by_uv = Renderer::new(&with(UvMapping::Mesh, Some(UvMapping::Mesh)), image).render();
    let projected = Renderer::new(&with(planar, None), image).render();
    let scale = projected.max_component();
    assert!(scale > 0.0);
    let mut largest = 0.0f32;
    for (a, b) in by_uv.pixels().iter().zip(projected.pixels()) {
        for k in 0..3 {
            largest = largest.max((a[k] - b[k]).abs());
        }
    }
    assert!(largest <= 1e-5 * scale, "differ by {largest} of {scale}");
    // The image shows: many distinct colours on the floor.
    let mut distinct: Vec<[u32; 3]> = bits(&by_uv);
    distinct.sort_unstable();
    distinct.dedup();
    assert!(distinct.len() > 200, "{} colours", distinct.len());
}
