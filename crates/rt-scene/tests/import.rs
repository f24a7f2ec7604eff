//! Mesh import as a user meets it: good OBJ and PLY files (ASCII, binary in both byte
//! orders, gzip-compressed) load into the mesh they describe, agreeing with tobj and
//! ply-rs-bw on the same files; every broken mesh in `tests/bad-meshes/` (and each
//! broken binary file written here) is rejected with a diagnostic naming the file and
//! its place, snapshotted as a terminal shows it; random damage to valid files never
//! panics; the committed models in `scenes/models/` load.
//!
//! To add a broken mesh, drop a small `.obj` or `.ply` file into `tests/bad-meshes/`
//! whose first `#` or `comment` line says what is wrong, then run
//! `INSTA_UPDATE=always cargo test -p rt-scene --test all` and read the new
//! `crates/rt-scene/tests/snapshots/import__<name>.snap` before committing it.

use flate2::Compression;
use flate2::write::GzEncoder;
use miette::NarratableReportHandler;
use rt_geom::Mesh;
use rt_math::{DVec2, DVec3};
use rt_scene::{
    ErrorKind, ImportOptions, ImportedMaterial, MaterialTags, MeshFormat, SceneError, load_mesh,
    parse_mesh,
};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The repository root (this crate lives two folders below it).
fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .expect("the crate is inside the repository")
        .to_path_buf()
}

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// `path` relative to the repository root, with `/` separators.
fn relative_name(path: &Path) -> String {
    let rel = path
        .strip_prefix(repo_root())
        .expect("the file is inside the repository");
    rel.components()
        .map(|c| c.as_os_str().to_string_lossy())
        .collect::<Vec<_>>()
        .join("/")
}

/// The full report (message, snippet with line numbers, label, help), then the
/// one-line form.
///
/// miette's narratable handler rather than the graphical one `tests/` uses: the
/// graphical handler needs miette's `fancy-base` feature, which nothing enables when
/// this crate is tested alone (`cargo test -p rt-scene`).
fn render(err: &SceneError) -> String {
    let mut out = String::new();
    NarratableReportHandler::new()
        .with_context_lines(1)
        .render_report(&mut out, err)
        .expect("rendering into a String cannot fail");
    format!("{}\n{}\n", out.trim_end(), err.one_line())
}

/// Each face's tag, in file order (a face's triangles all carry its tag).
fn face_tags(mesh: &Mesh) -> Vec<u32> {
    let mut tags = vec![u32::MAX; mesh.face_count()];
    for t in 0..mesh.triangle_count() {
        let face = mesh.triangle_face(t);
        assert!(
            tags[face] == u32::MAX || tags[face] == mesh.triangle_tag(t),
            "face {face} has triangles with different tags"
        );
        tags[face] = mesh.triangle_tag(t);
    }
    tags
}

/// The corner positions of each face's triangles, in a fixed order (the mesh keeps
/// triangles in its BVH's order).
fn face_triangles(mesh: &Mesh) -> Vec<Vec<[DVec3; 3]>> {
    let mut faces = vec![Vec::new(); mesh.face_count()];
    for t in 0..mesh.triangle_count() {
        let corners = mesh.triangle(t).map(|p| mesh.points()[p]);
        faces[mesh.triangle_face(t)].push(corners);
    }
    for triangles in &mut faces {
        sort_triangles(triangles);
    }
    faces
}

fn sort_triangles(triangles: &mut [[DVec3; 3]]) {
    let key = |t: &[DVec3; 3]| t.map(|p| p.to_array());
    triangles.sort_by(|a, b| key(a).partial_cmp(&key(b)).expect("finite"));
}

/// The fan of a polygon given by its corner positions, sorted as [`face_triangles`]
/// sorts.
fn fan(p: impl Fn(usize) -> DVec3, n: usize) -> Vec<[DVec3; 3]> {
    let mut triangles: Vec<_> = (1..n - 1).map(|k| [p(0), p(k), p(k + 1)]).collect();
    sort_triangles(&mut triangles);
    triangles
}

/// The cube of `tests/data/cube.obj`: points, and faces counter-clockwise from
/// outside (0-based).
fn cube() -> (Vec<DVec3>, Vec<Vec<u32>>) {
    let points = (0..8)
        .map(|i: u32| {
            let [x, y] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]][i as usize % 4];
            DVec3::new(x, y, if i < 4 { -1.0 } else { 1.0 })
        })
        .collect();
    let faces = vec![
        vec![0, 3, 2, 1],
        vec![4, 5, 6, 7],
        vec![0, 1, 5, 4],
        vec![2, 3, 7, 6],
        vec![3, 0, 4, 7],
        vec![1, 2, 6, 5],
    ];
    (points, faces)
}

// ---------------------------------------------------------------------------------
// Good files.

#[test]
fn format_follows_the_file_name() {
    assert_eq!(
        MeshFormat::from_name("a.obj"),
        Some((MeshFormat::Obj, false))
    );
    assert_eq!(
        MeshFormat::from_name("dir.x/A.PLY.GZ"),
        Some((MeshFormat::Ply, true))
    );
    assert_eq!(
        MeshFormat::from_name("bunny.obj.gz"),
        Some((MeshFormat::Obj, true))
    );
    assert_eq!(MeshFormat::from_name("a.stl"), None);
    assert_eq!(MeshFormat::from_name("a.gz"), None);
    assert_eq!(MeshFormat::from_name("obj"), None);
}

#[test]
fn obj_with_quads_negative_numbers_normals_and_materials() {
    let options = ImportOptions::default()
        .with_default_tag(1)
        .with_materials(MaterialTags::Numbered { first: 5 });
    let imported = load_mesh(&data("cube.obj"), &options).expect("cube.obj loads");
    let mesh = &imported.mesh;
    let (points, faces) = cube();
    assert_eq!(mesh.points(), &points[..]);
    assert_eq!(mesh.face_count(), 6);
    assert_eq!(mesh.triangle_count(), 12);
    assert!(
        mesh.is_closed(),
        "the cube is closed and consistently wound"
    );
    // Each quad is fanned from its first point, in the file's corner order.
    for (face, triangles) in faces.iter().zip(face_triangles(mesh)) {
        let p = |k: usize| points[face[k] as usize];
        assert_eq!(triangles, fan(p, 4));
    }
    // Every point has one radial normal at all its corners, so normals are kept.
    let normals = mesh.vertex_normals().expect("vertex normals are kept");
    for (n, p) in normals.iter().zip(&points) {
        assert!((*n - p.normalize()).length() < 1e-15, "{n} vs {p}");
    }
    // red, red, blue, blue, ghost (not in cube.mtl: default), red.
    assert_eq!(face_tags(mesh), vec![5, 5, 6, 6, 1, 5]);
    assert_eq!(
        imported.materials,
        vec![
            ImportedMaterial {
                name: "red".into(),
                tag: 5,
                diffuse: Some(DVec3::new(0.8, 0.1, 0.1)),
                diffuse_map: None,
            },
            ImportedMaterial {
                name: "blue".into(),
                tag: 6,
                diffuse: Some(DVec3::new(0.1, 0.2, 0.9)),
                diffuse_map: None,
            },
        ]
    );
}

