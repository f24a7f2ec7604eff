//! A fuzzing harness on stable Rust: structured generation and mutation at volume
//! for the readers of outside input (scene files, OBJ and PLY meshes, texture
//! images, the command line). Each case is generated from a seed, run, and checked:
//!
//! - nothing panics (the harness catches it and keeps the input);
//! - an error has a one-line form, and its full report renders, is at most
//!   [`MAX_REPORT`] bytes, and holds no control character but line breaks (a file's
//!   bytes never reach the terminal raw);
//! - a scene that loads renders at 3 x 2 pixels.
//!
//! Coverage-guided tools (cargo-fuzz, AFL) need a nightly compiler or their own
//! build; this harness runs in `cargo test` everywhere, for a bounded number of cases
//! in CI (`tests/tests/fuzz.rs`) and for a given time with `cargo xtask fuzz`. Inputs
//! that fail are written to `target/fuzz-failures/TARGET/`; kept in
//! `tests/fuzz-corpus/TARGET/`, they are replayed by every test run.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The largest error report accepted, in bytes.
pub const MAX_REPORT: usize = 16 << 10;

/// What a campaign exercises.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// `rt_scene::parse`, then a tiny render of what loads.
    Scene,
    /// `rt_scene::parse_mesh` of OBJ text.
    Obj,
    /// `rt_scene::parse_mesh` of PLY data (ASCII and binary, sometimes gzip).
    Ply,
    /// The command line's parser.
    Args,
    /// Texture images (PNG and JPEG, whole, damaged or with lying headers), read
    /// through a scene that names them.
    Image,
}

impl Target {
    /// Every target.
    pub const ALL: [Target; 5] = [
        Target::Scene,
        Target::Obj,
        Target::Ply,
        Target::Args,
        Target::Image,
    ];

    /// Its name, as folders and `cargo xtask fuzz --target` say it.
    pub fn name(self) -> &'static str {
        match self {
            Target::Scene => "scene",
            Target::Obj => "obj",
            Target::Ply => "ply",
            Target::Args => "args",
            Target::Image => "image",
        }
    }

    /// The target of a name.
    pub fn from_name(name: &str) -> Option<Target> {
        Target::ALL.into_iter().find(|t| t.name() == name)
    }
}

/// Marsaglia's xorshift64* (Vigna, "An experimental exploration of Marsaglia's
/// xorshift generators, scrambled", ACM TOMS 42(4), 2016). The state must not be 0.
/// It also says whether the case being generated is a sane one (values in range,
/// so that the readers run to the end) or a hostile one.
pub struct Rng {
    state: u64,
    sane: bool,
}

impl Rng {
    /// A generator from `seed` (any value).
    pub fn new(seed: u64) -> Rng {
        Rng {
            state: seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1,
            sane: false,
        }
    }

    /// A number in `0..n` (0 if `n` is 0).
    pub fn below(&mut self, n: usize) -> usize {
        self.state ^= self.state >> 12;
        self.state ^= self.state << 25;
        self.state ^= self.state >> 27;
        (self.state.wrapping_mul(0x2545_f491_4f6c_dd1d) % n.max(1) as u64) as usize
    }

    /// True with probability `1 / n`.
    pub fn one_in(&mut self, n: usize) -> bool {
        self.below(n) == 0
    }

    /// One of `items`.
    pub fn pick<'a, T: ?Sized>(&mut self, items: &[&'a T]) -> &'a T {
        items[self.below(items.len())]
    }
}

/// Numbers that stress ranges, parsing and arithmetic.
const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "1",
    "-1",
    "0.5",
    "2",
    "3",
    "10",
    "1e30",
    "-1e30",
    "1e31",
    "1e308",
    "-1e308",
    "1e-308",
    "5e-324",
    "nan",
    "inf",
    "-inf",
    "1e400",
    "4294967296",
    "-4294967297",
    "9223372036854775808",
    "65536",
    "65537",
    "100000",
    "200",
    "201",
    "0.001",
    "1.5",
];

/// A number: mostly a plain positive one (so that some scenes are valid), sometimes
/// negative, sometimes one of [`NUMBERS`].
fn number(rng: &mut Rng) -> String {
    if rng.sane {
        return format!("{}", (1 + rng.below(100)) as f64 / 100.0);
    }
    match rng.below(10) {
        0 => rng.pick(NUMBERS).to_owned(),
        1 => format!("{}", -((1 + rng.below(1000)) as f64) / 100.0),
        _ => format!("{}", (1 + rng.below(1000)) as f64 / 100.0),
    }
}

