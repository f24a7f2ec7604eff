//! Scenes composed of several files (`include`) and overrides (`--set`), the
//! diagnostics that name keys (did-you-mean, file order, names where tables are
//! written), and warnings.

use rt_scene::{
    Composition, ErrorKind, LoadedScene, MAX_INCLUDE_DEPTH, MAX_INCLUDED_FILES, MAX_OVERRIDES,
    Options, SceneError, WarningKind,
};
use std::path::{Path, PathBuf};

/// A lit sphere in front of the default camera, with its material left to others.
const SCENE: &str = "\
version = 1

[[lights]]
position = [10, 10, 10]
color = [1, 1, 1]

[[objects]]
sphere = { center = [0, 0, -10], radius = 1 }
material = \"red\"
";

const RED: &str = "[materials.red]\nmatte = [0.8, 0.1, 0.1]\n";

/// A folder of scene files.
struct Files {
    dir: tempfile::TempDir,
}

impl Files {
    fn new(files: &[(&str, &str)]) -> Self {
        let dir = tempfile::tempdir().expect("temporary folder");
        let this = Self { dir };
        for (name, text) in files {
            this.write(name, text);
        }
        this
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    fn write(&self, name: &str, text: &str) {
        let path = self.path(name);
        std::fs::create_dir_all(path.parent().expect("a folder")).expect("folder made");
        std::fs::write(path, text).expect("file written");
    }

    /// Frame 0 of the scene file `name` with `overrides`.
    fn load(&self, name: &str, overrides: &[&str]) -> Result<LoadedScene, SceneError> {
        let source = rt_scene::read_source(&self.path(name))?;
        let options =
            Options::default().with_overrides(overrides.iter().map(|s| s.to_string()).collect());
        rt_scene::parse_frame_with(source, 0, &options)
    }

    /// The error of [`Files::load`], in one line, with the folder's path left out.
    fn error(&self, name: &str, overrides: &[&str]) -> (SceneError, String) {
        let err = self
            .load(name, overrides)
            .expect_err("the scene must be refused");
        let prefix = format!("{}/", self.dir.path().display());
        let line = err.one_line().replace(&prefix, "");
        (err, line)
    }
}

fn help(err: &SceneError) -> String {
    miette::Diagnostic::help(err).map_or_else(String::new, |h| h.to_string())
}

#[test]
fn included_files_are_found_relative_to_the_file_that_includes_them() {
    let files = Files::new(&[
        (
            "main.toml",
            &format!("include = [\"lib/materials.toml\"]\n{SCENE}"),
        ),
        (
            "lib/materials.toml",
            "version = 1\ninclude = [\"colours/red.toml\", \"mesh.toml\"]\n",
        ),
        ("lib/colours/red.toml", RED),
        // A mesh file named by an included file is found from that file's folder.
        (
            "lib/mesh.toml",
            "[solids.tri]\nmesh = { file = \"tri.obj\" }\nmaterial = \"red\"\n",
        ),
        ("lib/tri.obj", "v 0 0 -5\nv 1 0 -5\nv 0 1 -5\nf 1 2 3\n"),
    ]);
    let loaded = files.load("main.toml", &[]).expect("the scene loads");
    assert_eq!(loaded.scene.lights.len(), 1);
    assert_eq!(loaded.scene.geometry.len(), 1);
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    // The same file included twice (by two files) is merged once.
    files.write(
        "main.toml",
        &format!("include = [\"lib/materials.toml\", \"lib/colours/red.toml\"]\n{SCENE}"),
    );
    assert!(files.load("main.toml", &[]).is_ok());
}

#[test]
fn objects_and_lights_of_included_files_come_first() {
    let files = Files::new(&[
        (
            "main.toml",
            &format!("include = [\"a.toml\"]\n{SCENE}{RED}"),
        ),
        (
            "a.toml",
            "[[objects]]\nsphere = { center = [0, 0, -20], radius = 1 }\n\
             [[lights]]\nposition = [0, 5, 0]\ncolor = [0.5, 0.5, 0.5]\n",
        ),
    ]);
    let loaded = files
        .load("main.toml", &["lights[0].color=[0.25, 0.25, 0.25]"])
        .expect("the scene loads");
    assert_eq!(loaded.scene.geometry.len(), 2);
    let colors: Vec<_> = loaded
        .scene
        .lights
        .iter()
        .map(|l| format!("{l:?}"))
        .collect();
    assert!(colors[0].contains("0.25"), "{colors:?}");
    assert!(colors[1].contains("1.0"), "{colors:?}");
}

#[test]
fn errors_in_an_included_file_name_that_file() {
    let files = Files::new(&[
        (
            "main.toml",
            &format!("include = [\"sub/bad.toml\"]\n{SCENE}"),
        ),
        (
            "sub/bad.toml",
            "[materials.red]\nmatte = [0.8, 0.1, 0.1]\nopacity = 7\n",
        ),
    ]);
    let (err, line) = files.error("main.toml", &[]);
    assert_eq!(err.kind(), ErrorKind::Invalid);
    assert!(line.starts_with("sub/bad.toml:3:11: "), "{line}");
    // A syntax error, too.
    files.write("sub/bad.toml", "[materials.red\n");
    let (_, line) = files.error("main.toml", &[]);
    assert!(line.starts_with("sub/bad.toml:1:"), "{line}");
}

#[test]
fn include_cycles_are_refused_with_both_places() {
    let files = Files::new(&[
        (
            "main.toml",
            &format!("include = [\"a.toml\"]\n{SCENE}{RED}"),
        ),
        ("a.toml", "include = [\"b.toml\"]\n"),
        ("b.toml", "include = [\"a.toml\"]\n"),
    ]);
    let (err, line) = files.error("main.toml", &[]);
    assert!(line.starts_with("b.toml:1:12: include cycle: "), "{line}");
    assert!(
        line.contains("`a.toml` includes `b.toml` includes `a.toml` again"),
        "{line}"
    );
    assert!(help(&err).contains("a.toml"), "{}", help(&err));
    // A file that includes itself.
    files.write("a.toml", "include = [\"a.toml\"]\n");
    let (_, line) = files.error("main.toml", &[]);
    assert!(line.starts_with("a.toml:1:12: include cycle"), "{line}");
    // The scene file itself.
    files.write("a.toml", "include = [\"main.toml\"]\n");
    let (_, line) = files.error("main.toml", &[]);
    assert!(line.contains("`main.toml` includes `a.toml`"), "{line}");
}

#[test]
fn names_defined_in_two_files_are_refused_with_both_places() {
    let files = Files::new(&[
        (
            "main.toml",
            &format!("include = [\"a.toml\", \"b.toml\"]\n{SCENE}"),
        ),
        ("a.toml", RED),
        ("b.toml", "\n[materials.red]\nmatte = [0.1, 0.1, 0.8]\n"),
    ]);
    let (err, line) = files.error("main.toml", &[]);
    assert_eq!(
        line,
        "b.toml:2:12: `materials.red` is defined in both `a.toml` and `b.toml`"
    );
    assert!(
        help(&err).contains("first defined at ") && help(&err).contains("a.toml:1:12"),
        "{}",
        help(&err)
    );
    // A key of a table given by two files.
    files.write("a.toml", &format!("{RED}[camera]\nzoom = 2\n"));
    files.write("b.toml", "[camera]\nzoom = 3\n");
    let (_, line) = files.error("main.toml", &[]);
    assert!(
        line.starts_with("b.toml:2:1: `camera.zoom` is defined in both"),
        "{line}"
    );
    // Keys of one table may come from several files.
    files.write("a.toml", &format!("{RED}[image]\nwidth = 20\n"));
    files.write("b.toml", "[image]\nheight = 10\n");
    let loaded = files.load("main.toml", &[]).expect("the scene loads");
    assert_eq!((loaded.image.width, loaded.image.height), (20, 10));
}

#[test]
fn include_problems_are_located_at_the_include() {
    let files = Files::new(&[("main.toml", &format!("include = [\"gone.toml\"]\n{SCENE}"))]);
    let (err, line) = files.error("main.toml", &[]);
    assert_eq!(err.kind(), ErrorKind::Io);
    assert!(
        line.starts_with("main.toml:1:12: cannot read the included file `"),
        "{line}"
    );
    files.write("main.toml", &format!("include = \"a.toml\"\n{SCENE}"));
    let (_, line) = files.error("main.toml", &[]);
    assert!(
        line.ends_with("main.toml:1:11: `include` takes a list of file names"),
        "{line}"
    );
    files.write("main.toml", &format!("include = [1]\n{SCENE}"));
    let (_, line) = files.error("main.toml", &[]);
    assert!(line.ends_with("main.toml:1:12: `include` takes a list of file names"));
}

#[test]
fn include_depth_files_and_bytes_are_limited() {
    // A chain one level deeper than the limit.
    let files = Files::new(&[(
        "main.toml",
        &format!("include = [\"0.toml\"]\n{SCENE}{RED}"),
    )]);
    for i in 0..=MAX_INCLUDE_DEPTH {
        files.write(
            &format!("{i}.toml"),
            &format!("include = [\"{}.toml\"]\n", i + 1),
        );
    }
    files.write(&format!("{}.toml", MAX_INCLUDE_DEPTH + 1), "");
    let (_, line) = files.error("main.toml", &[]);
    assert!(
        line.contains(&format!(
            "includes nest more than {MAX_INCLUDE_DEPTH} levels deep"
        )),
        "{line}"
    );
    // At the limit, the chain loads.
    files.write(&format!("{}.toml", MAX_INCLUDE_DEPTH - 1), "");
    assert!(files.load("main.toml", &[]).is_ok());

    // One file more than the limit, each included once.
    let names: Vec<String> = (0..=MAX_INCLUDED_FILES)
        .map(|i| format!("\"f{i}.toml\""))
        .collect();
    for i in 0..=MAX_INCLUDED_FILES {
        files.write(&format!("f{i}.toml"), "");
    }
    files.write(
        "many.toml",
        &format!("include = [{}]\n{SCENE}{RED}", names.join(", ")),
    );
    let (_, line) = files.error("many.toml", &[]);
    assert!(
        line.contains(&format!("at most {MAX_INCLUDED_FILES} files")),
        "{line}"
    );

    // Two files of 5 MiB pass the 8 MiB a scene may read.
    let comment = "#".repeat(1023) + "\n";
    let big = comment.repeat(5 << 10);
    files.write("big1.toml", &big);
    files.write("big2.toml", &big);
    files.write(
        "big.toml",
        &format!("include = [\"big1.toml\", \"big2.toml\"]\n{SCENE}{RED}"),
    );
    let (err, line) = files.error("big.toml", &[]);
    assert_eq!(err.kind(), ErrorKind::Invalid);
    assert!(line.starts_with("big.toml:1:25: with `"), "{line}");
    assert!(line.contains("pass 8 MiB together"), "{line}");
}

#[test]
fn overrides_set_scalars_and_vectors_anywhere() {
    let files = Files::new(&[("main.toml", &format!("{SCENE}{RED}"))]);
    let loaded = files
        .load(
            "main.toml",
            &[
                "image.width=32",
                "image.height = 24",
                "camera.eye=[0, 0, 5]",
                "camera.target=[0, 0, -10]",
                "camera.fov=40",
                "lights[0].color=[1,1,1]",
                "objects[0].sphere.radius=2",
                "materials.red.matte=\"#ff0000\"",
            ],
        )
        .expect("the overrides apply");
    assert_eq!((loaded.image.width, loaded.image.height), (32, 24));
    assert!(matches!(loaded.scene.camera, rt_optics::Camera::LookAt(_)));
    // The later of two overrides of one key wins.
    let loaded = files
        .load("main.toml", &["image.width=32", "image.width=16"])
        .expect("the overrides apply");
    assert_eq!(loaded.image.width, 16);
}

#[test]
fn override_errors_are_located_in_the_argument() {
    let files = Files::new(&[("main.toml", &format!("{SCENE}{RED}"))]);
    let cases = [
        // A value of the wrong type.
        (
            "camera.zoom=\"x\"",
            "--set:1:13: wrong type: found string \"x\"",
        ),
        // Not a TOML value.
        ("camera.zoom=x", "--set:1:13: string values must be quoted"),
        // Out of range: the build's check, at the value.
        ("camera.zoom=0", "--set:1:13: zoom must be positive, not 0"),
        // An unknown key.
        ("camera.zom=3", "--set:1:8: unknown key `zom`"),
        // An entry the scene does not have.
        (
            "lights[2].color=[1,1,1]",
            "--set:1:7: `lights` has no entry [2]: it has one entry, [0]",
        ),
        // Through a value that is not a table.
        (
            "lights[0].color.r=1",
            "--set:1:17: `lights[0].color` is an array, not a table",
        ),
        // Not a path.
        ("camera..zoom=3", "--set:1:8: a key is missing"),
        (
            "camera.zoom",
            "--set:1:12: an override needs `=` and a value",
        ),
        ("camera.zoom=", "--set:1:12: a value is missing after `=`"),
    ];
    for (arg, expected) in cases {
        let (err, line) = files.error("main.toml", &[arg]);
        assert_eq!(err.kind(), ErrorKind::Invalid, "{arg}");
        assert!(line.starts_with(expected), "{arg}: {line}");
    }
    let (err, _) = files.error("main.toml", &["camera.zom=3"]);
    assert_eq!(help(&err), "did you mean `zoom`?");
    let (err, _) = files.error("main.toml", &["image.widht=3"]);
    assert_eq!(help(&err), "did you mean `width`?");
}

#[test]
fn overrides_are_limited_in_number_and_length() {
    let files = Files::new(&[("main.toml", &format!("{SCENE}{RED}"))]);
    let many: Vec<String> = (0..=MAX_OVERRIDES)
        .map(|i| format!("image.width={}", i + 1))
        .collect();
    let many: Vec<&str> = many.iter().map(String::as_str).collect();
    let (err, line) = files.error("main.toml", &many);
    assert_eq!(err.kind(), ErrorKind::Invalid);
    assert!(line.contains("more than the 256"), "{line}");
    let long = format!("image.width={}1", " ".repeat(5000));
    let (_, line) = files.error("main.toml", &[&long]);
    assert!(line.contains("longer than the 4096 bytes"), "{line}");
}

#[test]
fn unknown_keys_get_did_you_mean_including_other_renderers_names() {
    let cases = [
        ("[camera]\nlocation = [0, 0, 5]\n", "eye"),
        ("[camera]\nlook_at = [0, 0, 0]\n", "target"),
        ("[camera]\nlook-at = [0, 0, 0]\n", "target"),
        ("[camera]\nangle = 30\n", "fov"),
        (
            "[[lights]]\nposition = [0, 0, 0]\ncolour = [1, 1, 1]\n",
            "color",
        ),
        ("[materials.m]\nmatt = [1, 1, 1]\n", "matte"),
        ("[image]\ntonemap = \"srbg\"\n", "srgb"),
    ];
    for (text, near) in cases {
        let err = rt_scene::parse(text, "s.toml").expect_err(text);
        let help = help(&err);
        assert!(
            help.starts_with(&format!("did you mean `{near}`?")),
            "{text}: {help}"
        );
    }
}

#[test]
fn of_two_unknown_keys_the_first_in_the_file_is_reported() {
    let err = rt_scene::parse("[camera]\nzzz = 1\naaa = 2\n", "s.toml").unwrap_err();
    assert!(err.one_line().starts_with("s.toml:2:1: unknown key `zzz`"));
    let err = rt_scene::parse("zzz = 1\naaa = 2\n", "s.toml").unwrap_err();
    assert!(err.one_line().starts_with("s.toml:1:1: unknown key `zzz`"));
}

#[test]
fn tables_where_names_belong_get_a_hint() {
    let cases = [
        (
            "[[objects]]\nsphere = { radius = 1 }\nmaterial = { matte = [1, 0, 0] }\n",
            "`material` takes the name of a material",
        ),
        (
            "[[objects]]\ndifference = [{ cube = { scale = 1 } }]\n",
            "`difference` takes names of solids",
        ),
        (
            "[[objects]]\nunion = [\n  \"a\",\n  { sphere = { radius = 1 } },\n]\n",
            "`union` takes names of solids",
        ),
    ];
    for (text, hint) in cases {
        let err = rt_scene::parse(text, "s.toml").expect_err(text);
        assert!(err.one_line().contains("wrong type: found a table"));
        assert!(help(&err).starts_with(hint), "{text}: {}", help(&err));
    }
}

#[test]
fn scenes_that_can_only_be_black_are_warned_of() {
    let kinds = |text: &str| -> Vec<WarningKind> {
        rt_scene::parse(text, "s.toml")
            .expect("a valid scene")
            .warnings
            .iter()
            .map(|w| w.kind)
            .collect()
    };
    let ball = "[[objects]]\nsphere = { center = [0, 0, -10], radius = 1 }\n";
    let light = "[[lights]]\nposition = [0, 5, 0]\ncolor = [1, 1, 1]\n";
    assert_eq!(kinds(&format!("{ball}{light}")), []);
    assert_eq!(kinds(ball), [WarningKind::NoLights]);
    // A background is something to see.
    assert_eq!(
        kinds(&format!("{ball}[render]\nbackground = [0.1, 0.1, 0.1]\n")),
        []
    );
    assert_eq!(kinds(light), [WarningKind::NothingInFront]);
    // Behind the zoom camera, which looks down -z.
    let behind = "[[objects]]\nsphere = { center = [0, 0, 10], radius = 1 }\n";
    assert_eq!(
        kinds(&format!("{behind}{light}")),
        [WarningKind::NothingInFront]
    );
    // In front of a look-at camera that turns round.
    let turned = "[camera]\neye = [0, 0, 0]\ntarget = [0, 0, 1]\n";
    assert_eq!(kinds(&format!("{turned}{behind}{light}")), []);
    // A plane is unbounded, so may always be seen.
    let plane = "[[objects]]\nplane = { normal = [0, 1, 0] }\n";
    assert_eq!(kinds(&format!("{plane}{light}")), []);
    let warning = &rt_scene::parse(ball, "s.toml").unwrap().warnings[0];
    assert!(
        warning
            .to_string()
            .starts_with("s.toml: the scene has no lights"),
        "{warning}"
    );
}

#[test]
fn a_composition_builds_many_frames_from_one_read() {
    let files = Files::new(&[
        (
            "main.toml",
            &format!("include = [\"a.toml\"]\n{SCENE}[animation]\nframes = 3\n"),
        ),
        ("a.toml", RED),
    ]);
    let source = rt_scene::read_source(&files.path("main.toml")).unwrap();
    let composition = Composition::new(source, &Options::default()).unwrap();
    std::fs::remove_file(files.path("a.toml")).unwrap();
    for frame in 0..3 {
        let loaded = composition
            .frame(frame)
            .expect("built without reading again");
        assert!(!loaded.animated);
    }
    assert_eq!(
        composition.frame(3).unwrap_err().kind(),
        ErrorKind::NoSuchFrame
    );
    assert_eq!(composition.texts().count(), 2);
    assert!(Path::new(composition.name()).ends_with("main.toml"));
}

#[test]
fn hostile_includes_are_refused_at_the_include() {
    let files = Files::new(&[("main.toml", &format!("include = [\"sub\"]\n{SCENE}{RED}"))]);
    std::fs::create_dir(files.path("sub")).unwrap();
    // A folder cannot be read as a file.
    let (err, line) = files.error("main.toml", &[]);
    assert_eq!(err.kind(), ErrorKind::Io, "{line}");
    assert!(
        line.starts_with("main.toml:1:12: cannot read the included file"),
        "{line}"
    );
    // An endless device is read only up to the bytes the scene has left.
    if Path::new("/dev/zero").exists() {
        files.write(
            "main.toml",
            &format!("include = [\"/dev/zero\"]\n{SCENE}{RED}"),
        );
        let (_, line) = files.error("main.toml", &[]);
        assert!(line.contains("pass 8 MiB together"), "{line}");
    }
    // A file that is not UTF-8 is shown at its bad byte, in that file.
    std::fs::write(files.path("latin1.toml"), b"# caf\xe9\n").unwrap();
    files.write(
        "main.toml",
        &format!("include = [\"latin1.toml\"]\n{SCENE}{RED}"),
    );
    let (err, line) = files.error("main.toml", &[]);
    assert_eq!(err.file(), files.path("latin1.toml").display().to_string());
    assert!(
        line.ends_with("latin1.toml:1:6: the file is not UTF-8 text"),
        "{line}"
    );
}

#[test]
fn an_override_error_is_shown_in_its_argument() {
    let files = Files::new(&[("main.toml", &format!("{SCENE}{RED}"))]);
    let (err, _) = files.error("main.toml", &["camera.zoom = \"far\""]);
    assert_eq!(err.file(), rt_scene::OVERRIDE_NAME);
    assert_eq!(err.line_column(), Some((1, 15)));
    // `include` is the files' own.
    let (_, line) = files.error("main.toml", &["include=[\"x.toml\"]"]);
    assert!(
        line.starts_with("--set:1:1: `include` cannot be overridden"),
        "{line}"
    );
}