#[test]
fn obj_material_tags_by_name_or_ignored() {
    let path = data("cube.obj");
    let tag_of = |name: &str| match name {
        "blue" => Some(7),
        "ghost" => Some(8),
        _ => None,
    };
    let by_name = ImportOptions::default().with_materials(MaterialTags::ByName(&tag_of));
    let imported = load_mesh(&path, &by_name).expect("cube.obj loads");
    assert_eq!(face_tags(&imported.mesh), vec![0, 0, 7, 7, 8, 0]);
    let names: Vec<_> = imported
        .materials
        .iter()
        .map(|m| (m.name.as_str(), m.tag, m.diffuse.is_some()))
        .collect();
    assert_eq!(names, vec![("blue", 7, true), ("ghost", 8, false)]);

    let ignore = ImportOptions::default().with_default_tag(3);
    let imported = load_mesh(&path, &ignore).expect("cube.obj loads");
    assert_eq!(face_tags(&imported.mesh), vec![3; 6]);
    assert!(imported.materials.is_empty());

    // In memory without a folder no MTL file is read, so no material is numbered.
    let text = std::fs::read(&path).expect("readable");
    let numbered = ImportOptions::default().with_materials(MaterialTags::Numbered { first: 5 });
    let imported = parse_mesh(&text, "cube.obj", None, &numbered).expect("parses");
    assert_eq!(face_tags(&imported.mesh), vec![0; 6]);
    assert!(imported.materials.is_empty());
}

#[test]
fn obj_without_its_material_library_falls_back_to_the_default_tag() {
    let dir = tempfile::tempdir().expect("temporary folder");
    let obj = dir.path().join("cube.obj");
    std::fs::copy(data("cube.obj"), &obj).expect("copy");
    let options = ImportOptions::default()
        .with_default_tag(2)
        .with_materials(MaterialTags::Numbered { first: 5 });
    let imported = load_mesh(&obj, &options).expect("a missing MTL file is no error");
    assert_eq!(face_tags(&imported.mesh), vec![2; 6]);
    assert!(imported.materials.is_empty());

    // A library that exists but cannot be read is an IO error.
    std::fs::create_dir(dir.path().join("cube.mtl")).expect("folder");
    let err = load_mesh(&obj, &options).expect_err("a folder is no MTL file");
    assert_eq!(err.kind(), ErrorKind::Io);
    assert!(
        err.to_string().starts_with("cannot read material library"),
        "{err}"
    );
}

#[test]
fn obj_normals_are_dropped_unless_each_point_has_exactly_one() {
    let options = ImportOptions::default();
    let base = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nvn 0 0.5 1\n";
    let one = format!("{base}f 1//1 2//1 3//1\nf 2//1 4//1 3//1\n");
    let mesh = parse_mesh(one.as_bytes(), "a.obj", None, &options)
        .expect("parses")
        .mesh;
    assert_eq!(mesh.vertex_normals(), Some(&[DVec3::Z; 4][..]));
    // Point 2 is given two different normals.
    let two = format!("{base}f 1//1 2//1 3//1\nf 2//2 4//1 3//1\n");
    let mesh = parse_mesh(two.as_bytes(), "a.obj", None, &options)
        .expect("parses")
        .mesh;
    assert_eq!(mesh.vertex_normals(), None);
    // A corner without a normal.
    let some = format!("{base}f 1//1 2//1 3//1\nf 2 4//1 3//1\n");
    let mesh = parse_mesh(some.as_bytes(), "a.obj", None, &options)
        .expect("parses")
        .mesh;
    assert_eq!(mesh.vertex_normals(), None);
}

/// The texture coordinates at each corner of each triangle, by the corner's point,
/// in the order faces were added.
fn corner_uvs(mesh: &Mesh) -> Vec<(usize, Vec<(DVec3, DVec2)>)> {
    let mut out: Vec<(usize, Vec<(DVec3, DVec2)>)> = (0..mesh.triangle_count())
        .map(|i| {
            let uvs = mesh.triangle_uvs(i).expect("texture coordinates");
            let corners = mesh
                .triangle(i)
                .into_iter()
                .map(|p| mesh.points()[p])
                .zip(uvs);
            (mesh.triangle_face(i), corners.collect())
        })
        .collect();
    out.sort_by_key(|(face, _)| *face);
    out
}

#[test]
fn obj_texture_coordinates_are_per_corner() {
    let options = ImportOptions::default();
    // A quad whose corner 2 is given two different coordinates by the two faces
    // around it (a seam), and `vt` lines of one, two and three numbers.
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\n\
               vt 0.25\nvt 0.5 0.75\nvt 1 1 0\nvt 0 1\nvt 0.9 0.1\n\
               f 1/1 2/2 3/3 4/4\nf 2/5 5/-5 3/-3\n";
    let mesh = parse_mesh(obj.as_bytes(), "a.obj", None, &options)
        .expect("parses")
        .mesh;
    assert!(mesh.has_uvs());
    let uv = DVec2::new;
    let (x, y) = (DVec3::X, DVec3::Y);
    let expected = vec![
        (
            0,
            vec![
                (DVec3::ZERO, uv(0.25, 0.0)),
                (x, uv(0.5, 0.75)),
                (x + y, uv(1.0, 1.0)),
            ],
        ),
        (
            0,
            vec![
                (DVec3::ZERO, uv(0.25, 0.0)),
                (x + y, uv(1.0, 1.0)),
                (y, uv(0.0, 1.0)),
            ],
        ),
        (
            1,
            vec![
                (x, uv(0.9, 0.1)),
                (2.0 * x, uv(0.25, 0.0)),
                (x + y, uv(1.0, 1.0)),
            ],
        ),
    ];
    let mut got = corner_uvs(&mesh);
    // The two triangles of face 0 in fan order.
    got.sort_by(|a, b| a.0.cmp(&b.0).then(a.1[1].0.y.total_cmp(&b.1[1].0.y)));
    assert_eq!(got, expected);
    // A corner without a `vt`: the mesh has none (and still loads).
    let some = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3\n";
    let mesh = parse_mesh(some.as_bytes(), "a.obj", None, &options)
        .expect("parses")
        .mesh;
    assert!(!mesh.has_uvs());
}