fn vec3(rng: &mut Rng) -> String {
    if rng.sane {
        return format!("[{}, {}, {}]", number(rng), number(rng), number(rng));
    }
    match rng.below(40) {
        0 => "[]".to_owned(),
        1 => format!("[{}, {}]", number(rng), number(rng)),
        2 => format!(
            "[{}, {}, {}, {}]",
            number(rng),
            number(rng),
            number(rng),
            number(rng)
        ),
        3 => "\"#ff8000\"".to_owned(),
        _ => format!("[{}, {}, {}]", number(rng), number(rng), number(rng)),
    }
}

/// A name: mostly one of the solids `s0` to `s7` numbered from `from` (so that
/// references usually meet, without a cycle), or an odd one.
fn name(rng: &mut Rng, from: usize) -> String {
    if rng.sane {
        return format!("s{}", from + rng.below(8 - from.min(7)));
    }
    match rng.below(30) {
        0 => "a\u{1b}[2Jb".to_owned(),
        1 => "n".repeat(1 + rng.below(300)),
        2 => String::new(),
        3 => format!("s{}", rng.below(8)),
        _ => format!("s{}", from + rng.below(8 - from.min(7))),
    }
}

fn quoted(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push_str(&format!("\\u{:04x}", u32::from(c))),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn names(rng: &mut Rng, from: usize) -> String {
    let n = if rng.one_in(8) {
        rng.below(2)
    } else {
        2 + rng.below(3)
    };
    let list: Vec<String> = (0..n).map(|_| quoted(&name(rng, from))).collect();
    format!("[{}]", list.join(", "))
}

/// One node's keys: a shape, a set operation or a reference (to solids numbered from
/// `from`), with odd extras.
fn node(rng: &mut Rng, from: usize) -> String {
    let mut out = match rng.below(14) {
        0 => format!(
            "sphere = {{ center = {}, radius = {} }}\n",
            vec3(rng),
            number(rng)
        ),
        1 if rng.sane => "cuboid = { min = [-1, -1, -6], max = [1, 1, -4] }\n".to_owned(),
        1 => format!("cuboid = {{ min = {}, max = {} }}\n", vec3(rng), vec3(rng)),
        2 => format!(
            "cylinder = {{ radius = {}, height = {} }}\n",
            number(rng),
            number(rng)
        ),
        3 if rng.sane => "torus = { major = 2, minor = 0.5 }\n".to_owned(),
        3 => format!(
            "torus = {{ major = {}, minor = {} }}\n",
            number(rng),
            number(rng)
        ),
        4 => format!(
            "cone = {{ bottom-radius = {}, height = {} }}\n",
            number(rng),
            number(rng)
        ),
        5 => format!(
            "plane = {{ point = {}, normal = {} }}\n",
            vec3(rng),
            vec3(rng)
        ),
        6 => format!("icosahedron = {{ scale = {} }}\n", number(rng)),
        7 => format!("union = {}\n", names(rng, from)),
        8 => format!("difference = {}\n", names(rng, from)),
        9 => format!("intersection = {}\n", names(rng, from)),
        10 => format!("group = {}\n", names(rng, from)),
        11 => format!("complement = {}\n", quoted(&name(rng, from))),
        12 => format!(
            "mesh = {{ points = [{}, {}, {}], faces = [[0, 1, 2]] }}\n",
            vec3(rng),
            vec3(rng),
            vec3(rng)
        ),
        _ => format!("solid = {}\n", quoted(&name(rng, from))),
    };
    if rng.one_in(3) {
        let step = match rng.below(5) {
            0 => format!("{{ translate = {} }}", vec3(rng)),
            1 => format!("{{ scale = {} }}", vec3(rng)),
            2 => format!("{{ rotate-x = {} }}", number(rng)),
            3 => format!(
                "{{ rotate = {{ axis = {}, angle = {} }} }}",
                vec3(rng),
                number(rng)
            ),
            _ => "{}".to_owned(),
        };
        let key = if rng.one_in(3) {
            "animate"
        } else {
            "transform"
        };
        out.push_str(&format!("{key} = [{step}]\n"));
    }
    if rng.one_in(4) {
        out.push_str(&format!(
            "material = {}\n",
            quoted(&format!("m{}", rng.below(3)))
        ));
    }
    out
}

/// A scene file: generated by the format's grammar, then sometimes damaged.
pub fn scene(rng: &mut Rng) -> Vec<u8> {
    let mut src = String::new();
    if rng.one_in(3) {
        let side = |rng: &mut Rng| {
            if rng.sane {
                (1 + rng.below(64)).to_string()
            } else {
                number(rng)
            }
        };
        src.push_str(&format!(
            "[image]\nwidth = {}\nheight = {}\n",
            side(rng),
            side(rng)
        ));
    }
    if rng.one_in(3) && !rng.sane {
        src.push_str(&format!(
            "[render]\nmax-depth = {}\nmin-intensity = {}\nmax-rays = {}\n",
            rng.pick(&["0", "1", "20", "200", "201", "-1"]),
            number(rng),
            rng.pick(&["1", "100", "0", "10000"])
        ));
    }
    if rng.one_in(4) {
        src.push_str(&format!("[camera]\nzoom = {}\n", number(rng)));
    } else if rng.one_in(4) {
        src.push_str(&format!(
            "[camera]\neye = {}\ntarget = {}\n",
            vec3(rng),
            vec3(rng)
        ));
    }
    if rng.one_in(6) && !rng.sane {
        src.push_str(&format!(
            "[limits]\nnesting = {}\nprimitives = {}\n",
            rng.pick(&["1", "2", "64", "1000", "1001", "0"]),
            rng.pick(&["1", "10", "1000000", "0"])
        ));
    }
    let materials = if rng.sane { 3 } else { rng.below(4) };
    for m in 0..materials {
        src.push_str(&format!("[materials.m{m}]\nmatte = {}\n", vec3(rng)));
        if rng.one_in(2) {
            let ior = if rng.sane {
                "1.5".to_owned()
            } else {
                number(rng)
            };
            src.push_str(&format!(
                "gloss = {}\nopacity = {}\nior = {ior}\n",
                vec3(rng),
                number(rng)
            ));
        }
        if rng.one_in(4) {
            src.push_str("texture = { kind = \"chess\", size = 1 }\n");
        }
    }
    for _ in 0..rng.below(4) {
        src.push_str(&format!(
            "[[lights]]\nposition = {}\ncolor = {}\n",
            vec3(rng),
            vec3(rng)
        ));
    }
    // Solids refer to higher-numbered ones; `s7` is always a sphere, so chains end.
    for s in 0..7 {
        if !rng.one_in(4) {
            src.push_str(&format!("[solids.s{s}]\n{}", node(rng, s + 1)));
        }
    }
    src.push_str("[solids.s7]\nsphere = { radius = 1, center = [0, 0, -5] }\n");
    for _ in 0..1 + rng.below(4) {
        src.push_str(&format!("[[objects]]\n{}", node(rng, 0)));
    }
    let mut bytes = src.into_bytes();
    if !rng.sane || rng.one_in(4) {
        for _ in 0..1 + rng.below(3) {
            damage(&mut bytes, rng);
        }
    }
    bytes
}

/// One random change to `bytes`: a byte replaced, a stretch deleted or repeated, a
/// line duplicated, an odd byte inserted.
pub fn damage(bytes: &mut Vec<u8>, rng: &mut Rng) {
    if bytes.is_empty() {
        bytes.push(b'[');
        return;
    }
    let at = rng.below(bytes.len());
    match rng.below(6) {
        0 => {
            let choices = b"[]{}=,.\"'#\n -0123456789abcxyz\x00\x1b\xff";
            bytes[at] = choices[rng.below(choices.len())];
        }
        1 => {
            let end = (at + 1 + rng.below(16)).min(bytes.len());
            bytes.drain(at..end);
        }
        2 => {
            let end = (at + 1 + rng.below(64)).min(bytes.len());
            let piece = bytes[at..end].to_vec();
            for _ in 0..1 + rng.below(4) {
                bytes.splice(at..at, piece.iter().copied());
            }
        }
        3 => {
            let odd: &[u8] = rng.pick(&[
                &b"\xef\xbb\xbf"[..],
                b"\r",
                b"\x00",
                b"\xe9",
                b"\t",
                b"\xc3",
            ]);
            bytes.splice(at..at, odd.iter().copied());
        }
        4 => {
            // A number replaced by an odd one.
            let n = rng.pick(NUMBERS).as_bytes().to_vec();
            let end = (at..bytes.len())
                .find(|&i| !bytes[i].is_ascii_digit())
                .unwrap_or(bytes.len());
            bytes.splice(at..end, n);
        }
        _ => bytes.truncate(at),
    }
}

/// An OBJ file from its statements, some odd, sometimes damaged.
pub fn obj(rng: &mut Rng) -> Vec<u8> {
    let mut src = String::new();
    if rng.one_in(8) {
        src.push('\u{feff}');
    }
    let points = rng.below(8);
    for _ in 0..points {
        src.push_str(&format!(
            "v {} {} {}\n",
            number(rng),
            number(rng),
            number(rng)
        ));
    }
    // Half the files are well formed (faces of points that exist), so that the import
    // runs to the end and builds meshes; the others hold anything.
    if rng.one_in(2) {
        src.push_str("v 0 0 0\nv 1 0 0\nv 0 1 0\n");
        for _ in 0..1 + rng.below(6) {
            let corner = |rng: &mut Rng| 1 + rng.below(points + 3);
            let (a, b, c) = (corner(rng), corner(rng), corner(rng));
            src.push_str(&format!("f {a} {b} {c}\n"));
        }
        if rng.one_in(2) {
            src.push_str(&format!("f {} {} {}\n", points + 1, points + 2, points + 3));
        }
        let mut bytes = src.into_bytes();
        if rng.one_in(8) {
            damage(&mut bytes, rng);
        }
        return bytes;
    }
    for _ in 0..rng.below(12) {
        let line = match rng.below(12) {
            0 => format!("vn {} {} {}\n", number(rng), number(rng), number(rng)),
            1 => format!("vt {} {}\n", number(rng), number(rng)),
            2 => "usemtl m\n".to_owned(),
            3 => "mtllib missing.mtl\n".to_owned(),
            4 => "o thing\ng group\ns 1\n# comment\n".to_owned(),
            5 => format!("{} 1 2 3\n", name(rng, 0)),
            6 => format!("v {} {}\n", number(rng), number(rng)),
            _ => {
                let corners: Vec<String> = (0..rng.below(6))
                    .map(|_| {
                        let i = match rng.below(6) {
                            0 => "0".to_owned(),
                            1 => format!("-{}", 1 + rng.below(9)),
                            2 => rng.pick(NUMBERS).to_owned(),
                            _ => format!("{}", 1 + rng.below(points.max(1) + 1)),
                        };
                        match rng.below(5) {
                            0 => format!("{i}/{i}"),
                            1 => format!("{i}//{i}"),
                            2 => format!("{i}/{i}/{i}"),
                            3 => format!("{i}/"),
                            _ => i,
                        }
                    })
                    .collect();
                format!("f {}\n", corners.join(" "))
            }
        };
        src.push_str(&line);
    }
    let mut bytes = src.into_bytes();
    if rng.one_in(3) {
        damage(&mut bytes, rng);
    }
    bytes
}

/// A PLY file: a header from its grammar, then ASCII numbers or binary bytes.
pub fn ply(rng: &mut Rng) -> Vec<u8> {
    // Half the files are well formed, so that the import runs to the end.
    if rng.one_in(2) {
        let (v, f) = (3 + rng.below(4), 1 + rng.below(3));
        let mut text = format!(
            "ply\nformat ascii 1.0\nelement vertex {v}\nproperty float x\nproperty float y\n\
             property float z\nelement face {f}\nproperty list uchar int vertex_indices\nend_header\n"
        );
        for _ in 0..v {
            text.push_str(&format!(
                "{} {} {}\n",
                number(rng),
                number(rng),
                number(rng)
            ));
        }
        for _ in 0..f {
            text.push_str(&format!(
                "3 {} {} {}\n",
                rng.below(v),
                rng.below(v),
                rng.below(v)
            ));
        }
        let mut bytes = text.into_bytes();
        if rng.one_in(8) {
            damage(&mut bytes, rng);
        }
        if rng.one_in(4) {
            bytes = gzip(&bytes);
        }
        return bytes;
    }
    let binary = rng.one_in(2);
    let format = if binary {
        rng.pick(&["binary_little_endian", "binary_big_endian"])
    } else {
        rng.pick(&["ascii", "ascii", "ascii", "asci", ""])
    };
    let vertices = if rng.one_in(10) {
        rng.pick(&["4000000000", "50000001", "-1", "x"]).to_owned()
    } else {
        rng.below(6).to_string()
    };
    let faces = if rng.one_in(10) {
        rng.pick(&["4000000000", "0"]).to_owned()
    } else {
        rng.below(4).to_string()
    };
    let mut header = format!("ply\nformat {format} 1.0\nelement vertex {vertices}\n");
    for p in ["x", "y", "z"] {
        if !rng.one_in(12) {
            let ty = rng.pick(&["float", "float", "double", "int", "uchar", "bogus"]);
            header.push_str(&format!("property {ty} {p}\n"));
        }
    }
    if rng.one_in(4) {
        header.push_str("property float nx\nproperty float ny\nproperty float nz\n");
    }
    header.push_str(&format!("element face {faces}\n"));
    let list = rng.pick(&["uchar int", "uchar uint", "int int", "float int", "uchar"]);
    header.push_str(&format!("property list {list} vertex_indices\n"));
    if rng.one_in(5) {
        header.push_str("element extra 2\nproperty short s\n");
    }
    if !rng.one_in(15) {
        header.push_str("end_header\n");
    }
    let mut bytes = header.into_bytes();
    if binary {
        let n = rng.below(200);
        for _ in 0..n {
            bytes.push(match rng.below(4) {
                0 => 3,
                1 => 0,
                _ => rng.below(256) as u8,
            });
        }
    } else {
        for _ in 0..rng.below(10) {
            let words: Vec<String> = (0..rng.below(6))
                .map(|_| match rng.below(3) {
                    0 => rng.below(6).to_string(),
                    _ => number(rng),
                })
                .collect();
            bytes.extend_from_slice(words.join(" ").as_bytes());
            bytes.push(b'\n');
        }
    }
    if rng.one_in(4) {
        damage(&mut bytes, rng);
    }
    if rng.one_in(4) {
        bytes = gzip(&bytes);
        if rng.one_in(3) {
            let keep = rng.below(bytes.len());
            bytes.truncate(keep);
        }
    }
    bytes
}

fn gzip(data: &[u8]) -> Vec<u8> {
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    enc.write_all(data).expect("writes to memory");
    enc.finish().expect("writes to memory")
}

/// Command-line words, one a line.
pub fn args(rng: &mut Rng) -> Vec<u8> {
    const WORDS: &[&str] = &[
        "render",
        "check",
        "scene.toml",
        "-o",
        "x.png",
        "x.exr",
        "x.txt",
        "f###.png",
        "--width",
        "--height",
        "--aa",
        "--threads",
        "--frames",
        "0-4:2",
        "5-1",
        "0-4:0",
        "--resume",
        "--tonemap",
        "srgb",
        "normalize",
        "bogus",
        "--exposure",
        "nan",
        "inf",
        "-1",
        "0",
        "1",
        "65537",
        "abc",
        "--adaptive",
        "0.5",
        "--no-adaptive",
        "--png-compression",
        "fast",
        "--compat",
        "original",
        "rt",
        "--",
        "-q",
        "--quiet",
        "-",
        "--help",
        "--version",
        "",
        "\u{1b}[2J",
        "1e400",
    ];
    let mut words: Vec<String> = Vec::new();
    if rng.sane {
        // A command that parses, with options that may or may not.
        if rng.one_in(4) {
            words.extend(["check", "scene.toml"].map(String::from));
        } else {
            words.extend(["render", "scene.toml", "-o", "x.png"].map(String::from));
            for _ in 0..rng.below(4) {
                let (flag, values): (&str, &[&str]) = *rng.pick(&[
                    &("--width", &["1", "64", "65536"][..]),
                    &("--aa", &["1", "4", "32"][..]),
                    &("--threads", &["1", "2"][..]),
                    &("--tonemap", &["srgb", "normalize"][..]),
                    &("--exposure", &["0", "-2", "1.5"][..]),
                    &("--adaptive", &["0.05"][..]),
                    &("--png-compression", &["fast", "high"][..]),
                ]);
                words.push(flag.to_owned());
                words.push(rng.pick(values).to_owned());
            }
        }
    } else {
        for _ in 0..rng.below(9) {
            words.push(rng.pick(WORDS).to_owned());
        }
    }
    words.join("\n").into_bytes()
}

/// An image file: a small PNG or JPEG made by the `image` crate, then perhaps damaged
/// (a byte flipped, cut short) or given a header that claims a huge size.
pub fn image_file(rng: &mut Rng) -> Vec<u8> {
    let (w, h) = (1 + rng.below(8) as u32, 1 + rng.below(8) as u32);
    let img = image::RgbImage::from_fn(w, h, |x, y| image::Rgb([x as u8 * 30, y as u8 * 30, 128]));
    let format = if rng.one_in(3) {
        image::ImageFormat::Jpeg
    } else {
        image::ImageFormat::Png
    };
    let mut bytes = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut bytes), format)
        .expect("encodes to memory");
    if rng.sane && rng.one_in(2) {
        return bytes;
    }
    match rng.below(4) {
        0 if format == image::ImageFormat::Png && bytes.len() > 24 => {
            // The IHDR's width and height (bytes 16-23), now huge or zero (the
            // chunk's CRC no longer matches either).
            let side: u32 = *rng.pick(&[&0u32, &65_536, &100_000, &u32::MAX]);
            bytes[16..20].copy_from_slice(&side.to_be_bytes());
        }
        1 => {
            let keep = rng.below(bytes.len());
            bytes.truncate(keep);
        }
        _ => {
            for _ in 0..1 + rng.below(4) {
                let at = rng.below(bytes.len());
                bytes[at] = rng.below(256) as u8;
            }
        }
    }
    bytes
}

