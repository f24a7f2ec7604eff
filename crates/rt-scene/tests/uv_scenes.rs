//! Scene files with images mapped by mesh texture coordinates (`mapping = "uv"`):
//! from an OBJ file's `vt`, a PLY file's `u v` and inline `uvs`, and the errors for
//! a solid that has none. The files are written to a temporary folder, since the
//! image and mesh are found relative to the scene.

use rt_math::{DVec3, Ray};
use rt_optics::Rgb;
use std::path::Path;

/// A 2 x 1 image: left half red, right half blue.
fn write_image(dir: &Path) {
    let mut img = image::RgbImage::new(2, 1);
    img.put_pixel(0, 0, image::Rgb([255, 0, 0]));
    img.put_pixel(1, 0, image::Rgb([0, 0, 255]));
    img.save(dir.join("halves.png")).expect("writes the image");
}

/// A unit quad in the xy plane facing +z, as an OBJ file with texture coordinates
/// that mirror the image left to right (u = 1 - x).
const QUAD_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
                        vt 1 0\nvt 0 0\nvt 0 1\nvt 1 1\n\
                        f 1/1 2/2 3/3 4/4\n";

/// The same quad as PLY with `s t` per vertex.
const QUAD_PLY: &str = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n\
                        property float y\nproperty float z\nproperty float s\nproperty float t\n\
                        element face 1\nproperty list uchar int vertex_indices\nend_header\n\
                        0 0 0 1 0\n1 0 0 0 0\n1 1 0 0 1\n0 1 0 1 1\n4 0 1 2 3\n";

fn scene(mesh: &str) -> String {
    format!(
        "version = 1\n\
         [materials.poster]\n\
         texture = {{ kind = \"image\", file = \"halves.png\", mapping = \"uv\" }}\n\
         [[objects]]\n\
         {mesh}\n\
         material = \"poster\"\n\
         transform = [{{ translate = [-0.5, -0.5, -3] }}]\n"
    )
}

/// The matte colour the scene's material has where a ray from the eye along `dir`
/// meets the poster.
fn colour_towards(loaded: &rt_scene::LoadedScene, dir: DVec3) -> Rgb {
    let s = &loaded.scene;
    let mut scratch = Vec::new();
    let hit = s
        .geometry
        .closest_hit(
            &Ray::new(DVec3::ZERO, dir),
            0.0,
            f64::INFINITY,
            &mut scratch,
        )
        .expect("the poster");
    let material = s.material_of(hit.tag);
    assert!(material.uses_mesh_uvs());
    material.matte_at(&hit, s.geometry.surface_uv(&hit))
}

#[test]
fn obj_ply_and_inline_coordinates_place_the_image() {
    let dir = tempfile::tempdir().expect("temporary folder");
    write_image(dir.path());
    std::fs::write(dir.path().join("quad.obj"), QUAD_OBJ).unwrap();
    std::fs::write(dir.path().join("quad.ply"), QUAD_PLY).unwrap();
    let inline = "mesh = { points = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], faces = \
                  [[0, 1, 2, 3]], uvs = [[1, 0], [0, 0], [0, 1], [1, 1]] }";
    for (name, mesh) in [
        ("obj", "mesh = { file = \"quad.obj\" }"),
        ("ply", "mesh = { file = \"quad.ply\" }"),
        ("inline", inline),
    ] {
        let path = dir.path().join(format!("{name}.toml"));
        std::fs::write(&path, scene(mesh)).unwrap();
        let loaded = rt_scene::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        // Mirrored: a quarter of the way across the quad (u = 3/4) is the centre of
        // the image's blue texel, three quarters (u = 1/4) of its red one; halfway,
        // bilinear filtering mixes them evenly.
        let at = |x: f64| colour_towards(&loaded, DVec3::new(x, 0.0, -3.0));
        let close = |a: Rgb, b: Rgb| (a - b).abs().max_element() < 1e-6;
        assert!(close(at(-0.25), Rgb::Z), "{name}: {}", at(-0.25));
        assert!(close(at(0.25), Rgb::X), "{name}: {}", at(0.25));
        assert!(
            close(at(0.0), Rgb::new(0.5, 0.0, 0.5)),
            "{name}: {}",
            at(0.0)
        );
    }
}