#[test]
fn ply_texture_coordinates_by_any_common_name() {
    for [u, v] in [
        ["u", "v"],
        ["s", "t"],
        ["texture_u", "texture_v"],
        ["texture_s", "texture_t"],
    ] {
        let ply = format!(
            "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float {u}\n\
             property float y\nproperty float z\nproperty float {v}\n\
             element face 1\nproperty list uchar int vertex_indices\nend_header\n\
             0 0.1 0 0 0.2\n1 0.3 0 0 0.4\n1 0.5 1 0 0.6\n0 0.7 1 0 0.8\n4 0 1 2 3\n"
        );
        let mesh = parse_mesh(ply.as_bytes(), "q.ply", None, &ImportOptions::default())
            .expect("parses")
            .mesh;
        let uv = DVec2::new;
        let got = corner_uvs(&mesh);
        let at = |p: DVec3| {
            got.iter()
                .flat_map(|(_, c)| c)
                .find(|(q, _)| *q == p)
                .map(|(_, uv)| *uv)
        };
        assert_eq!(at(DVec3::ZERO), Some(uv(0.1, 0.2)), "{u} {v}");
        assert_eq!(at(DVec3::X), Some(uv(0.3, 0.4)));
        assert_eq!(at(DVec3::new(1.0, 1.0, 0.0)), Some(uv(0.5, 0.6)));
        assert_eq!(at(DVec3::Y), Some(uv(0.7, 0.8)));
    }
}

#[test]
fn obj_extras_are_read_or_skipped() {
    // Homogeneous w divides; vertex colours, vt, lines, points and groups are skipped;
    // CRLF line ends are fine.
    let obj = "v 0 0 0 1 0.5 0.5 0.5\r\nv 2 0 0 2\r\nv 0 1 0 0.1 0.2 0.3\r\nvt 0 0\r\n\
               l 1 2\r\np 1\r\ng a b\r\ns off\r\nf 1/1 2/1 3/1\r\n";
    let mesh = parse_mesh(obj.as_bytes(), "a.obj", None, &ImportOptions::default())
        .expect("parses")
        .mesh;
    assert_eq!(mesh.points(), &[DVec3::ZERO, DVec3::X, DVec3::Y][..]);
    assert_eq!(mesh.triangle_count(), 1);
}

#[test]
fn faces_without_area_can_be_left_out() {
    let path = repo_root().join("tests/bad-meshes/obj-zero-area.obj");
    let err = load_mesh(&path, &ImportOptions::default()).expect_err("rejected by default");
    assert_eq!(err.line_column(), Some((7, 1)));
    let options = ImportOptions::default().with_skip_degenerate_faces(true);
    let imported = load_mesh(&path, &options).expect("loads when asked");
    assert_eq!(imported.skipped_faces, 1);
    assert_eq!(imported.mesh.face_count(), 1);
    // A file of nothing but such faces is still no mesh.
    let flat = "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n";
    let err = parse_mesh(flat.as_bytes(), "flat.obj", None, &options).expect_err("no faces");
    assert_eq!(
        err.to_string(),
        "flat.obj: every face of the file has no area"
    );
}

#[test]
fn non_convex_polygons_are_fanned_anyway() {
    // An L-shaped hexagon, counter-clockwise seen from +z. Fanned from its first point,
    // the triangle (0,0) (1,2) (1,1) is wound the other way.
    let obj = "v 0 0 0\nv 2 0 0\nv 2 2 0\nv 1 2 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4 5 6\n";
    let mesh = parse_mesh(obj.as_bytes(), "l.obj", None, &ImportOptions::default())
        .expect("a non-convex face is fanned")
        .mesh;
    // Fanned, the polygon becomes one face per triangle.
    assert_eq!((mesh.face_count(), mesh.triangle_count()), (4, 4));
    let p = |k: usize| mesh.points()[k];
    let mut triangles: Vec<_> = (0..4).map(|t| mesh.triangle(t).map(p)).collect();
    sort_triangles(&mut triangles);
    assert_eq!(triangles, fan(p, 6));
    // Fanned from its inner corner, the same L is accepted as one face.
    let inner = "v 1 1 0\nv 0 1 0\nv 0 0 0\nv 2 0 0\nv 2 2 0\nv 1 2 0\nf 1 2 3 4 5 6\n";
    let mesh = parse_mesh(inner.as_bytes(), "l.obj", None, &ImportOptions::default())
        .expect("parses")
        .mesh;
    assert_eq!((mesh.face_count(), mesh.triangle_count()), (1, 4));
    // A convex polygon stays one face.
    let hex = "v 1 0 0\nv 2 1 0\nv 2 2 0\nv 1 3 0\nv 0 2 0\nv 0 1 0\nf 1 2 3 4 5 6\n";
    let mesh = parse_mesh(hex.as_bytes(), "h.obj", None, &ImportOptions::default())
        .expect("parses")
        .mesh;
    assert_eq!((mesh.face_count(), mesh.triangle_count()), (1, 4));
}

/// How a test PLY file is encoded.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Encoding {
    Ascii,
    LittleEndian,
    BigEndian,
}

/// The types a test PLY file gives its properties.
#[derive(Clone, Copy, Debug)]
struct PlyTypes {
    coordinate: &'static str,
    count: &'static str,
    index: &'static str,
}