/// A fresh input for `target`: a sane one (values in range, perhaps damaged a
/// little) or a hostile one, as likely.
pub fn generate(target: Target, rng: &mut Rng) -> Vec<u8> {
    rng.sane = rng.one_in(2);
    match target {
        Target::Scene => scene(rng),
        Target::Obj => obj(rng),
        Target::Ply => ply(rng),
        Target::Args => args(rng),
        Target::Image => image_file(rng),
    }
}

/// What a case did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Refused with a clean error.
    Refused,
    /// Accepted (and, for a scene, rendered).
    Accepted,
}

/// Checks an error's report: it renders, is short and holds no raw control text.
fn check_report(report: &str, one_line: &str) {
    assert!(!one_line.is_empty(), "an error without a message");
    assert!(
        report.len() <= MAX_REPORT,
        "a report of {} bytes",
        report.len()
    );
    let raw = report.chars().find(|&c| c.is_control() && c != '\n');
    assert!(
        raw.is_none(),
        "a report with control character {raw:?}:\n{report}"
    );
}

fn scene_report(err: &rt_scene::SceneError) -> String {
    let mut out = String::new();
    miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor())
        .render_report(&mut out, err)
        .expect("an error report renders");
    out
}

/// Runs one case; a broken promise panics.
pub fn run_one(target: Target, input: &[u8]) -> Outcome {
    match target {
        Target::Scene => {
            let text = String::from_utf8_lossy(input);
            match rt_scene::parse(&text, "fuzz/scene.toml") {
                Err(err) => {
                    check_report(&scene_report(&err), &err.one_line());
                    Outcome::Refused
                }
                Ok(loaded) => {
                    let image = rt_optics::ImageSettings::new(3, 2, 1);
                    let film = rt_optics::Renderer::new(&loaded.scene, image).render();
                    assert_eq!((film.width(), film.height()), (3, 2));
                    Outcome::Accepted
                }
            }
        }
        Target::Obj | Target::Ply => {
            let gz = input.starts_with(&[0x1f, 0x8b]);
            let name = match (target, gz) {
                (Target::Obj, false) => "fuzz/mesh.obj",
                (Target::Obj, true) => "fuzz/mesh.obj.gz",
                (_, false) => "fuzz/mesh.ply",
                (_, true) => "fuzz/mesh.ply.gz",
            };
            match rt_scene::parse_mesh(input, name, None, &rt_scene::ImportOptions::default()) {
                Err(err) => {
                    check_report(&scene_report(&err), &err.one_line());
                    Outcome::Refused
                }
                Ok(imported) => {
                    let ray =
                        rt_math::Ray::new(rt_math::DVec3::new(0.1, 0.2, 10.0), -rt_math::DVec3::Z);
                    let _ = imported.mesh.closest_hit(&ray, 0.0, f64::INFINITY);
                    Outcome::Accepted
                }
            }
        }
        Target::Image => {
            // Written to a file of this thread's own, then named by a scene's texture.
            let dir = image_folder();
            std::fs::create_dir_all(&dir).expect("a temporary folder");
            let png = input.starts_with(b"\x89PNG");
            let file = if png { "texture.png" } else { "texture.jpg" };
            std::fs::write(dir.join(file), input).expect("writes the image");
            let src = format!(
                "[materials.m]\ntexture = {{ kind = \"image\", file = \"{file}\" }}\n\
                 [[objects]]\nsphere = {{ radius = 1, center = [0, 0, -3] }}\nmaterial = \"m\"\n\
                 [[lights]]\nposition = [0, 5, 0]\n"
            );
            let name = dir.join("scene.toml").display().to_string();
            match rt_scene::parse(&src, &name) {
                Err(err) => {
                    check_report(&scene_report(&err), &err.one_line());
                    Outcome::Refused
                }
                Ok(loaded) => {
                    let image = rt_optics::ImageSettings::new(3, 2, 1);
                    let film = rt_optics::Renderer::new(&loaded.scene, image).render();
                    assert_eq!((film.width(), film.height()), (3, 2));
                    Outcome::Accepted
                }
            }
        }
        Target::Args => {
            let text = String::from_utf8_lossy(input);
            let words: Vec<&str> = if text.is_empty() {
                Vec::new()
            } else {
                text.split('\n').collect()
            };
            match <rt_cli::Cli as clap::Parser>::try_parse_from(std::iter::once("rt").chain(words))
            {
                Err(err) => {
                    let shown = err.to_string();
                    assert!(shown.len() <= MAX_REPORT);
                    Outcome::Refused
                }
                Ok(_) => Outcome::Accepted,
            }
        }
    }
}

