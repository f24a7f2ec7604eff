//! The rt scene-file format (TOML) and, later, mesh import: the only library crate
//! that reads files.
//!
//! [`load`] reads a scene file and [`parse`] a scene held in memory; both check
//! everything (unknown keys, wrong types, out-of-range values, unknown names, cycles)
//! and turn the file into an [`rt_optics::Scene`] plus its image settings. Every
//! error is a [`SceneError`] that names the file, line and column, carries the
//! offending snippet and says what was expected; it is a [`miette::Diagnostic`], so a
//! front end can print it with the snippet underlined. Nothing here panics on bad
//! input.
//!
//! The format is documented in `docs/scene-format.md`.
//!
//! ```
//! let scene = rt_scene::parse(
//!     r#"
//!     version = 1
//!     [image]
//!     width = 32
//!     height = 24
//!     [materials.red]
//!     matte = [0.8, 0.2, 0.2]
//!     [solids.ball]
//!     sphere = { center = [0, 0, -5], radius = 1 }
//!     material = "red"
//!     [[objects]]
//!     solid = "ball"
//!     [[lights]]
//!     position = [0, 5, 0]
//!     color = [1, 1, 1]
//!     "#,
//!     "ball.toml",
//! )?;
//! assert_eq!((scene.image.width, scene.image.height), (32, 24));
//! let film = scene.renderer(scene.image).render();
//! assert!(film.pixel(16, 12)[0] > 0.0);
//!
//! // Mistakes are located: file, line and column.
//! let err = rt_scene::parse("version = 1\n[camera]\nzoom = -2\n", "bad.toml").unwrap_err();
//! assert!(err.one_line().starts_with("bad.toml:3:8:"), "{}", err.one_line());
//! # Ok::<(), rt_scene::SceneError>(())
//! ```
#![forbid(unsafe_code)]

mod build;
mod compose;
mod error;
mod files;
mod format;
mod graph;
pub use graph::MAX_TREE_DEPTH;
mod import;
mod texels;
mod text;
mod warnings;

pub use compose::{
    Composition, MAX_COMPOSED_BYTES, MAX_INCLUDE_DEPTH, MAX_INCLUDED_FILES, MAX_OVERRIDE_BYTES,
    MAX_OVERRIDES, OVERRIDE_NAME, Options,
};
pub use warnings::{Warning, WarningKind};

pub use error::{ErrorKind, SceneError};
pub use files::{MAX_MTL_BYTES, MAX_PIPED_MESH_BYTES, MAX_SCENE_BYTES};
pub use import::{
    ImportOptions, ImportedMaterial, ImportedMesh, MAX_ELEMENTS, MaterialTags, MeshFormat,
    load_mesh, parse_mesh,
};
pub use texels::{MAX_IMAGE_PIXELS, MAX_IMAGE_SIDE};

use rt_optics::{ImageSettings, Scene, ToneMap};
use std::path::Path;

/// A scene file, checked and built.
#[derive(Debug)]
pub struct LoadedScene {
    /// What to render.
    pub scene: Scene,
    /// Motion blur's time slices (`[animation] shutter`): the scene built at each
    /// instant of the frame's shutter, in time order, for
    /// [`rt_optics::Renderer::with_motion`]; empty without a shutter, or when no
    /// solid has `animate` steps. Each holds its own placement of the objects that
    /// move and its own BVH over all objects, sharing the objects that do not move,
    /// meshes (their triangles and BVHs) and images with `scene`: the memory of a
    /// slice is that of the moving solids above their meshes, and of the top BVH.
    pub motion: Vec<Scene>,
    /// Image size and supersampling from the file's `[image]` table (or defaults).
    pub image: ImageSettings,
    /// Tone mapping from the file's `[image]` table (or the default, `srgb`).
    pub tonemap: ToneMap,
    /// The number of frames of an animated scene (`[animation] frames`), if it gives
    /// one.
    pub frames: Option<u32>,
    /// Whether any solid has `animate` steps (else every frame is frame 0).
    pub animated: bool,
    /// What is valid but likely a mistake (a scene that can only be black).
    pub warnings: Vec<Warning>,
}

impl LoadedScene {
    /// A renderer of the scene at `image`'s settings, with its motion blur (the
    /// time slices in [`LoadedScene::motion`], if any).
    pub fn renderer(&self, image: ImageSettings) -> rt_optics::Renderer<'_> {
        rt_optics::Renderer::new(&self.scene, image).with_motion(&self.motion)
    }
}

/// Reads and builds the scene file at `path` (its first frame).
///
/// Files the scene refers to (meshes, textures) are found relative to the scene
/// file's folder.
pub fn load(path: &Path) -> Result<LoadedScene, SceneError> {
    load_frame(path, 0)
}

/// The most instants a frame's shutter may be sampled at (`[animation]
/// motion-samples`): each is a build of the scene's solids (not of its meshes, which
/// every instant shares).
pub const MAX_MOTION_SAMPLES: u32 = 256;

/// The most frames an animation may have (`[animation] frames` is at most this), and
/// so one more than the highest frame number of a scene that gives no count.
pub const MAX_FRAMES: u32 = 1_000_000;