/// A PLY writer for tests: the cube (with normals if asked), plus properties and an
/// element the importer must skip, in the given types.
fn write_ply(encoding: Encoding, types: PlyTypes, normals: bool) -> Vec<u8> {
    let (points, faces) = cube();
    let format = match encoding {
        Encoding::Ascii => "ascii",
        Encoding::LittleEndian => "binary_little_endian",
        Encoding::BigEndian => "binary_big_endian",
    };
    let c = types.coordinate;
    let mut out = format!("ply\nformat {format} 1.0\ncomment the cube\nobj_info test\n");
    out += &format!("element vertex 8\nproperty {c} x\nproperty uchar red\n");
    out += &format!("property {c} y\nproperty {c} z\n");
    if normals {
        out += &format!("property {c} nx\nproperty {c} ny\nproperty {c} nz\n");
    }
    out += "element edge 1\nproperty int vertex1\nproperty int vertex2\n";
    out += &format!(
        "element face 6\nproperty uchar flags\nproperty list {} {} vertex_indices\n",
        types.count, types.index
    );
    out += "property list uchar float texcoord\nend_header\n";
    let mut bytes = out.into_bytes();
    let put = |bytes: &mut Vec<u8>, ty: &str, v: f64| {
        if encoding == Encoding::Ascii {
            let text = match ty {
                "float" => format!("{} ", v as f32),
                "double" => format!("{v} "),
                _ => format!("{} ", v as i64),
            };
            bytes.extend_from_slice(text.as_bytes());
            return;
        }
        macro_rules! push {
            ($x:expr) => {
                if encoding == Encoding::BigEndian {
                    bytes.extend_from_slice(&$x.to_be_bytes())
                } else {
                    bytes.extend_from_slice(&$x.to_le_bytes())
                }
            };
        }
        match ty {
            "char" => push!(v as i8),
            "uchar" => push!(v as u8),
            "short" => push!(v as i16),
            "ushort" => push!(v as u16),
            "int" => push!(v as i32),
            "uint" => push!(v as u32),
            "float" => push!(v as f32),
            "double" => push!(v),
            other => panic!("no PLY type {other}"),
        }
    };
    let end_line = |bytes: &mut Vec<u8>| {
        if encoding == Encoding::Ascii {
            bytes.pop();
            bytes.push(b'\n');
        }
    };
    for p in &points {
        put(&mut bytes, c, p.x);
        put(&mut bytes, "uchar", 200.0);
        put(&mut bytes, c, p.y);
        put(&mut bytes, c, p.z);
        if normals {
            for n in (2.0 * *p).to_array() {
                put(&mut bytes, c, n);
            }
        }
        end_line(&mut bytes);
    }
    put(&mut bytes, "int", 0.0);
    put(&mut bytes, "int", 1.0);
    end_line(&mut bytes);
    for (i, f) in faces.iter().enumerate() {
        put(&mut bytes, "uchar", 1.0);
        put(&mut bytes, types.count, f.len() as f64);
        for &v in f {
            put(&mut bytes, types.index, f64::from(v));
        }
        // Faces alternate between no texture coordinates and two.
        let uv = if i % 2 == 0 {
            &[][..]
        } else {
            &[0.25, 0.5][..]
        };
        put(&mut bytes, "uchar", uv.len() as f64);
        for &x in uv {
            put(&mut bytes, "float", x);
        }
        end_line(&mut bytes);
    }
    bytes
}

const TYPES: [PlyTypes; 4] = [
    PlyTypes {
        coordinate: "float",
        count: "uchar",
        index: "int",
    },
    PlyTypes {
        coordinate: "double",
        count: "int",
        index: "uint",
    },
    PlyTypes {
        coordinate: "float",
        count: "ushort",
        index: "ushort",
    },
    PlyTypes {
        coordinate: "double",
        count: "char",
        index: "uchar",
    },
];

/// Checks `mesh` is the cube of [`write_ply`].
fn assert_is_cube(mesh: &Mesh, normals: bool, what: &str) {
    let (points, faces) = cube();
    assert_eq!(mesh.points(), &points[..], "{what}");
    assert_eq!(mesh.face_count(), 6, "{what}");
    assert_eq!(mesh.triangle_count(), 12, "{what}");
    assert!(mesh.is_closed(), "{what}");
    for (face, triangles) in faces.iter().zip(face_triangles(mesh)) {
        let p = |k: usize| points[face[k] as usize];
        assert_eq!(triangles, fan(p, 4), "{what}");
    }
    match mesh.vertex_normals() {
        Some(n) if normals => {
            for (n, p) in n.iter().zip(&points) {
                assert!((*n - p.normalize()).length() < 1e-7, "{what}: {n} vs {p}");
            }
        }
        None if !normals => {}
        n => panic!("{what}: normals {n:?}"),
    }
    assert_eq!(face_tags(mesh), vec![4; 6], "{what}");
}

#[test]
fn ply_ascii_and_binary_in_both_byte_orders() {
    let options = ImportOptions::default().with_default_tag(4);
    for encoding in [Encoding::Ascii, Encoding::LittleEndian, Encoding::BigEndian] {
        for types in TYPES {
            for normals in [false, true] {
                let what = format!("{encoding:?} {types:?} normals {normals}");
                let bytes = write_ply(encoding, types, normals);
                let imported = parse_mesh(&bytes, "cube.ply", None, &options)
                    .unwrap_or_else(|e| panic!("{what}: {}", render(&e)));
                assert_is_cube(&imported.mesh, normals, &what);
                assert!(imported.materials.is_empty());
                agrees_with_ply_rs(&bytes, &imported.mesh, &what);
            }
        }
    }
}

/// ply-rs-bw reads the same points and faces.
fn agrees_with_ply_rs(bytes: &[u8], mesh: &Mesh, what: &str) {
    use ply_rs_bw::parser::Parser;
    use ply_rs_bw::ply::{DefaultElement, Property};
    let ply = Parser::<DefaultElement>::new()
        .read_ply(&mut &bytes[..])
        .unwrap_or_else(|e| panic!("{what}: ply-rs-bw: {e}"));
    let number = |p: &Property| match *p {
        Property::Float(x) => f64::from(x),
        Property::Double(x) => x,
        ref other => panic!("{what}: coordinate {other:?}"),
    };
    let points: Vec<DVec3> = ply.payload["vertex"]
        .iter()
        .map(|v| DVec3::new(number(&v["x"]), number(&v["y"]), number(&v["z"])))
        .collect();
    assert_eq!(mesh.points(), &points[..], "{what}");
    let faces: Vec<Vec<usize>> = ply.payload["face"]
        .iter()
        .map(|f| match &f["vertex_indices"] {
            Property::ListInt(v) => v.iter().map(|&i| i as usize).collect(),
            Property::ListUInt(v) => v.iter().map(|&i| i as usize).collect(),
            Property::ListUShort(v) => v.iter().map(|&i| usize::from(i)).collect(),
            Property::ListUChar(v) => v.iter().map(|&i| usize::from(i)).collect(),
            other => panic!("{what}: indices {other:?}"),
        })
        .collect();
    for t in 0..mesh.triangle_count() {
        let face = &faces[mesh.triangle_face(t)];
        let [a, b, c] = mesh.triangle(t);
        assert_eq!(a, face[0], "{what}: fanned from the first point");
        assert!(
            face.windows(2).any(|w| w == [b, c]),
            "{what}: triangle {t} is not a fan triangle of its face"
        );
    }
}