/// The folder the image target writes its files to: this process's and thread's
/// own, removed when a campaign ends.
fn image_folder() -> PathBuf {
    let thread = format!("{:?}", std::thread::current().id());
    let thread: String = thread.chars().filter(char::is_ascii_digit).collect();
    std::env::temp_dir().join(format!("rt-fuzz-image-{}-{thread}", std::process::id()))
}

/// Removes the files the image target wrote on this thread.
pub fn clean_up() {
    let _ = std::fs::remove_dir_all(image_folder());
}

/// The figures of a campaign.
#[derive(Debug, Default)]
pub struct Stats {
    /// Cases run.
    pub cases: usize,
    /// Cases refused cleanly.
    pub refused: usize,
    /// Cases accepted.
    pub accepted: usize,
    /// Inputs that broke a promise, as written to the failures folder.
    pub failures: Vec<PathBuf>,
}

/// The folder failing inputs of `target` are written to.
pub fn failures_folder(target: Target) -> PathBuf {
    crate::repo_root()
        .join("target/fuzz-failures")
        .join(target.name())
}

/// Runs `cases` cases of `target` from `seed` (or until `deadline`), each caught if
/// it panics; failing inputs are written to [`failures_folder`].
pub fn campaign(target: Target, seed: u64, cases: usize, deadline: Option<Instant>) -> Stats {
    let mut rng = Rng::new(seed ^ target as u64);
    let mut stats = Stats::default();
    for case in 0..cases {
        if deadline.is_some_and(|d| Instant::now() >= d) {
            break;
        }
        let input = generate(target, &mut rng);
        stats.cases += 1;
        match std::panic::catch_unwind(|| run_one(target, &input)) {
            Ok(Outcome::Refused) => stats.refused += 1,
            Ok(Outcome::Accepted) => stats.accepted += 1,
            Err(_) => stats
                .failures
                .push(keep_failure(target, seed, case, &input)),
        }
    }
    if target == Target::Image {
        clean_up();
    }
    stats
}

fn keep_failure(target: Target, seed: u64, case: usize, input: &[u8]) -> PathBuf {
    let dir = failures_folder(target);
    let _ = std::fs::create_dir_all(&dir);
    let path = dir.join(format!("seed{seed}-case{case}"));
    let _ = std::fs::write(&path, input);
    path
}

/// The kept inputs of `target` (`tests/fuzz-corpus/TARGET/*`), sorted.
pub fn corpus(target: Target) -> Vec<PathBuf> {
    let dir: &Path = &crate::repo_root()
        .join("tests/fuzz-corpus")
        .join(target.name());
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| {
            d.flatten()
                .map(|e| e.path())
                .filter(|p| p.is_file())
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    files
}