/// What is wrong with asking for frame `frame` of a scene that has `frames` frames
/// (`None`: a scene that gives no count, which may have [`MAX_FRAMES`]), or `None` if
/// it has that frame. [`load_frame`] refuses such a frame with this message; a front
/// end can check a range of frames with it before rendering any.
pub fn frame_problem(frame: u32, frames: Option<u32>) -> Option<String> {
    match frames {
        Some(count) if frame >= count => Some(format!(
            "frame {frame} is past the scene's last frame ({count} frames: 0 to {})",
            count - 1
        )),
        None if frame >= MAX_FRAMES => Some(format!(
            "frame {frame} is past the last frame an animation may have \
             ({MAX_FRAMES} frames: 0 to {})",
            MAX_FRAMES - 1
        )),
        _ => None,
    }
}

/// Reads and builds frame `frame` of the scene file at `path`: every solid's
/// `animate` steps are applied `frame` times after its `transform`.
pub fn load_frame(path: &Path, frame: u32) -> Result<LoadedScene, SceneError> {
    let source = read_source(path)?;
    parse_frame(&source.text, &source.name, frame)
}

/// The name under which a scene read from standard input is reported; files it
/// refers to are found from the current folder.
pub const STDIN_NAME: &str = "<stdin>";

/// A scene file's text, read but not parsed: what a front end that renders many
/// frames of one file reads once (see [`read_source`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneSource {
    /// The name errors report ([`STDIN_NAME`] for standard input); files the scene
    /// refers to are found relative to its folder.
    pub name: String,
    /// The file's text.
    pub text: String,
}

/// Reads the scene file at `path`, or standard input if `path` is `-`, to the end:
/// at most [`MAX_SCENE_BYTES`] of UTF-8. [`parse_frame`] then builds any frame of it.
pub fn read_source(path: &Path) -> Result<SceneSource, SceneError> {
    let stdin = path.as_os_str() == "-";
    let name = if stdin {
        STDIN_NAME.to_owned()
    } else {
        path.display().to_string()
    };
    let read = if stdin {
        files::read_stream_at_most(std::io::stdin().lock(), MAX_SCENE_BYTES)
    } else {
        files::read_at_most(path, MAX_SCENE_BYTES)
    };
    let bytes = match read {
        Ok(files::Limited::Whole(bytes)) => bytes,
        Ok(files::Limited::TooLong) => return Err(SceneError::too_long(&name, MAX_SCENE_BYTES)),
        Err(e) => return Err(SceneError::io(&name, &e)),
    };
    let text = String::from_utf8(bytes).map_err(|e| SceneError::not_utf8(&name, &e))?;
    Ok(SceneSource { name, text })
}

/// Builds a scene from TOML text; `name` is the file name errors report, and files
/// the scene refers to are found relative to its folder.
pub fn parse(src: &str, name: &str) -> Result<LoadedScene, SceneError> {
    parse_frame(src, name, 0)
}

/// [`parse`] for frame `frame` of an animated scene.
pub fn parse_frame(src: &str, name: &str, frame: u32) -> Result<LoadedScene, SceneError> {
    let source = SceneSource {
        name: name.to_owned(),
        text: src.to_owned(),
    };
    parse_frame_with(source, frame, &Options::default())
}

/// Builds frame `frame` of the scene `source` with `options`: the files it includes
/// are read (relative to the folder of the file that includes them) and the
/// overrides applied. A front end that builds many frames makes one [`Composition`]
/// and asks it for each, so that included files are read once.
pub fn parse_frame_with(
    source: SceneSource,
    frame: u32,
    options: &Options,
) -> Result<LoadedScene, SceneError> {
    Composition::new(source, options)?.frame(frame)
}

impl Composition {
    /// Builds frame `frame` of the composed scene: every solid's `animate` steps are
    /// applied `frame` times after its `transform`. With an `[animation] shutter`
    /// the objects are built again at each instant of the frame's shutter, into
    /// [`LoadedScene::motion`].
    pub fn frame(&self, frame: u32) -> Result<LoadedScene, SceneError> {
        use serde::Deserialize;
        let sources = self.sources();
        let tree = self.tree()?;
        let file = format::SceneFile::deserialize(toml::de::Deserializer::from(tree))
            .map_err(|e| sources.toml_error(&e))?;
        build::check_frame(&file, frame, self.name())?;
        let bases = sources.bases();
        let mut loaded = build::build(
            &file,
            &build::Context {
                frame,
                bases: &bases,
            },
        )
        .map_err(|e| sources.build_error(e))?;
        loaded.animated = file
            .solids
            .values()
            .chain(&file.objects)
            .any(|n| !n.get_ref().animate.is_empty());
        loaded.warnings = warnings::of_scene(&loaded.scene, self.name());
        let shutter = file.animation.as_ref().and_then(|a| a.shutter.as_ref());
        if shutter.is_some() && !loaded.animated {
            loaded.warnings.push(Warning::new(
                WarningKind::NoAnimation,
                format!(
                    "{}: `shutter` has nothing to blur: no solid has `animate` steps",
                    self.name()
                ),
            ));
        }
        Ok(loaded)
    }
}