#[test]
fn ply_with_crlf_blank_lines_and_any_element_order() {
    // Faces before vertices; CRLF; blank lines in the data.
    let ply = "ply\r\nformat ascii 1.0\r\nelement face 1\r\n\
               property list uchar int vertex_index\r\n\
               element vertex 3\r\nproperty double z\r\nproperty double y\r\nproperty double x\r\n\
               end_header\r\n3 0 1 2\r\n\r\n0 0 0\r\n0 0 1\r\n  0 1 0  \r\n\r\n";
    let mesh = parse_mesh(ply.as_bytes(), "t.ply", None, &ImportOptions::default())
        .unwrap_or_else(|e| panic!("{}", render(&e)))
        .mesh;
    assert_eq!(mesh.points(), &[DVec3::ZERO, DVec3::X, DVec3::Y][..]);
    assert_eq!(mesh.triangle_count(), 1);
}

fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut encoder = GzEncoder::new(Vec::new(), Compression::default());
    encoder.write_all(bytes).expect("compresses");
    encoder.finish().expect("compresses")
}

#[test]
fn gzip_compressed_files_round_trip() {
    let dir = tempfile::tempdir().expect("temporary folder");
    let options = ImportOptions::default().with_default_tag(4);
    for encoding in [Encoding::Ascii, Encoding::LittleEndian, Encoding::BigEndian] {
        let bytes = write_ply(encoding, TYPES[0], true);
        let path = dir.path().join("cube.ply.gz");
        std::fs::write(&path, gzip(&bytes)).expect("writes");
        let imported =
            load_mesh(&path, &options).unwrap_or_else(|e| panic!("{encoding:?}: {}", render(&e)));
        assert_is_cube(&imported.mesh, true, &format!("{encoding:?} .ply.gz"));
    }
    // An OBJ file, compressed, with its material library beside it uncompressed.
    let obj = std::fs::read(data("cube.obj")).expect("readable");
    std::fs::write(dir.path().join("cube.obj.gz"), gzip(&obj)).expect("writes");
    std::fs::copy(data("cube.mtl"), dir.path().join("cube.mtl")).expect("copy");
    let numbered = ImportOptions::default().with_materials(MaterialTags::Numbered { first: 5 });
    let imported = load_mesh(&dir.path().join("cube.obj.gz"), &numbered).expect("loads");
    assert_eq!(face_tags(&imported.mesh), vec![5, 5, 6, 6, 0, 5]);
    // Two gzip members, as `cat a.gz b.gz` makes, are one file.
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let mut two = gzip(text.as_bytes());
    two.extend(gzip(b"f 1 2 3\n"));
    let imported = parse_mesh(&two, "t.obj.gz", None, &options).expect("two members");
    assert_eq!(imported.mesh.triangle_count(), 1);
}

/// Files are read as a stream, line by line; an error reads the file again to show
/// it. What is reported is what a reader of the whole file would find first: a bad
/// gzip stream, then a byte that is not UTF-8, then the first problem in the text;
/// and a face's problem is placed at its word in the decompressed text.
#[test]
fn streamed_files_report_the_first_problem_in_file_order() {
    let dir = tempfile::tempdir().expect("temporary folder");
    let write = |name: &str, bytes: &[u8]| {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).expect("writes");
        path
    };
    let options = ImportOptions::default();
    let one_line = |path: &Path| {
        load_mesh(path, &options)
            .err()
            .unwrap_or_else(|| panic!("{}: loaded", path.display()))
            .one_line()
    };
    let name_of = |path: &Path| path.display().to_string();

    // A face's vertex out of range, in a compressed file: placed at its corner.
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 3\nf 1 2 9\n";
    let path = write("far.obj.gz", &gzip(obj.as_bytes()));
    assert_eq!(
        one_line(&path),
        format!(
            "{}:6:7: face uses vertex 9, but the file has only 3 vertices",
            name_of(&path)
        )
    );
    // The same in an ASCII PLY file's list.
    let ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
               property float z\nelement face 1\nproperty list uchar int vertex_indices\n\
               end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 5 2\n";
    let path = write("far.ply.gz", &gzip(ply.as_bytes()));
    assert_eq!(
        one_line(&path),
        format!(
            "{}:13:5: face uses vertex 5, but the file has only 3 vertices",
            name_of(&path)
        )
    );

    // A bad statement early, and the gzip stream cut short later: the statement is
    // reported (the file is not read past it, nor again whole to show it).
    let mut long = String::from("v 0 0 0\nvx 1 0 0\n");
    for i in 0..20_000 {
        long.push_str(&format!("v {i} {} 0.5\n", i % 7));
    }
    long.push_str("f 1 2 3\n");
    let packed = gzip(long.as_bytes());
    let path = write("cut.obj.gz", &packed[..packed.len() * 3 / 4]);
    assert_eq!(
        one_line(&path),
        format!("{}:2:1: unknown OBJ statement `vx`", name_of(&path))
    );
    // Cut before any problem, the cut is.
    let good = long.replace("vx", "v");
    let packed = gzip(good.as_bytes());
    let path = write("cut-good.obj.gz", &packed[..packed.len() * 3 / 4]);
    assert_eq!(
        one_line(&path),
        format!("{}: the gzip data is truncated", name_of(&path))
    );

    // A bad statement on line 2 and a byte that is not UTF-8 on line 4: the first.
    let mut bytes = b"v 0 0 0\nvx 1 0 0\nv 0 1 0\n# caf".to_vec();
    bytes.extend([0xe9, b'\n']);
    let path = write("latin1.obj", &bytes);
    assert_eq!(
        one_line(&path),
        format!("{}:2:1: unknown OBJ statement `vx`", name_of(&path))
    );
    // Without the statement, the byte, placed at its character.
    let mut bytes = b"v 0 0 0\nv 1 0 0\nv 0 1 0\n# caf".to_vec();
    bytes.extend([0xe9, b'\n']);
    let path = write("latin1-only.obj", &bytes);
    assert_eq!(
        one_line(&path),
        format!("{}:4:6: the file is not UTF-8 text", name_of(&path))
    );
    // A byte that is not UTF-8 in an ASCII PLY file's data, compressed.
    let mut bytes = ply.replace("0 1 0\n", "0 1 0 \n").into_bytes();
    let at = bytes.len() - 10;
    bytes[at] = 0xff;
    let path = write("latin1.ply.gz", &gzip(&bytes));
    let err = load_mesh(&path, &options).expect_err("not text");
    assert_eq!(err.line_column(), Some((12, 6)), "{}", err.one_line());
    assert!(err.one_line().ends_with("the file is not UTF-8 text"));
}