#[test]
fn a_uv_mapped_image_needs_a_mesh_with_coordinates() {
    let dir = tempfile::tempdir().expect("temporary folder");
    write_image(dir.path());
    std::fs::write(
        dir.path().join("bare.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    for (name, shape) in [
        ("sphere", "sphere = { radius = 1 }"),
        ("bare", "mesh = { file = \"bare.obj\" }"),
    ] {
        let path = dir.path().join(format!("{name}.toml"));
        std::fs::write(&path, scene(shape)).unwrap();
        let err = match rt_scene::load(&path) {
            Ok(_) => panic!("{name}: loaded"),
            Err(err) => err,
        };
        // Line 6 is `material = "poster"`; the name's quotes start at column 12.
        assert_eq!(
            err.line_column(),
            Some((6, 12)),
            "{name}: {}",
            err.one_line()
        );
        assert!(
            err.to_string().contains("no mesh in this solid has them"),
            "{name}: {err}"
        );
    }
}

/// Writes into `dir` the quad of [`QUAD_OBJ`] using material `poster` of the
/// library `mtl`, and a scene of it without a `material` (so the library's applies),
/// 3 units in front of the eye; returns the scene's path.
fn mtl_scene(dir: &Path, mtl: &str) -> std::path::PathBuf {
    let obj = format!("mtllib quad.mtl\nusemtl poster\n{QUAD_OBJ}");
    std::fs::write(dir.join("quad.obj"), obj).unwrap();
    std::fs::write(dir.join("quad.mtl"), mtl).unwrap();
    let path = dir.join("mtl.toml");
    std::fs::write(
        &path,
        "version = 1\n[[objects]]\nmesh = { file = \"quad.obj\" }\n\
         transform = [{ translate = [-0.5, -0.5, -3] }]\n",
    )
    .unwrap();
    path
}

#[test]
fn mtl_images_are_placed_by_the_mesh_coordinates() {
    let dir = tempfile::tempdir().expect("temporary folder");
    write_image(dir.path());
    // The image times `Kd`; a second material naming the same image shares it.
    let path = mtl_scene(
        dir.path(),
        "newmtl poster\nKd 0.5 1 1\nmap_Kd halves.png\nnewmtl other\nmap_Kd halves.png\n",
    );
    let loaded = rt_scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let at = |x: f64| colour_towards(&loaded, DVec3::new(x, 0.0, -3.0));
    let close = |a: Rgb, b: Rgb| (a - b).abs().max_element() < 1e-6;
    assert!(close(at(-0.25), Rgb::Z), "{}", at(-0.25));
    assert!(close(at(0.25), Rgb::new(0.5, 0.0, 0.0)), "{}", at(0.25));
}

#[test]
fn missing_mtl_images_are_skipped() {
    let dir = tempfile::tempdir().expect("temporary folder");
    let path = mtl_scene(
        dir.path(),
        "newmtl poster\nKd 0.5 0.25 1\nmap_Kd missing.png\n",
    );
    let loaded = rt_scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let materials = &loaded.scene.materials;
    let poster = materials.last().expect("the MTL material");
    assert_eq!(poster.matte, Rgb::new(0.5, 0.25, 1.0));
    assert!(poster.matte_texture.is_none());
}

#[test]
fn bad_mtl_images_are_located_in_the_library() {
    let dir = tempfile::tempdir().expect("temporary folder");
    write_image(dir.path());
    // A file that is there but is no image.
    std::fs::write(dir.path().join("broken.png"), b"not a png").unwrap();
    for (mtl, line_column, says) in [
        (
            "newmtl poster\nKd 1 1 1\nmap_Kd broken.png\n",
            (3, 8),
            "cannot read image",
        ),
        (
            "newmtl poster\nmap_Kd -s 2 2 1 halves.png\n",
            (2, 8),
            "option `-s` is not read",
        ),
        (
            "newmtl poster\nmap_Kd\n",
            (2, 1),
            "needs an image file name",
        ),
    ] {
        let path = mtl_scene(dir.path(), mtl);
        let err = match rt_scene::load(&path) {
            Ok(_) => panic!("{mtl}: loaded"),
            Err(err) => err,
        };
        let report = format!("{err:?} {err}");
        assert!(report.contains(says), "{mtl}: {report}");
        // The place is in the library, under the scene's error.
        assert!(err.to_string().contains("quad.mtl"), "{mtl}: {err}");
        let found = err.one_line();
        assert!(
            found.contains(&format!("quad.mtl:{}:{}", line_column.0, line_column.1)),
            "{mtl}: {found}"
        );
    }
}