/// A named pipe cannot be read twice: it is read whole first, so its errors are still
/// shown in its text, and no second read blocks waiting for a writer.
#[cfg(unix)]
#[test]
fn a_named_pipe_is_read_once() {
    let dir = tempfile::tempdir().expect("temporary folder");
    let fifo = dir.path().join("pipe.obj");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo runs");
    assert!(made.success(), "mkfifo failed");
    let writer = {
        let fifo = fifo.clone();
        // Opening a pipe for writing waits for the reader.
        std::thread::spawn(move || std::fs::write(fifo, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"))
    };
    let (send, receive) = std::sync::mpsc::channel();
    let path = fifo.clone();
    std::thread::spawn(move || {
        let result = load_mesh(&path, &ImportOptions::default()).map(|_| ());
        let _ = send.send(result.map_err(|e| e.one_line()));
    });
    let result = receive
        .recv_timeout(std::time::Duration::from_secs(30))
        .expect("the import of a pipe finishes");
    writer.join().expect("writer").expect("writes");
    assert_eq!(
        result,
        Err(format!(
            "{}:4:7: face uses vertex 9, but the file has only 3 vertices",
            fifo.display()
        ))
    );
}

#[test]
fn missing_and_unreadable_files_are_io_errors() {
    let dir = tempfile::tempdir().expect("temporary folder");
    let path = dir.path().join("nothing.ply");
    let err = load_mesh(&path, &ImportOptions::default()).expect_err("no such file");
    assert_eq!(err.kind(), ErrorKind::Io);
    assert_eq!(err.line_column(), None);
    assert!(
        err.to_string().starts_with("cannot read mesh file"),
        "{err}"
    );
    let err = load_mesh(dir.path(), &ImportOptions::default()).expect_err("a folder");
    assert_eq!(
        err.kind(),
        ErrorKind::Invalid,
        "a folder has no mesh format"
    );
    let folder = dir.path().join("folder.obj");
    std::fs::create_dir(&folder).expect("folder");
    let err = load_mesh(&folder, &ImportOptions::default()).expect_err("a folder");
    assert_eq!(err.kind(), ErrorKind::Io);
}

// ---------------------------------------------------------------------------------
// The committed models.

/// tobj reads the same triangles (in `f32`).
fn agrees_with_tobj(path: &Path, mesh: &Mesh) {
    let (models, _) = tobj::load_obj(
        path,
        &tobj::LoadOptions {
            triangulate: true,
            single_index: true,
            ..Default::default()
        },
    )
    .expect("tobj reads it");
    assert_eq!(models.len(), 1);
    let m = &models[0].mesh;
    assert_eq!(m.indices.len(), 3 * mesh.triangle_count());
    let tobj_point = |i: u32| {
        let i = 3 * i as usize;
        DVec3::new(
            m.positions[i].into(),
            m.positions[i + 1].into(),
            m.positions[i + 2].into(),
        )
    };
    for t in 0..mesh.triangle_count() {
        let face = mesh.triangle_face(t);
        for (k, p) in mesh.triangle(t).into_iter().enumerate() {
            let theirs = tobj_point(m.indices[3 * face + k]);
            let ours = mesh.points()[p];
            assert!(
                (ours - theirs).abs().max_element() <= 1e-6 * ours.abs().max_element().max(1.0),
                "{}: triangle {t} corner {k}: {ours} vs {theirs}",
                path.display()
            );
        }
    }
}

#[test]
fn committed_models_load() {
    let models = repo_root().join("scenes/models");
    for (name, points, triangles, closed) in [
        ("bunny.obj", 1839, 3674, true),
        ("teapot.obj", 792, 992, false),
    ] {
        let path = models.join(name);
        let imported = load_mesh(&path, &ImportOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {}", render(&e)));
        let mesh = &imported.mesh;
        assert_eq!(mesh.points().len(), points, "{name}");
        assert_eq!(mesh.triangle_count(), triangles, "{name}");
        assert_eq!(mesh.face_count(), triangles, "{name}");
        assert_eq!(mesh.is_closed(), closed, "{name}");
        assert_eq!(mesh.vertex_normals(), None, "{name}");
        agrees_with_tobj(&path, mesh);
        let header = std::fs::read_to_string(&path).expect("readable");
        assert!(
            header.contains("Licence (package.json `license` field): Public Domain."),
            "{name}: the header names the licence"
        );
    }
    // The bunny is closed and wound outward: its winding number is 1 inside.
    let bunny = load_mesh(&models.join("bunny.obj"), &ImportOptions::default())
        .expect("loads")
        .mesh;
    let centre = 0.5 * (bunny.bounds().min + bunny.bounds().max);
    assert!((bunny.winding_number(centre) - 1.0).abs() < 1e-9);
    assert!(bunny.contains(centre));
}

/// The models `cargo xtask fetch-models` puts in `models/` (not committed) load, if
/// `RT_TEST_FETCHED_MODELS` is set: large real-world PLY files, too slow to read on
/// every run.
#[test]
fn fetched_models_load_when_asked() {
    if std::env::var_os("RT_TEST_FETCHED_MODELS").is_none() {
        return;
    }
    let dir = repo_root().join("models");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
        .map(|entry| entry.expect("readable folder entry").path())
        .filter(|p| MeshFormat::from_name(&p.to_string_lossy()).is_some())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no models in {}", dir.display());
    for path in &files {
        let start = std::time::Instant::now();
        let options = ImportOptions::default().with_skip_degenerate_faces(true);
        let imported = load_mesh(path, &options).unwrap_or_else(|e| panic!("{}", render(&e)));
        let mesh = &imported.mesh;
        eprintln!(
            "{}: {} points, {} triangles ({} faces without area left out), closed {}, \
             normals {}, {:.2?}",
            relative_name(path),
            mesh.points().len(),
            mesh.triangle_count(),
            imported.skipped_faces,
            mesh.is_closed(),
            mesh.vertex_normals().is_some(),
            start.elapsed()
        );
    }
}

// ---------------------------------------------------------------------------------
// Broken files.

/// What a broken mesh says is wrong: its first `#` or `comment` line, or else its
/// first line.
fn description(bytes: &[u8], name: &str) -> String {
    let text = String::from_utf8_lossy(bytes);
    text.lines()
        .find_map(|l| l.strip_prefix('#').or_else(|| l.strip_prefix("comment ")))
        .or_else(|| text.lines().next())
        .map(|l| l.trim().to_owned())
        .unwrap_or_else(|| panic!("{name}: no line says what is wrong"))
}

#[test]
fn bad_meshes_are_rejected_with_a_located_diagnostic() {
    let dir = repo_root().join("tests/bad-meshes");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
        .map(|entry| entry.expect("readable folder entry").path())
        .filter(|p| MeshFormat::from_name(&p.to_string_lossy()).is_some())
        .collect();
    files.sort();
    assert!(
        files.len() >= 10,
        "expected at least 10 bad meshes, found {}",
        files.len()
    );
    let options = ImportOptions::default().with_materials(MaterialTags::Numbered { first: 1 });
    let root = format!("{}/", repo_root().display());
    for path in &files {
        let name = relative_name(path);
        let bytes = std::fs::read(path).expect("readable bad mesh");
        // `load_mesh` is what a scene calls; it must agree with `parse_mesh`, which is
        // given the relative name so the snapshot is independent of the checkout path.
        let loaded = load_mesh(path, &options)
            .err()
            .unwrap_or_else(|| panic!("{name}: loaded without error"));
        let err = parse_mesh(&bytes, &name, Some(&dir), &options)
            .err()
            .unwrap_or_else(|| panic!("{name}: parsed without error"));
        assert_eq!(err.kind(), ErrorKind::Invalid, "{name}: {}", err.one_line());
        assert_eq!(loaded.kind(), err.kind(), "{name}");
        assert_eq!(loaded.line_column(), err.line_column(), "{name}");
        assert_eq!(
            loaded.to_string().replace(&root, ""),
            err.to_string(),
            "{name}"
        );
        assert!(
            err.line_column().is_some() || err.to_string().starts_with(&format!("{name}: ")),
            "{name}: neither a place nor the file's name: {}",
            err.one_line()
        );
        let stem = path
            .file_name()
            .expect("file name")
            .to_string_lossy()
            .replace('.', "-");
        let what = description(&bytes, &name);
        insta::with_settings!({ description => what, omit_expression => true }, {
            insta::assert_snapshot!(stem, render(&err));
        });
    }
}

/// Bytes of a little-endian binary PLY triangle, with `header` lines after the format,
/// then `data`.
fn binary_ply(big_endian: bool, header: &str, data: &[u8]) -> Vec<u8> {
    let order = if big_endian { "big" } else { "little" };
    let mut bytes =
        format!("ply\nformat binary_{order}_endian 1.0\n{header}end_header\n").into_bytes();
    bytes.extend_from_slice(data);
    bytes
}

/// The triangle (0,0,0), (1,0,0), (0,1,0) as three float vertices, little-endian.
fn triangle_vertices_le() -> Vec<u8> {
    [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|x| x.to_le_bytes())
        .collect()
}

const XYZ: &str = "property float x\nproperty float y\nproperty float z\n";

#[test]
fn bad_binary_meshes_are_rejected_with_element_and_byte() {
    let face_le = |indices: &[i32]| {
        let mut b = vec![indices.len() as u8];
        b.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
        b
    };
    let face_header = "element face 1\nproperty list uchar int vertex_indices\n";
    let vertex_header = format!("element vertex 3\n{XYZ}");
    let mut whole = triangle_vertices_le();
    whole.extend(face_le(&[0, 1, 2]));

    let mut cases: Vec<(&str, &str, Vec<u8>)> = Vec::new();
    // Ends in the middle of the second vertex.
    cases.push((
        "binary-truncated-vertex.ply",
        "The data ends in the middle of vertex 1.",
        binary_ply(
            false,
            &format!("{vertex_header}{face_header}"),
            &triangle_vertices_le()[..17],
        ),
    ));
    // Four billion vertices claimed, 12 bytes given: no buffer is sized by the count.
    cases.push((
        "binary-huge-vertex-count.ply",
        "The header claims four billion vertices; the data holds one.",
        binary_ply(
            false,
            &format!("element vertex 4000000000\n{XYZ}{face_header}"),
            &triangle_vertices_le()[..12],
        ),
    ));
    // A face list claiming 4294967295 indices.
    let mut huge_list = triangle_vertices_le();
    huge_list.extend(u32::MAX.to_le_bytes());
    huge_list.extend([0; 8]);
    cases.push((
        "binary-huge-list.ply",
        "A face's list claims 4294967295 vertex indices in a small file.",
        binary_ply(
            false,
            &format!("{vertex_header}element face 1\nproperty list uint int vertex_indices\n"),
            &huge_list,
        ),
    ));
    // A NaN coordinate.
    let mut nan = triangle_vertices_le();
    nan[16..20].copy_from_slice(&f32::NAN.to_le_bytes());
    nan.extend(face_le(&[0, 1, 2]));
    cases.push((
        "binary-nan-coordinate.ply",
        "Vertex 1's y is NaN.",
        binary_ply(false, &format!("{vertex_header}{face_header}"), &nan),
    ));
    // A vertex index out of range, big-endian.
    let mut be: Vec<u8> = [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|x| x.to_be_bytes())
        .collect();
    be.push(3);
    be.extend([0u32, 1, 7].iter().flat_map(|i| i.to_be_bytes()));
    cases.push((
        "binary-index-out-of-range.ply",
        "Big-endian: face 0 names vertex 7 of three.",
        binary_ply(
            true,
            &format!("{vertex_header}element face 1\nproperty list uchar uint vertex_indices\n"),
            &be,
        ),
    ));
    // A negative vertex index.
    let mut negative = triangle_vertices_le();
    negative.extend(face_le(&[0, -1, 2]));
    cases.push((
        "binary-negative-index.ply",
        "Face 0 names vertex -1.",
        binary_ply(false, &format!("{vertex_header}{face_header}"), &negative),
    ));
    // A repeated vertex.
    let mut repeated = triangle_vertices_le();
    repeated.extend(face_le(&[0, 1, 1]));
    cases.push((
        "binary-repeated-index.ply",
        "Face 0 names vertex 1 twice.",
        binary_ply(false, &format!("{vertex_header}{face_header}"), &repeated),
    ));
    // Gzip trouble.
    let good = binary_ply(false, &format!("{vertex_header}{face_header}"), &whole);
    let packed = gzip(&good);
    cases.push((
        "gzip-truncated.ply.gz",
        "The gzip data stops half way.",
        packed[..packed.len() / 2].to_vec(),
    ));
    cases.push((
        "gzip-without-gz.ply",
        "Gzip-compressed data in a file named .ply.",
        packed.clone(),
    ));
    cases.push((
        "gzip-not-compressed.ply.gz",
        "A file named .gz that is not gzip-compressed.",
        good.clone(),
    ));
    // The header is not text.
    let mut header_bytes = good.clone();
    header_bytes[30] = 0xff;
    cases.push((
        "binary-header-not-text.ply",
        "A byte in the header that is not UTF-8.",
        header_bytes,
    ));

    // The good file loads, so each case fails for its own reason.
    parse_mesh(&good, "good.ply", None, &ImportOptions::default()).expect("the base file is good");
    for (name, what, bytes) in cases {
        let err = parse_mesh(&bytes, name, None, &ImportOptions::default())
            .err()
            .unwrap_or_else(|| panic!("{name}: parsed without error"));
        assert_eq!(err.kind(), ErrorKind::Invalid, "{name}: {}", err.one_line());
        assert!(
            err.line_column().is_some() || err.to_string().starts_with(&format!("{name}: ")),
            "{name}: neither a place nor the file's name: {}",
            err.one_line()
        );
        let stem = name.replace('.', "-");
        insta::with_settings!({ description => what, omit_expression => true }, {
            insta::assert_snapshot!(stem, render(&err));
        });
    }
}

// ---------------------------------------------------------------------------------
// Random damage.

/// Knuth's MMIX linear congruential generator: a fixed, dependency-free stream.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        self.0 >> 33
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// `base` with one to four random changes.
fn mutate(base: &[u8], rng: &mut Lcg) -> Vec<u8> {
    const INTERESTING: &[u8] = b"0123456789 -+./\n#eEnaf\x00\xff";
    let mut bytes = base.to_vec();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(bytes.len() + 1);
        match rng.below(7) {
            0 if at < bytes.len() => bytes[at] = rng.next() as u8,
            1 if at < bytes.len() => bytes[at] = INTERESTING[rng.below(INTERESTING.len())],
            2 => {
                let end = (at + 1 + rng.below(16)).min(bytes.len());
                bytes.drain(at.min(end)..end);
            }
            3 => {
                let n = 1 + rng.below(8);
                let insert: Vec<u8> = (0..n)
                    .map(|_| INTERESTING[rng.below(INTERESTING.len())])
                    .collect();
                bytes.splice(at..at, insert);
            }
            4 => bytes.truncate(at),
            5 => {
                let huge: &[u8] =
                    [&b"4294967295"[..], b"99999999999999999999", b"-2147483648"][rng.below(3)];
                bytes.splice(at..at, huge.iter().copied());
            }
            _ => {
                let end = (at + rng.below(32)).min(bytes.len());
                let chunk = bytes[at.min(end)..end].to_vec();
                bytes.splice(at..at, chunk);
            }
        }
    }
    bytes
}

/// How [`random_damage_never_panics`] damages a file.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Damage {
    /// The file's bytes.
    Plain,
    /// The bytes, then gzip-compressed.
    Text,
    /// The gzip-compressed bytes.
    Stream,
}

#[test]
fn random_damage_never_panics() {
    let obj = std::fs::read(data("cube.obj")).expect("readable");
    // Texture coordinates too: per corner in OBJ (with normals, and a seam), per
    // vertex in PLY.
    let obj_uv = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvt 1 0\nvt 1 1\n\
                   vt 0 1 0\nvt 0.5\nvn 0 0 1\nvn 0 -1 0\nf 1/1/1 2/2/1 3/3/1 4/4/1\n\
                   f 1/5/2 5/-1/2 2/-4/2\n"
        .to_vec();
    let ply_uv = b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
                   property float z\nproperty float s\nproperty float t\nelement face 2\n\
                   property list uchar int vertex_indices\nend_header\n0 0 0 0 0\n1 0 0 1 0\n\
                   1 1 0 1 1\n0 1 0 0 1\n3 0 1 2\n3 0 2 3\n"
        .to_vec();
    let mut bases: Vec<(&str, Vec<u8>)> = vec![
        ("fuzz.obj", obj),
        ("fuzz.obj", obj_uv),
        ("fuzz.ply", ply_uv),
    ];
    for encoding in [Encoding::Ascii, Encoding::LittleEndian, Encoding::BigEndian] {
        bases.push(("fuzz.ply", write_ply(encoding, TYPES[0], true)));
        bases.push(("fuzz.ply", write_ply(encoding, TYPES[1], false)));
    }
    let tag_of = |name: &str| Some(name.len() as u32);
    let options = ImportOptions::default().with_materials(MaterialTags::ByName(&tag_of));
    let mut rng = Lcg(0x5eed_f00d_3e54);
    // More with `RT_FUZZ_CASES=100000`, for a longer search.
    let cases: usize = std::env::var("RT_FUZZ_CASES")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(700);
    let (mut ok, mut failed) = (0, 0);
    // Each base also compressed: damaged before compression (the stream decoder hands
    // the parsers damaged text) and after (the decoder meets a damaged stream).
    let kinds = [Damage::Plain, Damage::Text, Damage::Stream];
    for ((name, base), kind) in bases.iter().flat_map(|b| kinds.map(|k| (b, k))) {
        let name = match kind {
            Damage::Plain => name.to_string(),
            Damage::Text | Damage::Stream => format!("{name}.gz"),
        };
        let name = name.as_str();
        let packed = gzip(base);
        let valid = if kind == Damage::Plain { base } else { &packed };
        parse_mesh(valid, name, None, &options).expect("every base file is valid");
        for case in 0..cases {
            let bytes = match kind {
                Damage::Plain => mutate(base, &mut rng),
                Damage::Text => gzip(&mutate(base, &mut rng)),
                Damage::Stream => mutate(&packed, &mut rng),
            };
            let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                let result = parse_mesh(&bytes, name, None, &options);
                // Rendering must not panic either, whatever the span.
                result
                    .map(|_| ())
                    .map_err(|e| (render(&e), e.line_column()))
            }));
            match result {
                Ok(Ok(())) => ok += 1,
                Ok(Err((report, _))) => {
                    assert!(!report.is_empty());
                    failed += 1;
                }
                Err(_) => panic!(
                    "{name} case {case} panicked on:\n{}",
                    String::from_utf8_lossy(&bytes)
                ),
            }
        }
    }
    eprintln!("random damage: {ok} files loaded, {failed} rejected, none panicked");
    // Both outcomes occur, so the mutations neither always break nor never matter.
    assert!(
        ok > cases / 7 && failed > cases,
        "{ok} loaded, {failed} rejected"
    );
}
