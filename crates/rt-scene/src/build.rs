//! From the parsed file to an [`rt_optics::Scene`]: checks ranges, resolves names,
//! detects cycles, and places solids by their transforms.

use crate::format::MAX_MAGNITUDE;
use crate::format::{
    AnimationDef, CameraDef, Colour, CompatDef, CuboidDef, ImageDef, Ior, LightDef, LightKind,
    MaterialDef, MeshDef, NodeDef, PolyhedronDef, RenderDef, SceneFile, ShadowDef, StepDef,
    TextureDef, TextureKind, ToneMapDef, Vec3,
};
use crate::texels::{Encoding, ImageError, Images};
use crate::text::{NAME_CHARS, shown};
use crate::{ImportOptions, LoadedScene, MaterialTags, SceneError, load_mesh};
use rt_geom::mesh::polyhedra;
use rt_geom::{
    Aggregate, Cone, Cuboid, Cylinder, Mesh, MeshBuilder, MeshError, Plane, Ring, SetOp, Shape,
    Solid, Sphere, Spheroid, SurfaceTag, Torus, Transform,
};
use rt_math::{DVec2, DVec3};
use rt_optics::texture::{Checker3d, ChessBoard, ImageTexture, Texels, Texture, UvMapping};
use rt_optics::{
    Camera, Compat, ImageSettings, Light, LookAt, Material, Rgb, Scene, ShadowRule, ThinLens,
    ToneMap, TraceOptions, named_ior,
};
use serde_spanned::Spanned;
use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A problem found while building, before it is tied to its file.
#[derive(Debug)]
pub(crate) struct BuildError {
    span: Range<usize>,
    message: String,
    label: String,
    help: Option<String>,
    /// The error in a file this one refers to, reported as it is (its kind decides
    /// the exit code: a missing mesh file is an IO error).
    inner: Option<Box<SceneError>>,
    /// A file named here could not be read (an IO error, not an invalid scene).
    io: bool,
}

impl BuildError {
    pub(crate) fn new(
        span: Range<usize>,
        message: impl Into<String>,
        label: impl Into<String>,
    ) -> Self {
        Self {
            span,
            message: message.into(),
            label: label.into(),
            help: None,
            inner: None,
            io: false,
        }
    }

    /// An error in another file (a mesh) that this file's text at `span` refers to.
    fn nested(span: Range<usize>, inner: SceneError) -> Self {
        Self {
            span,
            message: format!("cannot use this mesh: {}", inner.one_line()),
            label: "the mesh named here".into(),
            help: None,
            inner: Some(Box::new(inner)),
            io: false,
        }
    }

    /// Where the problem is, in the composition's address space.
    pub(crate) fn span(&self) -> Range<usize> {
        self.span.clone()
    }

    /// The same problem with its span moved `by` bytes back: from the composition's
    /// address space into the text it lies in.
    pub(crate) fn shifted_back(mut self, by: usize) -> Self {
        self.span = self.span.start.saturating_sub(by)..self.span.end.saturating_sub(by);
        self
    }

    pub(crate) fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    pub(crate) fn into_error(self, file: &str, src: &str) -> SceneError {
        match self.inner {
            Some(inner) => SceneError::referring(file, src, self.span, *inner),
            None => {
                let err =
                    SceneError::invalid(file, src, self.span, self.message, self.label, self.help);
                if self.io {
                    err.with_kind(crate::ErrorKind::Io)
                } else {
                    err
                }
            }
        }
    }
}

type Result<T> = std::result::Result<T, BuildError>;

mod sky;

/// The file format version this build reads.
const VERSION: i64 = 1;
/// Largest image side accepted.
const MAX_SIDE: i64 = 65_536;
/// Largest supersampling factor accepted (32 x 32 = 1024 samples a pixel).
const MAX_AA: i64 = 32;
/// Refractive indices accepted, as in the original program.
const IOR_RANGE: (f64, f64) = (1.0, 9.0);

/// What a build needs besides the file: which frame, and where relative paths start.
pub(crate) struct Context<'p> {
    /// The frame of an animated scene (0 for a still).
    pub frame: u32,
    /// The folders of the scene's texts: relative paths start at the folder of the
    /// file that names them.
    pub bases: &'p crate::compose::Bases,
}

/// The largest zoom of the original's camera: beyond it the pixels' directions
/// differ by less than `f64` resolves.
const MAX_ZOOM: f64 = 1e6;

/// The brightest component of a light's colour.
const MAX_LIGHT: f64 = 1e6;

/// The most rays a camera sample may be allowed (`[render] max-rays`).
const MAX_RAYS_PER_SAMPLE: i64 = 1_000_000_000;

/// Deepest recursion accepted; each level is a stack frame of the tracer.
const MAX_DEPTH: i64 = 200;

/// [`crate::MAX_FRAMES`] as the integers of the file are read.
const MAX_FRAMES: i64 = crate::MAX_FRAMES as i64;

/// Checks that the scene `file` has frame `frame`: below its `[animation] frames` if
/// it gives a valid count, else below [`crate::MAX_FRAMES`]. Done before anything is built,
/// because frame `f` applies every `animate` step `f` times: asked for frame 4e9, the
/// build would take hours before any later check could object. (An invalid count is
/// the build's to report, at its place.)
pub(crate) fn check_frame(
    file: &SceneFile,
    frame: u32,
    name: &str,
) -> std::result::Result<(), SceneError> {
    let count = file
        .animation
        .as_ref()
        .and_then(|a| a.frames.as_ref())
        .map(|f| *f.get_ref())
        .filter(|&n| (1..=MAX_FRAMES).contains(&n))
        .and_then(|n| u32::try_from(n).ok());
    match crate::frame_problem(frame, count) {
        None => Ok(()),
        Some(message) => Err(SceneError::no_such_frame(name, &message)),
    }
}

/// The most shadow rays the lights may send from one lit point (a sphere light sends
/// one per sample, the others one).
pub(crate) const MAX_SHADOW_RAYS: usize = 65_536;

/// The most transform steps a frame's build may apply: frame `f` applies every
/// `animate` step `f` times.
pub(crate) const MAX_ANIMATION_STEPS: u64 = 100_000_000;

/// Refuses lights that would send more than [`MAX_SHADOW_RAYS`] shadow rays from
/// every lit point, at the light that passes the limit.
fn check_shadow_rays(file: &SceneFile, lights: &[Light]) -> Result<()> {
    let mut total = 0usize;
    for (light, def) in lights.iter().zip(&file.lights) {
        total += match light {
            Light::Sphere { samples, .. } => (*samples).max(1) as usize,
            Light::Area {
                samples_u,
                samples_v,
                ..
            } => (*samples_u).max(1) as usize * (*samples_v).max(1) as usize,
            _ => 1,
        };
        if total > MAX_SHADOW_RAYS {
            return Err(BuildError::new(
                def.span(),
                format!(
                    "the lights up to this one send {total} shadow rays from every lit point, more than the limit of {MAX_SHADOW_RAYS}"
                ),
                "one light too many",
            )
            .with_help("use fewer lights, or fewer `samples` on sphere lights"));
        }
    }
    Ok(())
}

/// Refuses a frame whose build would apply more than [`MAX_ANIMATION_STEPS`] steps:
/// frame `frame` applies each solid's `animate` steps `frame` times, and with motion
/// blur each of its `slices` time slices up to `frame + 1` times more.
fn check_animation_work(file: &SceneFile, frame: u32, slices: u32) -> Result<()> {
    let nodes = file.solids.values().chain(&file.objects);
    let steps: u64 = nodes
        .clone()
        .map(|n| n.get_ref().animate.len() as u64)
        .sum();
    let work = steps.saturating_mul(u64::from(frame));
    let motion = steps
        .saturating_mul(u64::from(frame) + 1)
        .saturating_mul(u64::from(slices));
    if work <= MAX_ANIMATION_STEPS && motion <= MAX_ANIMATION_STEPS {
        return Ok(());
    }
    if work <= MAX_ANIMATION_STEPS {
        return Err(BuildError::new(
            motion_span(file),
            format!(
                "motion blur builds frame {frame} at {slices} instants, applying the scene's {steps} animate steps up to {} times each: {} steps, more than the limit of {}",
                u64::from(frame) + 1,
                crate::text::grouped(motion),
                crate::text::grouped(MAX_ANIMATION_STEPS)
            ),
            "motion blur asked for here",
        )
        .with_help("use fewer `motion-samples`, or steps that reach the pose of a late frame directly"));
    }
    let first = nodes
        .flat_map(|n| n.get_ref().animate.first())
        .next()
        .map_or(0..0, Spanned::span);
    Err(BuildError::new(
        first,
        format!(
            "frame {frame} applies the scene's {steps} animate steps {frame} times each: {} steps, more than the limit of {}",
            crate::text::grouped(work),
            crate::text::grouped(MAX_ANIMATION_STEPS)
        ),
        "the first animate step",
    )
    .with_help("an animation this long needs fewer animated solids, or steps that reach the pose of a late frame directly"))
}

/// Builds the scene described by `file`.
pub(crate) fn build(file: &SceneFile, context: &Context<'_>) -> Result<LoadedScene> {
    if let Some(version) = &file.version {
        if *version.get_ref() != VERSION {
            return Err(BuildError::new(
                version.span(),
                format!("unsupported scene format version {}", version.get_ref()),
                format!("expected {VERSION}"),
            ));
        }
    }
    let (image, tonemap) = image_settings(file.image.as_ref().unwrap_or(&ImageDef::default()))?;
    let camera = match &file.camera {
        Some(def) => camera(def)?,
        None => Camera::Zoom { zoom: 1.0 },
    };
    let (options, background) =
        render_options(file.render.as_ref().unwrap_or(&RenderDef::default()))?;

    let frames = match file.animation.as_ref().and_then(|a| a.frames.as_ref()) {
        Some(f) => Some(int_in(Some(f), 1, 1, MAX_FRAMES, "frame count")?),
        None => None,
    };
    let shutter = shutter(file.animation.as_ref())?;
    let limits = crate::graph::Limits::of(file.limits.as_ref())?;
    let primitives = crate::graph::check(file, limits)?;
    let mut builder = Builder::new(file, context, limits)?;
    // A still scene looks the same at every instant: no time slices.
    let animated = file
        .solids
        .values()
        .chain(&file.objects)
        .any(|n| !n.get_ref().animate.is_empty());
    let shutter = shutter.filter(|_| animated);
    let slice_count = shutter.map_or(0, |s| s.slices());
    check_animation_work(file, context.frame, slice_count)?;
    let lights = file.lights.iter().map(light).collect::<Result<Vec<_>>>()?;
    check_shadow_rays(file, &lights)?;
    let mut sky_lights = Vec::new();
    let environment = match &file.sky {
        Some(def) => {
            let (sky, lights) = sky::sky(def, file.render.as_ref(), &lights, context.bases)?;
            sky_lights = lights;
            Some(sky)
        }
        None => None,
    };
    // Every named solid is checked, whether or not an object uses it, so a mistake
    // never waits for the day the solid is first referenced.
    for (name, def) in &file.solids {
        builder.stack.push(name.get_ref().as_str());
        builder.node(def, None)?;
        builder.stack.pop();
    }
    let mut solids = Vec::with_capacity(file.objects.len());
    for object in &file.objects {
        let (solid, _centre) = builder.node(object, None)?;
        solids.push(solid);
    }
    // Motion blur: the objects that move built again at each instant of the shutter
    // (named solids built anew, mesh files and inline meshes shared with the
    // frame's); the others are the frame's own, shared.
    let mut slices = Vec::new();
    let instants = shutter.map_or_else(Vec::new, Shutter::instants);
    let moving: Vec<bool> = if instants.is_empty() {
        Vec::new()
    } else {
        let mut memo = HashMap::new();
        file.objects
            .iter()
            .map(|object| builder.moves(object.get_ref(), &mut memo))
            .collect()
    };
    check_motion_primitives(file, &primitives, &moving, slice_count, limits)?;
    for part in instants {
        builder.at(context.frame, part);
        let mut slice = Vec::with_capacity(file.objects.len());
        for ((object, still), moves) in file.objects.iter().zip(&solids).zip(&moving) {
            slice.push(if *moves {
                builder.node(object, None)?.0
            } else {
                still.clone()
            });
        }
        slices.push(slice);
    }
    let lights = rt_optics::Lights::from(lights).with_sky(sky_lights);
    let assemble = |solids: Vec<Solid>, materials: Vec<Material>| {
        let mut scene = Scene {
            geometry: Aggregate::new(solids),
            materials,
            lights: lights.clone(),
            background,
            environment: environment.clone(),
            camera,
            options,
        };
        scene.prepare_shadows();
        scene
    };
    let motion = slices
        .into_iter()
        .map(|solids| assemble(solids, builder.materials.clone()))
        .collect();
    let scene = assemble(solids, builder.materials);
    Ok(LoadedScene {
        scene,
        motion,
        image,
        tonemap,
        frames,
        animated: false,
        warnings: Vec::new(),
    })
}

/// Where a scene asks for motion blur: its `motion-samples`, else its `shutter`.
fn motion_span(file: &SceneFile) -> Range<usize> {
    let animation = file.animation.as_ref();
    animation
        .and_then(|a| a.motion_samples.as_ref().map(Spanned::span))
        .or_else(|| animation?.shutter.as_ref().map(Spanned::span))
        .unwrap_or(0..0)
}

/// Refuses motion blur whose `slices` builds of the objects that move would hold,
/// with the frame's, more than `[limits] primitives` primitives: `primitives` are
/// the objects' expanded counts, and `moving` says which of them move (each slice
/// builds those again and shares the others).
fn check_motion_primitives(
    file: &SceneFile,
    primitives: &[u64],
    moving: &[bool],
    slices: u32,
    limits: crate::graph::Limits,
) -> Result<()> {
    let frame: u64 = primitives.iter().sum();
    let moved: u64 = primitives
        .iter()
        .zip(moving)
        .filter(|(_, moves)| **moves)
        .map(|(n, _)| *n)
        .sum();
    let total = frame.saturating_add(moved.saturating_mul(u64::from(slices)));
    if slices == 0 || total <= limits.primitives {
        return Ok(());
    }
    Err(BuildError::new(
        motion_span(file),
        format!(
            "motion blur builds the {} primitives that move again at {slices} instants: {} in all with the frame's, more than the limit of {}",
            crate::text::grouped(moved),
            crate::text::grouped(total),
            crate::text::grouped(limits.primitives)
        ),
        "motion blur asked for here",
    )
    .with_help("use fewer `motion-samples`, or raise `[limits] primitives` (each instant holds its own copy of the solids that move; meshes are shared)"))
}

/// The most instants a frame's shutter may be sampled at (`[animation]
/// motion-samples`): each is a whole build of the scene's geometry.
pub(crate) const MAX_MOTION_SAMPLES: i64 = crate::MAX_MOTION_SAMPLES as i64;

/// The number of instants when only a `shutter` is given.
const DEFAULT_MOTION_SAMPLES: i64 = 16;

/// Motion blur's shutter: open from `open` to `close` (fractions of a frame
/// interval, `0 <= open <= close <= 1`), sampled at `samples` instants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Shutter {
    open: f64,
    close: f64,
    samples: u32,
}

impl Shutter {
    /// The number of time slices built: one for a shutter of zero length (every
    /// instant is the same), else `samples`.
    fn slices(self) -> u32 {
        if self.open == self.close {
            1
        } else {
            self.samples
        }
    }

    /// The instants, as fractions of the frame: `open + (close - open) i / (S - 1)`
    /// for `i` in `0..S`, the ends included (so the smear spans exactly the motion
    /// during the shutter); `open` alone for one. Each is written as the blend
    /// `open (1 - u) + close u`, exact at both ends.
    fn instants(self) -> Vec<f64> {
        let (open, close, slices) = (self.open, self.close, self.slices());
        (0..slices)
            .map(|i| {
                if slices == 1 {
                    open
                } else {
                    let u = f64::from(i) / f64::from(slices - 1);
                    open * (1.0 - u) + close * u
                }
            })
            .collect()
    }
}

/// The shutter of `[animation]`, if it gives one: `shutter = [open, close]`, both in
/// 0 to 1 and `open <= close`, and `motion-samples` in 1 to [`MAX_MOTION_SAMPLES`]
/// (only beside a `shutter`).
fn shutter(def: Option<&AnimationDef>) -> Result<Option<Shutter>> {
    let Some(def) = def else { return Ok(None) };
    let Some(pair) = &def.shutter else {
        if let Some(samples) = &def.motion_samples {
            return Err(BuildError::new(
                samples.span(),
                "`motion-samples` needs a `shutter`",
                "no `shutter` in [animation]",
            )
            .with_help("motion blur is on when the shutter is given: shutter = [0, 0.5] keeps it open for the first half of each frame"));
        }
        return Ok(None);
    };
    let [open, close] = pair.get_ref().as_slice() else {
        return Err(BuildError::new(
            pair.span(),
            format!(
                "a shutter is two numbers [open, close], not {}",
                pair.get_ref().len()
            ),
            "expected [open, close]",
        )
        .with_help("fractions of the time from one frame to the next: shutter = [0, 0.5] is open for the first half"));
    };
    let help = "the shutter opens and closes within the frame: 0 is the frame's own instant, 1 the next frame's";
    let open_at = closed_range(open, 0.0, 1.0, "shutter open").map_err(|e| e.with_help(help))?;
    let close_at = closed_range(close, 0.0, 1.0, "shutter close").map_err(|e| e.with_help(help))?;
    if close_at < open_at {
        return Err(BuildError::new(
            close.span(),
            format!("the shutter closes at {close_at}, before it opens at {open_at}"),
            format!("expected a number >= {open_at}"),
        )
        .with_help("write [open, close] with open first"));
    }
    let samples = int_in(
        def.motion_samples.as_ref(),
        DEFAULT_MOTION_SAMPLES,
        1,
        MAX_MOTION_SAMPLES,
        "motion-samples",
    )
    .map_err(|e| {
        e.with_help("the number of instants of the shutter the frame is built at, each holding the scene's solids (meshes are shared); the pixel's aa x aa samples spread over them, so about aa x aa is enough")
    })?;
    Ok(Some(Shutter {
        open: open_at,
        close: close_at,
        samples,
    }))
}

fn image_settings(def: &ImageDef) -> Result<(ImageSettings, ToneMap)> {
    let width = int_in(def.width.as_ref(), 640, 1, MAX_SIDE, "image width")?;
    let height = int_in(def.height.as_ref(), 480, 1, MAX_SIDE, "image height")?;
    let aa = int_in(def.aa.as_ref(), 1, 1, MAX_AA, "supersampling factor `aa`")?;
    let exposure = match &def.exposure {
        Some(e) => finite(e, "exposure")?,
        None => 0.0,
    };
    let compat = match def.compat {
        Some(CompatDef::Original) => Compat::Original,
        Some(CompatDef::Rt) | None => Compat::Rt,
    };
    // The original's image formation brings its own `normalize` (and it has no
    // other tone map, so that is the default there).
    let default_tonemap = match compat {
        Compat::Original => ToneMapDef::Normalize,
        Compat::Rt => ToneMapDef::Srgb,
    };
    let tonemap = match (def.tonemap.unwrap_or(default_tonemap), compat) {
        (ToneMapDef::Normalize, Compat::Original) => ToneMap::OriginalNormalize,
        (ToneMapDef::Normalize, Compat::Rt) => ToneMap::Normalize,
        (ToneMapDef::Srgb, _) => ToneMap::Srgb { exposure },
        (ToneMapDef::Filmic, _) => ToneMap::Filmic { exposure },
    };
    let adaptive = match &def.adaptive {
        Some(c) => Some(closed_range(
            c,
            0.0,
            1.0,
            "adaptive supersampling contrast",
        )?),
        None => None,
    };
    let image = ImageSettings {
        adaptive,
        compat,
        ..ImageSettings::new(width, height, aa)
    };
    Ok((image, tonemap))
}

fn camera(def: &Spanned<CameraDef>) -> Result<Camera> {
    let c = def.get_ref();
    let look_at_keys = c.eye.is_some()
        || c.target.is_some()
        || c.up.is_some()
        || c.fov.is_some()
        || c.aperture.is_some()
        || c.focus_distance.is_some();
    match (&c.zoom, look_at_keys) {
        (Some(zoom), false) => {
            let zoom = positive(zoom, "zoom")?;
            if zoom > MAX_ZOOM {
                return Err(BuildError::new(
                    c.zoom.as_ref().map_or(0..0, Spanned::span),
                    format!("zoom {zoom} is too large: every pixel would see the same direction"),
                    "expected a zoom of at most 1e6",
                ));
            }
            Ok(Camera::Zoom { zoom })
        }
        (None, true) => {
            let missing = |key: &str| {
                BuildError::new(
                    def.span(),
                    format!("a look-at camera needs `{key}`"),
                    format!("`{key}` missing here"),
                )
                .with_help("give `eye` and `target` (and optionally `up`, `fov`)")
            };
            let eye = vec3(c.eye.as_ref().ok_or_else(|| missing("eye"))?);
            let target = vec3(c.target.as_ref().ok_or_else(|| missing("target"))?);
            let up = c.up.as_ref().map_or(DVec3::Y, vec3);
            let fov = match &c.fov {
                Some(f) => open_range(f, 0.0, 180.0, "field of view `fov` (degrees)")?,
                None => 40.0,
            };
            let forward = target - eye;
            if !forward.length_squared().is_finite() {
                return Err(BuildError::new(
                    span_of(c.target.as_ref(), def),
                    "the camera's `target` is too far from its `eye`",
                    "their distance overflows",
                ));
            }
            if forward.length_squared() == 0.0 {
                return Err(BuildError::new(
                    span_of(c.target.as_ref(), def),
                    "the camera's `target` is its `eye`",
                    "expected a point other than `eye`",
                ));
            }
            if forward.cross(up).length_squared() <= 1e-12 * forward.length_squared() * up.length_squared() {
                return Err(BuildError::new(
                    span_of(c.up.as_ref(), def),
                    "the camera's `up` is parallel to its view direction",
                    "expected a direction not along `target - eye`",
                ));
            }
            let view = LookAt {
                eye,
                target,
                up,
                vfov_degrees: fov,
            };
            let aperture = match &c.aperture {
                Some(a) => non_negative(a, "aperture")?,
                None => 0.0,
            };
            let focus_distance = match &c.focus_distance {
                Some(f) => positive(f, "focus-distance")?,
                None => forward.length(),
            };
            if c.aperture.is_none() && c.focus_distance.is_none() {
                Ok(Camera::LookAt(view))
            } else {
                Ok(Camera::ThinLens(ThinLens {
                    view,
                    aperture_radius: aperture,
                    focus_distance,
                }))
            }
        }
        (Some(zoom), true) => Err(BuildError::new(
            zoom.span(),
            "a camera has either `zoom` or `eye`/`target`, not both",
            "zoom camera key",
        )
        .with_help("`zoom` is the original's camera at the origin looking down -z; `eye`, `target`, `up` and `fov` place a look-at camera")),
        (None, false) => Err(BuildError::new(
            def.span(),
            "the camera is empty",
            "expected `zoom`, or `eye` and `target`",
        )),
    }
}

fn span_of<T, U>(value: Option<&Spanned<T>>, fallback: &Spanned<U>) -> Range<usize> {
    value.map_or_else(|| fallback.span(), Spanned::span)
}

fn render_options(def: &RenderDef) -> Result<(TraceOptions, Rgb)> {
    let defaults = TraceOptions::default();
    let background = match &def.background {
        Some(c) => light_colour(c, "background colour")?,
        None => Rgb::ZERO,
    };
    let max_depth = int_in(
        def.max_depth.as_ref(),
        i64::from(defaults.max_depth),
        0,
        MAX_DEPTH,
        "max-depth",
    )?;
    let min_intensity = match &def.min_intensity {
        Some(v) => non_negative(v, "min-intensity")?,
        None => defaults.min_intensity,
    };
    let ambient_ior = match &def.ambient_ior {
        Some(v) => ior(v)?,
        None => defaults.ambient_ior,
    };
    let shadows = match def.shadows {
        Some(ShadowDef::Opaque) | None => ShadowRule::Opaque,
        Some(ShadowDef::Transparent) => ShadowRule::Transparent,
    };
    let max_rays = int_in(
        def.max_rays.as_ref(),
        i64::from(rt_optics::MAX_RAYS),
        1,
        MAX_RAYS_PER_SAMPLE,
        "rays per sample (max-rays)",
    )?;
    Ok((
        TraceOptions {
            max_depth,
            min_intensity,
            ambient_ior,
            shadows,
            max_rays,
        },
        background,
    ))
}

fn material(
    def: &MaterialDef,
    bases: &crate::compose::Bases,
    images: &mut Images,
) -> Result<Material> {
    let matte = match &def.matte {
        Some(c) => unit_colour(c, "matte colour")?,
        None => Rgb::ONE,
    };
    let gloss = match &def.gloss {
        Some(c) => unit_colour(c, "gloss colour")?,
        None => Rgb::ZERO,
    };
    let balance = match &def.balance {
        Some(b) => closed_range(b, 0.0, 1.0, "balance")?,
        None => 0.0,
    };
    let mut m = if def.balance.is_some() {
        Material::balanced(matte, gloss, balance)
    } else {
        Material {
            matte,
            gloss,
            ..Material::DEFAULT
        }
    };
    if let Some(o) = &def.opacity {
        m.opacity = closed_range(o, 0.0, 1.0, "opacity")?;
    }
    if let Some(i) = &def.ior {
        m.ior = ior(i)?;
    }
    if let Some(t) = &def.texture {
        m = m.with_matte_texture(texture(t, bases, images)?);
    }
    if let Some(c) = &def.specular {
        m.specular = unit_colour(c, "specular strength")?;
    }
    if let Some(e) = &def.shininess {
        m.shininess = closed_range(e, 1.0, MAX_SHININESS, "shininess")?;
    }
    if let Some(e) = &def.emission {
        m = m.with_emission(light_colour(e, "emission")?);
    }
    match (&def.roughness, &def.rough_samples) {
        (Some(r), n) => {
            let roughness = closed_range(r, 0.0, 1.0, "roughness")?;
            let samples = int_in(n.as_ref(), 16, 1, MAX_ROUGH_SAMPLES, "rough samples")?;
            m = m.with_roughness(roughness, samples);
        }
        (None, Some(n)) => {
            return Err(BuildError::new(
                n.span(),
                "`rough-samples` without `roughness`",
                "add `roughness`, the width of the rough mirror's spread (0 to 1)",
            ));
        }
        (None, None) => {}
    }
    let distance = match &def.tint_distance {
        Some(d) => positive(d, "tint distance")?,
        None => 1.0,
    };
    match &def.tint {
        Some(c) => {
            let colour = unit_colour(c, "tint")?;
            if colour.min_element() <= 0.0 {
                return Err(BuildError::new(
                    c.span(),
                    "a tint component of 0 would absorb all light at once",
                    "expected every component above 0 (and at most 1)",
                ));
            }
            m = m.with_tint(colour, distance);
        }
        None => {
            if let Some(d) = &def.tint_distance {
                return Err(BuildError::new(
                    d.span(),
                    "`tint-distance` without `tint`",
                    "add `tint = [r, g, b]`, the colour left after this distance",
                ));
            }
        }
    }
    Ok(m)
}

/// The most directions a rough surface may spread a ray over: each camera sample
/// that meets one traces this many paths on.
const MAX_ROUGH_SAMPLES: i64 = 256;

/// The sharpest highlight a material may ask for: past it, `(n . h)^shininess` is a
/// single point at any image size.
const MAX_SHININESS: f64 = 100_000.0;

/// A texture: the original's chess board or a 3D checker, in the solid's own
/// coordinates.
fn texture(
    def: &Spanned<TextureDef>,
    bases: &crate::compose::Bases,
    images: &mut Images,
) -> Result<Texture> {
    let t = def.get_ref();
    let need = |key: &str, kind: &str| {
        BuildError::new(
            def.span(),
            format!("a {kind} texture needs `{key}`"),
            format!("`{key}` missing here"),
        )
    };
    let colour = |c: &Option<Spanned<Colour>>, key: &str, kind: &str| -> Result<Rgb> {
        unit_colour(
            c.as_ref().ok_or_else(|| need(key, kind))?,
            &format!("{kind} {key} colour"),
        )
    };
    let unused = |key: &str, span: Option<Range<usize>>, kind: &str| -> Result<()> {
        match span {
            Some(span) => Err(BuildError::new(
                span,
                format!("`{key}` is not used by a {kind} texture"),
                "remove it, or change `kind`",
            )),
            None => Ok(()),
        }
    };
    if !matches!(t.kind, TextureKind::Image) {
        for (key, span) in [
            ("file", t.file.as_ref().map(Spanned::span)),
            ("mapping", t.mapping.as_ref().map(Spanned::span)),
            ("u-edge", t.u_edge.as_ref().map(Spanned::span)),
            ("v-edge", t.v_edge.as_ref().map(Spanned::span)),
        ] {
            unused(key, span, "chess or checker")?;
        }
    }
    match t.kind {
        TextureKind::Image => {
            let file = t.file.as_ref().ok_or_else(|| need("file", "image"))?;
            let path = bases.at(file.span().start).join(file.get_ref());
            let texels = load_texels(images, &path, file.span())?;
            let mapping = match t.mapping.as_ref().map(|m| (m.get_ref().as_str(), m.span())) {
                None | Some(("planar", _)) => {
                    let u = t.u_edge.as_ref().map_or(DVec3::X, vec3);
                    let v = t.v_edge.as_ref().map_or(DVec3::Y, vec3);
                    if u.cross(v).length_squared() == 0.0 {
                        return Err(BuildError::new(
                            t.v_edge.as_ref().map_or(def.span(), Spanned::span),
                            "an image's `u-edge` and `v-edge` must not be parallel or zero",
                            "expected two independent directions",
                        ));
                    }
                    UvMapping::planar(t.origin.map_or(DVec3::ZERO, vec3_plain), u, v)
                }
                Some(("spherical", _)) => UvMapping::Spherical {
                    center: t.center.map_or(DVec3::ZERO, vec3_plain),
                },
                Some(("uv", _)) => UvMapping::Mesh,
                Some((other, span)) => {
                    return Err(BuildError::new(
                        span,
                        format!("unknown image mapping `{other}`"),
                        "expected `planar`, `spherical` or `uv`",
                    ));
                }
            };
            Ok(Texture::Image(ImageTexture { texels, mapping }))
        }
        TextureKind::Chess => {
            unused("size", t.size.as_ref().map(Spanned::span), "chess")?;
            unused("a", t.a.as_ref().map(Spanned::span), "chess")?;
            unused("b", t.b.as_ref().map(Spanned::span), "chess")?;
            let inner = positive(
                t.inner.as_ref().ok_or_else(|| need("inner", "chess"))?,
                "chess inner size",
            )?;
            Ok(Texture::Chess(ChessBoard::new(
                inner,
                colour(&t.light, "light", "chess")?,
                colour(&t.dark, "dark", "chess")?,
                colour(&t.border, "border", "chess")?,
            )))
        }
        TextureKind::Checker => {
            for (key, span) in [
                ("inner", t.inner.as_ref().map(Spanned::span)),
                ("light", t.light.as_ref().map(Spanned::span)),
                ("dark", t.dark.as_ref().map(Spanned::span)),
                ("border", t.border.as_ref().map(Spanned::span)),
            ] {
                unused(key, span, "checker")?;
            }
            let size = positive(
                t.size.as_ref().ok_or_else(|| need("size", "checker"))?,
                "checker size",
            )?;
            Ok(Texture::Checker3d(Checker3d {
                size,
                a: colour(&t.a, "a", "checker")?,
                b: colour(&t.b, "b", "checker")?,
            }))
        }
    }
}

/// An image file as linear texels (an 8- or 16-bit one's sRGB curve undone, IEC
/// 61966-2-1; an EXR as it is), decoded once however many materials name it.
fn load_texels(images: &mut Images, path: &Path, span: Range<usize>) -> Result<Texels> {
    load_texels_as(images, path, span, None)
}

/// An image file as linear texels, read as `encoding` says, or by its kind: sRGB for
/// 8- and 16-bit images, linear for floating-point ones (EXR).
fn load_texels_as(
    images: &mut Images,
    path: &Path,
    span: Range<usize>,
    encoding: Option<Encoding>,
) -> Result<Texels> {
    images
        .get_as(path, &path.display().to_string(), encoding)
        .map_err(|e| match e {
            ImageError::Io(message) => {
                let mut err = BuildError::new(span, message, "this image file");
                err.io = true;
                err
            }
            ImageError::Invalid(message) => BuildError::new(span, message, "this image file"),
        })
}

/// Most sample points a sphere light may have.
const MAX_LIGHT_SAMPLES: i64 = 4096;

fn light(def: &Spanned<LightDef>) -> Result<Light> {
    let l = def.get_ref();
    let kind = l.kind.unwrap_or(LightKind::Point);
    let colour = match &l.color {
        Some(c) => light_colour(c, "light colour")?,
        None => Rgb::ONE,
    };
    let needs = |key: &str, what: &str| {
        BuildError::new(
            def.span(),
            format!("a {what} light needs `{key}`"),
            format!("`{key}` missing here"),
        )
    };
    let not_for = |key: &str, span: Range<usize>, what: &str| {
        Err(BuildError::new(
            span,
            format!("`{key}` is not used by a {what} light"),
            "remove it, or change `kind`",
        ))
    };
    let what = match kind {
        LightKind::Point => "point",
        LightKind::Sphere => "sphere",
        LightKind::Spot => "spot",
        LightKind::Area => "area",
        LightKind::Directional => "directional",
    };
    if !matches!(kind, LightKind::Spot) {
        for (key, span) in [
            ("point-at", l.point_at.as_ref().map(Spanned::span)),
            ("falloff", l.falloff.as_ref().map(Spanned::span)),
            ("tightness", l.tightness.as_ref().map(Spanned::span)),
        ] {
            if let Some(span) = span {
                return not_for(key, span, what);
            }
        }
    }
    if !matches!(kind, LightKind::Area) {
        for (key, span) in [
            ("edge-u", l.edge_u.as_ref().map(Spanned::span)),
            ("edge-v", l.edge_v.as_ref().map(Spanned::span)),
            ("grid", l.grid.as_ref().map(Spanned::span)),
        ] {
            if let Some(span) = span {
                return not_for(key, span, what);
            }
        }
    }
    let visible = match &l.visible {
        Some(v) if !matches!(kind, LightKind::Sphere | LightKind::Area) => {
            return Err(BuildError::new(
                v.span(),
                format!("a {what} light has no surface to see: only sphere and area lights can be `visible`"),
                "remove it, or change `kind`",
            )
            .with_help("to see a glowing solid, give its material `emission`"));
        }
        Some(v) => *v.get_ref(),
        None => false,
    };
    match kind {
        LightKind::Spot => spot_light(def, colour),
        LightKind::Area => area_light(def, colour, visible),
        LightKind::Point | LightKind::Sphere => {
            let what = if matches!(kind, LightKind::Point) {
                "point"
            } else {
                "sphere"
            };
            if let Some(d) = &l.direction {
                return not_for("direction", d.span(), what);
            }
            let position = vec3(l.position.as_ref().ok_or_else(|| needs("position", what))?);
            if matches!(kind, LightKind::Point) {
                if let Some(r) = &l.radius {
                    return not_for("radius", r.span(), what);
                }
                if let Some(n) = &l.samples {
                    return not_for("samples", n.span(), what);
                }
                return Ok(Light::Point { position, colour });
            }
            let radius = positive(
                l.radius.as_ref().ok_or_else(|| needs("radius", what))?,
                "sphere light radius",
            )?;
            let samples = int_in(
                l.samples.as_ref(),
                64,
                1,
                MAX_LIGHT_SAMPLES,
                "sphere light samples",
            )?;
            Ok(Light::Sphere {
                centre: position,
                radius,
                colour,
                samples,
                visible,
            })
        }
        LightKind::Directional => {
            for (key, span) in [
                ("position", l.position.as_ref().map(Spanned::span)),
                ("radius", l.radius.as_ref().map(Spanned::span)),
                ("samples", l.samples.as_ref().map(Spanned::span)),
            ] {
                if let Some(span) = span {
                    return not_for(key, span, "directional");
                }
            }
            let d = l
                .direction
                .as_ref()
                .ok_or_else(|| needs("direction", "directional"))?;
            let direction = vec3(d);
            if direction.length_squared() == 0.0 {
                return Err(BuildError::new(
                    d.span(),
                    "a light's direction cannot be zero",
                    "expected a direction",
                ));
            }
            Ok(Light::Directional { direction, colour })
        }
    }
}

/// Most sample points along one edge of an area light.
const MAX_GRID: i64 = 64;

/// A `kind = "area"` light: a parallelogram centred on `position` with edges
/// `edge-u` and `edge-v`, shining to the side of `edge-u x edge-v`, sampled on a
/// `grid` (default 4 x 4).
fn area_light(def: &Spanned<LightDef>, colour: Rgb, visible: bool) -> Result<Light> {
    let l = def.get_ref();
    let needs = |key: &str| {
        BuildError::new(
            def.span(),
            format!("an area light needs `{key}`"),
            format!("`{key}` missing here"),
        )
    };
    for (key, span) in [
        ("direction", l.direction.as_ref().map(Spanned::span)),
        ("radius", l.radius.as_ref().map(Spanned::span)),
        ("samples", l.samples.as_ref().map(Spanned::span)),
    ] {
        if let Some(span) = span {
            let help = if key == "samples" {
                "an area light's samples are its `grid = [along edge-u, along edge-v]`"
            } else {
                "an area light shines to the side of `edge-u x edge-v`"
            };
            return Err(BuildError::new(
                span,
                format!("`{key}` is not used by an area light"),
                "remove it, or change `kind`",
            )
            .with_help(help));
        }
    }
    let position = vec3(l.position.as_ref().ok_or_else(|| needs("position"))?);
    let u = l.edge_u.as_ref().ok_or_else(|| needs("edge-u"))?;
    let v = l.edge_v.as_ref().ok_or_else(|| needs("edge-v"))?;
    let (edge_u, edge_v) = (vec3(u), vec3(v));
    let area = edge_u.cross(edge_v).length();
    if !(area > 0.0) || !area.is_finite() {
        return Err(BuildError::new(
            v.span(),
            "an area light's edges must span a parallelogram (these are zero or parallel)",
            "expected an edge not parallel to `edge-u`",
        ));
    }
    let (samples_u, samples_v) = match &l.grid {
        Some(g) => {
            let [nu, nv] = *g.get_ref();
            if !(1..=MAX_GRID).contains(&nu) || !(1..=MAX_GRID).contains(&nv) {
                return Err(BuildError::new(
                    g.span(),
                    format!("an area light's grid [{nu}, {nv}] is out of range"),
                    format!("expected two whole numbers from 1 to {MAX_GRID}"),
                ));
            }
            // In 1..=64.
            (nu as u32, nv as u32)
        }
        None => (4, 4),
    };
    Ok(Light::Area {
        corner: position - 0.5 * (edge_u + edge_v),
        edge_u,
        edge_v,
        colour,
        samples_u,
        samples_v,
        visible,
    })
}

/// A `kind = "spot"` light: `position`, the axis by `point-at` or `direction`, the
/// cone by `radius` and `falloff` (degrees, POV-Ray's defaults 30 and 45) and
/// `tightness` (default 0).
fn spot_light(def: &Spanned<LightDef>, colour: Rgb) -> Result<Light> {
    let l = def.get_ref();
    let needs = |what: &str, add: &str| {
        BuildError::new(
            def.span(),
            format!("a spot light needs {what}"),
            add.to_owned(),
        )
    };
    if let Some(n) = &l.samples {
        return Err(BuildError::new(
            n.span(),
            "`samples` is not used by a spot light",
            "remove it, or change `kind`",
        ));
    }
    let position = vec3(
        l.position
            .as_ref()
            .ok_or_else(|| needs("`position`", "`position` missing here"))?,
    );
    let (axis, span) = match (&l.point_at, &l.direction) {
        (Some(p), None) => (vec3(p) - position, p.span()),
        (None, Some(d)) => (vec3(d), d.span()),
        (Some(p), Some(_)) => {
            return Err(BuildError::new(
                p.span(),
                "a spot light takes `point-at` or `direction`, not both",
                "remove one",
            ));
        }
        (None, None) => {
            return Err(needs(
                "`point-at` (a point on its axis) or `direction`",
                "`point-at` missing here",
            ));
        }
    };
    if !(axis.length_squared() > 0.0) || !axis.is_finite() {
        return Err(BuildError::new(
            span,
            "a spot light's axis cannot be zero (`point-at` is its own position?)",
            "expected a point other than `position`, or a non-zero direction",
        ));
    }
    let radius = match &l.radius {
        Some(r) => closed_range(r, 0.0, 90.0, "spot light radius (degrees)")?,
        None => 30.0,
    };
    let falloff = match &l.falloff {
        Some(f) => {
            let f = closed_range(f, 0.0, 90.0, "spot light falloff (degrees)")?;
            if f < radius {
                return Err(BuildError::new(
                    l.falloff.as_ref().map_or(0..0, Spanned::span),
                    format!("the falloff {f} is inside the fully lit cone of radius {radius}"),
                    "expected a falloff at least the radius",
                ));
            }
            f
        }
        None => radius.max(45.0),
    };
    let tightness = match &l.tightness {
        Some(t) => closed_range(t, 0.0, 10_000.0, "spot light tightness")?,
        None => 0.0,
    };
    Ok(Light::spot(
        position, axis, colour, radius, falloff, tightness,
    ))
}

/// `s0 op s1 op ...` for an associative `op` (union, intersection) as a balanced tree,
/// so that a list of 10,000 operands is 14 levels deep, not 10,000 (each level is a
/// stack frame of every ray's walk). For two and three operands it is the left fold
/// (`(s0 op s1) op s2`), as before.
fn balanced(op: SetOp, mut operands: Vec<Solid>) -> Solid {
    // Pairs are joined level by level, left to right; an odd one out moves up as is.
    while operands.len() > 1 {
        let mut next = Vec::with_capacity(operands.len().div_ceil(2));
        let mut pairs = operands.into_iter();
        while let Some(a) = pairs.next() {
            next.push(match pairs.next() {
                Some(b) => Solid::csg(op, a, b),
                None => a,
            });
        }
        operands = next;
    }
    operands.pop().expect("a set operation has operands")
}

/// Resolves solids by name and hands out surface tags.
struct Builder<'a> {
    solids: HashMap<&'a str, &'a Spanned<NodeDef>>,
    solid_names: Vec<&'a str>,
    material_tags: HashMap<&'a str, SurfaceTag>,
    /// Tag 0 is the default material, for solids that name none.
    materials: Vec<Material>,
    /// Named solids being built, innermost last (for cycle detection).
    stack: Vec<&'a str>,
    /// The frame being built.
    frame: u32,
    /// With motion blur, the fraction of a frame past `frame` being built: every
    /// `animate` step is applied that fraction of itself once more (0: none).
    part: f64,
    /// The folders of the scene's texts.
    bases: crate::compose::Bases,
    /// Mesh files loaded so far: instances share one mesh and one BVH.
    meshes: HashMap<MeshKey, Arc<Mesh>>,
    /// Meshes written in place, built so far, by their table and surface tag: the
    /// time slices of motion blur share the frame's.
    inline_meshes: HashMap<(*const MeshDef, SurfaceTag), Arc<Mesh>>,
    /// Named solids built so far, by name and inherited material: every further use
    /// shares the one built (a clone of a [`Solid`] shares its nodes), so a file that
    /// names a solid twice at each of 30 levels builds 30 solids, not 2^30.
    built: HashMap<(&'a str, Option<SurfaceTag>), (Solid, DVec3)>,
    /// The scene's `[limits]`.
    limits: crate::graph::Limits,
}

/// What a mesh read from a file depends on: its path, default tag, whether that tag
/// covers every face (the solid names its own material), the layout asked for
/// (`compact`), and `smooth`.
type MeshKey = (PathBuf, SurfaceTag, bool, Option<bool>, bool);

impl<'a> Builder<'a> {
    fn new(
        file: &'a SceneFile,
        context: &Context<'_>,
        limits: crate::graph::Limits,
    ) -> Result<Self> {
        let mut materials = vec![Material::DEFAULT];
        let mut material_tags = HashMap::new();
        let mut images = Images::default();
        for (name, def) in &file.materials {
            let tag = SurfaceTag::try_from(materials.len())
                .map_err(|_| BuildError::new(name.span(), "too many materials", "here"))?;
            materials.push(material(def.get_ref(), context.bases, &mut images)?);
            material_tags.insert(name.get_ref().as_str(), tag);
        }
        let solids: HashMap<_, _> = file
            .solids
            .iter()
            .map(|(name, def)| (name.get_ref().as_str(), def))
            .collect();
        let solid_names = file.solids.keys().map(|k| k.get_ref().as_str()).collect();
        Ok(Self {
            solids,
            solid_names,
            material_tags,
            materials,
            stack: Vec::new(),
            frame: context.frame,
            part: 0.0,
            bases: context.bases.clone(),
            meshes: HashMap::new(),
            inline_meshes: HashMap::new(),
            built: HashMap::new(),
            limits,
        })
    }

    /// Builds from now on at the instant `frame + part` (`0 <= part <= 1`; 1 is
    /// frame `frame + 1`, built as that whole frame): named solids are built again
    /// for it.
    fn at(&mut self, frame: u32, part: f64) {
        (self.frame, self.part) = if part >= 1.0 {
            (frame + 1, 0.0)
        } else {
            (frame, part)
        };
        self.built.clear();
    }

    /// Whether `node` moves with time: it or a named solid it refers to, at any
    /// depth, has `animate` steps. `memo` holds the answers for named solids. (The
    /// graph is checked first: no cycle, and names nest at most `[limits] nesting`
    /// deep, which bounds the recursion; unknown names were reported by the frame's
    /// build.)
    fn moves(&self, node: &'a NodeDef, memo: &mut HashMap<&'a str, bool>) -> bool {
        if !node.animate.is_empty() {
            return true;
        }
        crate::graph::references(node).any(|name| {
            let key = name.get_ref().as_str();
            if let Some(&known) = memo.get(key) {
                return known;
            }
            let answer = self
                .solids
                .get(key)
                .is_some_and(|def| self.moves(def.get_ref(), memo));
            memo.insert(key, answer);
            answer
        })
    }

    /// Builds one node. `inherited` is the material of the nearest enclosing node that
    /// names one; a node's own `material` wins over it. Returns the solid and its
    /// centre (the point its rotations and scales are about).
    fn node(
        &mut self,
        def: &'a Spanned<NodeDef>,
        inherited: Option<SurfaceTag>,
    ) -> Result<(Solid, DVec3)> {
        let node = def.get_ref();
        let tag = match &node.material {
            Some(name) => Some(self.material_tag(name)?),
            None => inherited,
        };
        let keys = shape_keys(node);
        if keys.len() != 1 {
            let help = "give exactly one shape: a primitive such as `sphere`, a set operation \
                        (`union`, `intersection`, `difference`, `complement`), a `group` or `solid` \
                        (a named solid from [solids])";
            let err = match keys.get(1) {
                None => BuildError::new(def.span(), "this solid has no shape", "in this solid"),
                // Point at the second shape key rather than at the whole table.
                Some((key, span)) => BuildError::new(
                    span.clone(),
                    "this solid has more than one shape",
                    format!("`{key}`, a second shape beside `{}`", keys[0].0),
                ),
            };
            return Err(err.with_help(help));
        }
        let primitive = self.primitive(node, tag.unwrap_or(0), tag.is_some())?;
        let is_set_op = node.solid.is_none() && primitive.is_none();
        if let (Some(center), false) = (&node.center, is_set_op) {
            return Err(BuildError::new(
                center.span(),
                "`center` here is only for set operations and groups",
                "not allowed beside a primitive or `solid`",
            )
            .with_help("a primitive takes its centre inside its own table, e.g. sphere = { center = [0, 0, -5], radius = 1 }; a mesh turns about the middle of its box; move either with `transform`"));
        }
        let pivot = node.center.as_ref().map_or(DVec3::ZERO, vec3);
        let (mut solid, mut centre) = if let Some(built) = primitive {
            built
        } else if let Some(name) = &node.solid {
            self.named(name, tag)?
        } else if let Some(names) = &node.union {
            (self.fold(SetOp::Union, names, tag)?, pivot)
        } else if let Some(names) = &node.intersection {
            (self.fold(SetOp::Intersection, names, tag)?, pivot)
        } else if let Some(names) = &node.difference {
            (self.fold(SetOp::Difference, names, tag)?, pivot)
        } else if let Some(name) = &node.complement {
            (self.operand(name, tag)?.complement(), pivot)
        } else if let Some(names) = &node.group {
            if names.get_ref().is_empty() {
                return Err(BuildError::new(
                    names.span(),
                    "a group needs at least one solid",
                    "empty list",
                ));
            }
            let mut members = Vec::with_capacity(names.get_ref().len());
            for name in names.get_ref() {
                members.push(self.named(name, tag)?.0);
            }
            (Solid::group(members), pivot)
        } else {
            unreachable!("exactly one shape key was checked above")
        };
        if let (Some(name), Some(own)) = (&node.material, tag) {
            if self.materials[own as usize].uses_mesh_uvs() && !has_mesh_uvs(&solid) {
                return Err(BuildError::new(
                    name.span(),
                    format!(
                        "material `{}` maps an image by a mesh's texture coordinates (`mapping = \"uv\"`), but no mesh in this solid has them",
                        name.get_ref()
                    ),
                    "needs a mesh with texture coordinates",
                )
                .with_help("give the mesh texture coordinates (`vt` in an OBJ file, `u` and `v` per vertex in a PLY file, `uvs` inline), or map the image `planar` or `spherical`"));
            }
        }
        for step in &node.transform {
            let (transform, new_centre) = self.step(step, centre)?;
            solid = solid.transformed(transform);
            centre = new_centre;
            check_placement(&solid, centre, step.span(), None)?;
        }
        // Animation: the steps once per frame, each about the centre as it is then
        // (the original's blockmovie turns the block a little more every frame).
        if !node.animate.is_empty() {
            // Frame 0 applies no step, but `rt check` must still see a bad one.
            if self.frame == 0 {
                for step in &node.animate {
                    self.step(step, centre)?;
                }
            }
            let mut per_frame = Transform::IDENTITY;
            for frame in 0..self.frame {
                for step in &node.animate {
                    let (transform, new_centre) = self.step(step, centre)?;
                    per_frame = per_frame.then(&transform);
                    centre = new_centre;
                    if !per_frame.is_valid() || !centre.is_finite() {
                        return Err(placement_error(step.span(), Some(frame + 1)));
                    }
                }
            }
            // Motion blur between frames: each step a fraction of itself once more.
            if self.part > 0.0 {
                for step in &node.animate {
                    let (transform, new_centre) = self.step_part(step, centre, Some(self.part))?;
                    per_frame = per_frame.then(&transform);
                    centre = new_centre;
                    if !per_frame.is_valid() || !centre.is_finite() {
                        return Err(placement_error(step.span(), Some(self.frame)));
                    }
                }
            }
            solid = solid.transformed(per_frame);
            if let Some(step) = node.animate.last() {
                check_placement(&solid, centre, step.span(), Some(self.frame))?;
            }
        }
        Ok((solid, centre))
    }

    /// The node's primitive shape, if it has one, placed at its centre.
    fn primitive(
        &mut self,
        node: &NodeDef,
        tag: SurfaceTag,
        own_tag: bool,
    ) -> Result<Option<(Solid, DVec3)>> {
        let placed = |shape: Shape, centre: DVec3| {
            let solid = Solid::leaf(shape, tag);
            let solid = if centre == DVec3::ZERO {
                solid
            } else {
                solid.transformed(Transform::translate(centre))
            };
            Some((solid, centre))
        };
        Ok(if let Some(def) = &node.sphere {
            let s = def.get_ref();
            let radius = positive(&s.radius, "sphere radius")?;
            let centre = vec3_plain(s.center);
            Some((
                Solid::leaf(Shape::Sphere(Sphere::new(centre, radius)), tag),
                centre,
            ))
        } else if let Some(def) = &node.spheroid {
            let s = def.get_ref();
            let [a, b, c] = positive3(&s.radii, "spheroid radii")?;
            placed(
                Shape::Spheroid(Spheroid::new(a, b, c)),
                vec3_plain(s.center),
            )
        } else if let Some(def) = &node.cuboid {
            let (cuboid, centre) = cuboid(def)?;
            placed(Shape::Cuboid(cuboid), centre)
        } else if let Some(def) = &node.cylinder {
            let c = def.get_ref();
            let radius = positive(&c.radius, "cylinder radius")?;
            let height = positive(&c.height, "cylinder height")?;
            placed(
                Shape::Cylinder(Cylinder::new(radius, height)),
                vec3_plain(c.center),
            )
        } else if let Some(def) = &node.cone {
            let c = def.get_ref();
            let bottom = non_negative(&c.bottom_radius, "cone bottom-radius")?;
            let top = match &c.top_radius {
                Some(r) => non_negative(r, "cone top-radius")?,
                None => 0.0,
            };
            if bottom == 0.0 && top == 0.0 {
                return Err(BuildError::new(
                    def.span(),
                    "a cone needs a positive bottom-radius or top-radius",
                    "both radii are zero",
                ));
            }
            let height = positive(&c.height, "cone height")?;
            placed(
                Shape::Cone(Cone::new(bottom, top, height)),
                vec3_plain(c.center),
            )
        } else if let Some(def) = &node.torus {
            let t = def.get_ref();
            let major = positive(&t.major, "torus major radius")?;
            let minor = positive(&t.minor, "torus minor radius")?;
            if minor >= major {
                return Err(BuildError::new(
                    t.minor.span(),
                    format!("torus minor radius {minor} is not smaller than the major radius {major}"),
                    format!("expected a number < {major}"),
                )
                .with_help("a tube as thick as the ring is wide would cross the axis; this torus has no hole"));
            }
            placed(Shape::Torus(Torus::new(major, minor)), vec3_plain(t.center))
        } else if let Some(def) = &node.ring {
            let r = def.get_ref();
            let inner = non_negative(&r.inner, "ring inner radius")?;
            let outer = positive(&r.outer, "ring outer radius")?;
            if inner >= outer {
                return Err(BuildError::new(
                    r.outer.span(),
                    format!(
                        "ring outer radius {outer} is not larger than the inner radius {inner}"
                    ),
                    format!("expected a number > {inner}"),
                ));
            }
            placed(Shape::Ring(Ring::new(inner, outer)), vec3_plain(r.center))
        } else if let Some(def) = &node.disc {
            let d = def.get_ref();
            let radius = positive(&d.radius, "disc radius")?;
            placed(Shape::Ring(Ring::disc(radius)), vec3_plain(d.center))
        } else if let Some(def) = &node.plane {
            let p = def.get_ref();
            let normal = vec3(&p.normal);
            if normal.length_squared() == 0.0 {
                return Err(BuildError::new(
                    p.normal.span(),
                    "a plane's normal cannot be zero",
                    "expected a direction",
                ));
            }
            let point = vec3_plain(p.point);
            Some((
                Solid::leaf(Shape::Plane(Plane::through(point, normal)), tag),
                point,
            ))
        } else if let Some((def, make)) = polyhedron(node) {
            let p = def.get_ref();
            let scale = positive(&p.scale, "polyhedron scale")?;
            let builder = make(DVec3::ZERO, scale).map_err(|e| mesh_error(def.span(), &e))?;
            let mesh = builder
                .with_tag(tag)
                .build()
                .map_err(|e| mesh_error(def.span(), &e))?;
            placed_mesh(mesh, vec3_plain(p.center))
        } else if let Some(def) = &node.mesh {
            let mesh = self.mesh(def, tag, own_tag)?;
            let centre = mesh.bounds().center();
            Some((Solid::Mesh(mesh), centre))
        } else {
            None
        })
    }

    /// A mesh from a file or given inline; files are loaded once per surface tag and
    /// shared by every solid that uses them.
    ///
    /// An OBJ file's MTL diffuse colours become materials of their own unless the
    /// solid names a material (`own_tag`), which then covers every face.
    fn mesh(
        &mut self,
        def: &Spanned<MeshDef>,
        tag: SurfaceTag,
        own_tag: bool,
    ) -> Result<Arc<Mesh>> {
        let m = def.get_ref();
        let compact = m.compact;
        let smooth = m.smooth.unwrap_or(false);
        match (&m.file, &m.points, &m.faces) {
            (None, Some(points), Some(faces)) => {
                let key = (std::ptr::from_ref(m), tag);
                if let Some(mesh) = self.inline_meshes.get(&key) {
                    return Ok(Arc::clone(mesh));
                }
                let mut builder = MeshBuilder::new().with_tag(tag);
                if let Some(compact) = compact {
                    builder = builder.with_compact(compact);
                }
                if smooth {
                    builder = builder.smooth();
                }
                for (i, p) in points.iter().enumerate() {
                    builder
                        .add_point(i, vec3(p))
                        .map_err(|e| mesh_error(p.span(), &e))?;
                }
                let uvs: Option<Vec<DVec2>> = match &m.uvs {
                    Some(uvs) if uvs.get_ref().len() != points.len() => {
                        return Err(BuildError::new(
                            uvs.span(),
                            format!(
                                "`uvs` gives {} texture coordinates for {} points",
                                uvs.get_ref().len(),
                                points.len()
                            ),
                            "expected one [u, v] per point, in the order of `points`",
                        ));
                    }
                    Some(uvs) => Some(
                        uvs.get_ref()
                            .iter()
                            .map(|uv| DVec2::from_array(uv.get_ref().0))
                            .collect(),
                    ),
                    None => None,
                };
                let mut face_uvs = Vec::new();
                for face in faces {
                    let mut indices = Vec::with_capacity(face.get_ref().len());
                    for index in face.get_ref() {
                        let i = usize::try_from(*index.get_ref()).map_err(|_| {
                            BuildError::new(
                                index.span(),
                                "a point index cannot be negative",
                                "expected 0 or more",
                            )
                        })?;
                        indices.push(i);
                    }
                    let added = match &uvs {
                        Some(uvs) => {
                            // Out-of-range indices are the builder's to report.
                            face_uvs.clear();
                            face_uvs.extend(
                                indices
                                    .iter()
                                    .map(|&i| uvs.get(i).copied().unwrap_or_default()),
                            );
                            builder.add_face_with_uvs(&indices, &face_uvs, None)
                        }
                        None => builder.add_face(&indices, None),
                    };
                    added.map_err(|e| mesh_error(face.span(), &e))?;
                }
                let mesh = Arc::new(builder.build().map_err(|e| mesh_error(def.span(), &e))?);
                self.inline_meshes.insert(key, Arc::clone(&mesh));
                Ok(mesh)
            }
            (Some(file), None, None) => {
                if let Some(uvs) = &m.uvs {
                    return Err(BuildError::new(
                        uvs.span(),
                        "`uvs` is for meshes written in place",
                        "beside `file`",
                    )
                    .with_help("a mesh file's texture coordinates are read from the file (`vt` in OBJ, `u` and `v` per vertex in PLY)"));
                }
                let path = self.bases.at(file.span().start).join(file.get_ref());
                let key = (path.clone(), tag, own_tag, compact, smooth);
                if let Some(mesh) = self.meshes.get(&key) {
                    return Ok(Arc::clone(mesh));
                }
                let first = SurfaceTag::try_from(self.materials.len()).unwrap_or(SurfaceTag::MAX);
                let options = ImportOptions {
                    compact,
                    ..ImportOptions::default()
                }
                .with_default_tag(tag)
                .with_max_elements(self.limits.mesh_elements)
                .with_skip_degenerate_faces(true)
                .with_smooth(smooth)
                .with_materials(if own_tag {
                    MaterialTags::Ignore
                } else {
                    MaterialTags::Numbered { first }
                });
                let imported = load_mesh(&path, &options)
                    .map_err(|err| BuildError::nested(file.span(), err))?;
                for m in &imported.materials {
                    let matte = m.diffuse.unwrap_or(Rgb::ONE);
                    debug_assert_eq!(m.tag as usize, self.materials.len());
                    let material = Material::matte(matte);
                    self.materials.push(match &m.diffuse_map {
                        // The image times `Kd`, as MTL means it, placed by the mesh's
                        // texture coordinates.
                        Some(texels) => material.with_matte_texture(Texture::Image(ImageTexture {
                            texels: texels.clone(),
                            mapping: UvMapping::Mesh,
                        })),
                        None => material,
                    });
                }
                let mesh = Arc::new(imported.mesh);
                self.meshes.insert(key, Arc::clone(&mesh));
                Ok(mesh)
            }
            _ => Err(BuildError::new(
                def.span(),
                "a mesh has either `file` or both `points` and `faces`",
                "in this mesh",
            )),
        }
    }

    /// `a op b op c ...` over named solids, left to right; a difference is the first
    /// minus all the others.
    fn fold(
        &mut self,
        op: SetOp,
        names: &'a Spanned<Vec<Spanned<String>>>,
        inherited: Option<SurfaceTag>,
    ) -> Result<Solid> {
        let list = names.get_ref();
        if list.len() < 2 {
            return Err(BuildError::new(
                names.span(),
                "a set operation needs at least two solids",
                format!("found {}", list.len()),
            )
            .with_help("list named solids, e.g. difference = [\"donut\", \"ball\"]"));
        }
        let mut operands = Vec::with_capacity(list.len());
        for name in list {
            operands.push(self.operand(name, inherited)?);
        }
        Ok(match op {
            // a - b - c = a - (b u c): one difference node, so one walk per ray.
            SetOp::Difference => {
                let first = operands.remove(0);
                Solid::csg(SetOp::Difference, first, balanced(SetOp::Union, operands))
            }
            op => balanced(op, operands),
        })
    }

    /// A named solid used in a set operation: it must enclose a volume.
    fn operand(
        &mut self,
        name: &'a Spanned<String>,
        inherited: Option<SurfaceTag>,
    ) -> Result<Solid> {
        let solid = self.named(name, inherited)?.0;
        if solid.has_volume() {
            Ok(solid)
        } else {
            Err(BuildError::new(
                name.span(),
                format!("`{}` has no inside, so it cannot take part in a set operation", shown(name.get_ref())),
                "a ring, disc, group or open mesh",
            )
            .with_help("set operations need solids that enclose a volume; combine rings and discs with other solids in a `group`, and use `union` instead of a group inside set operations"))
        }
    }

    fn named(
        &mut self,
        name: &'a Spanned<String>,
        inherited: Option<SurfaceTag>,
    ) -> Result<(Solid, DVec3)> {
        let key = name.get_ref().as_str();
        let Some(def) = self.solids.get(key).copied() else {
            let mut err = BuildError::new(
                name.span(),
                format!("no solid named `{}`", shown(key)),
                "not defined in [solids]",
            );
            if let Some(near) = closest_name(key, self.solid_names.iter().copied()) {
                err = err.with_help(format!("did you mean `{}`?", shown(near)));
            }
            return Err(err);
        };
        if let Some(pos) = self.stack.iter().position(|n| *n == key) {
            let mut chain: Vec<&str> = self.stack[pos..].to_vec();
            chain.push(key);
            return Err(BuildError::new(
                name.span(),
                format!(
                    "solid `{}` contains itself: {}",
                    shown(key),
                    chain
                        .iter()
                        .map(|n| shown(n))
                        .collect::<Vec<_>>()
                        .join(" -> ")
                ),
                "this reference closes the cycle",
            ));
        }
        if let Some(built) = self.built.get(&(key, inherited)) {
            return Ok(built.clone());
        }
        self.stack.push(key);
        let built = self.node(def, inherited);
        self.stack.pop();
        let built = built?;
        self.built.insert((key, inherited), built.clone());
        Ok(built)
    }

    fn material_tag(&self, name: &Spanned<String>) -> Result<SurfaceTag> {
        let key = name.get_ref().as_str();
        self.material_tags.get(key).copied().ok_or_else(|| {
            let mut err = BuildError::new(
                name.span(),
                format!("no material named `{}`", shown(key)),
                "not defined in [materials]",
            );
            if let Some(near) = closest_name(key, self.material_tags.keys().copied()) {
                err = err.with_help(format!("did you mean `{}`?", shown(near)));
            }
            err
        })
    }

    /// One transform step about the solid's current `centre`; returns the transform
    /// and where the centre goes.
    fn step(&self, def: &Spanned<StepDef>, centre: DVec3) -> Result<(Transform, DVec3)> {
        self.step_part(def, centre, None)
    }

    /// [`Builder::step`], or with `part = Some(s)` (`0 < s < 1`, motion blur between
    /// frames) the fraction `s` of the step: a translation by `s v`, a rotation by
    /// `s` times the angle (about the same axis and pivot), a scale by each factor
    /// to the power `s` (the path of constant relative growth from 1 to the factor).
    /// A negative factor, a mirror, has no such path and is refused.
    fn step_part(
        &self,
        def: &Spanned<StepDef>,
        centre: DVec3,
        part: Option<f64>,
    ) -> Result<(Transform, DVec3)> {
        let s = def.get_ref();
        let count = [
            s.translate.is_some(),
            s.rotate_x.is_some(),
            s.rotate_y.is_some(),
            s.rotate_z.is_some(),
            s.rotate.is_some(),
            s.scale.is_some(),
        ]
        .into_iter()
        .filter(|b| *b)
        .count();
        if count != 1 {
            return Err(BuildError::new(
                def.span(),
                "a transform step has exactly one key",
                if count == 0 {
                    "empty step"
                } else {
                    "several keys in one step"
                },
            )
            .with_help("split it: transform = [{ translate = [0, 0, -50] }, { rotate-x = -45 }]"));
        }
        let singular = || {
            BuildError::new(
                def.span(),
                "this transform cannot be undone (it is singular or not finite)",
                "here",
            )
        };
        // The angle of a rotation, whole or in part.
        let angle = |degrees: f64| part.map_or(degrees, |p| degrees * p);
        let about_axis = |axis: DVec3, degrees: f64| {
            Transform::rotate_about(centre, axis, angle(degrees)).ok_or_else(singular)
        };
        let transform = if let Some(v) = s.translate {
            Transform::translate(part.map_or(vec3_plain(v), |p| vec3_plain(v) * p))
        } else if let Some(a) = s.rotate_x {
            about_axis(DVec3::X, a)?
        } else if let Some(a) = s.rotate_y {
            about_axis(DVec3::Y, a)?
        } else if let Some(a) = s.rotate_z {
            about_axis(DVec3::Z, a)?
        } else if let Some(r) = &s.rotate {
            let r = r.get_ref();
            let axis = vec3(&r.axis);
            if axis.length_squared() == 0.0 {
                return Err(BuildError::new(
                    r.axis.span(),
                    "a rotation axis cannot be zero",
                    "expected a direction",
                ));
            }
            let pivot = r.about.map_or(centre, vec3_plain);
            Transform::rotate_about(pivot, axis, angle(r.angle)).ok_or_else(singular)?
        } else if let Some(scale) = &s.scale {
            let factors = DVec3::from_array(scale.get_ref().0);
            if factors.cmpeq(DVec3::ZERO).any() || !factors.is_finite() {
                return Err(BuildError::new(
                    scale.span(),
                    "a scale factor cannot be zero",
                    "expected non-zero factors",
                ));
            }
            let factors = match part {
                None => factors,
                Some(_) if factors.cmplt(DVec3::ZERO).any() => {
                    return Err(BuildError::new(
                        scale.span(),
                        "a negative scale factor mirrors the solid, which motion blur cannot do by degrees",
                        "a mirror in an `animate` step, with a shutter",
                    )
                    .with_help("motion blur places the solid a fraction of each step between frames, and a mirror has no halfway; mirror it in `transform` and animate positive factors"));
                }
                Some(p) => DVec3::new(factors.x.powf(p), factors.y.powf(p), factors.z.powf(p)),
            };
            Transform::scale_about(centre, factors).ok_or_else(singular)?
        } else {
            unreachable!("exactly one key was checked above")
        };
        Ok((transform, transform.point_to_world(centre)))
    }
}

/// The error for a solid whose transforms, composed up to the step at `span` (in
/// frame `frame` of an animation), can no longer be represented or undone.
fn placement_error(span: Range<usize>, frame: Option<u32>) -> BuildError {
    let when = frame.map_or(String::new(), |f| format!(" in frame {f}"));
    BuildError::new(
        span,
        format!("the transforms up to this step{when} scale the solid to nothing or move it out of range"),
        "the composed transform overflows here",
    )
    .with_help("numbers overflow past about 1e308 and vanish below about 1e-308; animate steps repeat once per frame")
}

/// Checks that `solid`, placed by the steps up to the one at `span`, still has a
/// valid transform, and its centre is finite.
fn check_placement(
    solid: &Solid,
    centre: DVec3,
    span: Range<usize>,
    frame: Option<u32>,
) -> Result<()> {
    let valid = match solid {
        Solid::Transformed(t) => t.0.is_valid(),
        _ => true,
    };
    if valid && centre.is_finite() {
        Ok(())
    } else {
        Err(placement_error(span, frame))
    }
}

/// A mesh solid placed at `centre`.
fn placed_mesh(mesh: Mesh, centre: DVec3) -> Option<(Solid, DVec3)> {
    let solid = Solid::Mesh(Arc::new(mesh));
    let solid = if centre == DVec3::ZERO {
        solid
    } else {
        solid.transformed(Transform::translate(centre))
    };
    Some((solid, centre))
}

/// The regular polyhedron a node names, with its builder function.
fn polyhedron(node: &NodeDef) -> Option<(&Spanned<PolyhedronDef>, PolyhedronFn)> {
    [
        (&node.tetrahedron, polyhedra::tetrahedron as PolyhedronFn),
        (&node.cube, polyhedra::cube),
        (&node.octahedron, polyhedra::octahedron),
        (&node.icosahedron, polyhedra::icosahedron),
        (&node.dodecahedron, polyhedra::dodecahedron),
    ]
    .into_iter()
    .find_map(|(def, make)| def.as_ref().map(|d| (d, make)))
}

type PolyhedronFn = fn(DVec3, f64) -> std::result::Result<MeshBuilder, MeshError>;

/// A mesh-building error at the text that caused it.
/// True if a mesh in `solid`'s tree has texture coordinates.
fn has_mesh_uvs(solid: &Solid) -> bool {
    let mut found = false;
    solid.for_each_mesh(&mut |mesh| found |= mesh.has_uvs());
    found
}

fn mesh_error(span: Range<usize>, err: &MeshError) -> BuildError {
    BuildError::new(span, format!("invalid mesh: {err}"), "in this mesh")
}

/// A cuboid from half-sizes about a centre, or from two corners; returns it centred
/// on the origin with its centre.
fn cuboid(def: &Spanned<CuboidDef>) -> Result<(Cuboid, DVec3)> {
    let c = def.get_ref();
    match (&c.half_size, &c.min, &c.max) {
        (Some(half), None, None) => {
            let [a, b, h] = positive3(half, "cuboid half-size")?;
            let centre = c.center.as_ref().map_or(DVec3::ZERO, vec3);
            Ok((Cuboid::from_half_sizes(a, b, h), centre))
        }
        (None, Some(min), Some(max)) => {
            if let Some(center) = &c.center {
                return Err(BuildError::new(
                    center.span(),
                    "a cuboid given by `min` and `max` takes no `center`",
                    "not allowed with `min` and `max`",
                ));
            }
            let (lo, hi) = (vec3(min), vec3(max));
            if !lo.cmplt(hi).all() {
                return Err(BuildError::new(
                    max.span(),
                    "a cuboid's `max` corner must exceed `min` on every axis",
                    "expected every component larger than min's",
                ));
            }
            let centre = 0.5 * (lo + hi);
            Ok((Cuboid::from_corners(lo - centre, hi - centre), centre))
        }
        _ => Err(BuildError::new(
            def.span(),
            "a cuboid has either `half-size` (and optionally `center`) or both `min` and `max`",
            "in this cuboid",
        )),
    }
}

/// Three positive numbers.
fn positive3(v: &Spanned<Vec3>, what: &str) -> Result<[f64; 3]> {
    let xs = v.get_ref().0;
    if xs.iter().all(|x| x.is_finite() && *x > 0.0) {
        Ok(xs)
    } else {
        Err(BuildError::new(
            v.span(),
            format!(
                "{what} [{}, {}, {}] must all be positive",
                xs[0], xs[1], xs[2]
            ),
            "expected three numbers > 0",
        ))
    }
}

/// The shape keys a node has, in the order of the format, with their spans.
fn shape_keys(node: &NodeDef) -> Vec<(&'static str, Range<usize>)> {
    let mut keys = Vec::new();
    let mut add = |key: &'static str, span: Option<Range<usize>>| {
        if let Some(span) = span {
            keys.push((key, span));
        }
    };
    add("sphere", node.sphere.as_ref().map(Spanned::span));
    add("spheroid", node.spheroid.as_ref().map(Spanned::span));
    add("cuboid", node.cuboid.as_ref().map(Spanned::span));
    add("cylinder", node.cylinder.as_ref().map(Spanned::span));
    add("cone", node.cone.as_ref().map(Spanned::span));
    add("torus", node.torus.as_ref().map(Spanned::span));
    add("ring", node.ring.as_ref().map(Spanned::span));
    add("disc", node.disc.as_ref().map(Spanned::span));
    add("plane", node.plane.as_ref().map(Spanned::span));
    add("tetrahedron", node.tetrahedron.as_ref().map(Spanned::span));
    add("cube", node.cube.as_ref().map(Spanned::span));
    add("octahedron", node.octahedron.as_ref().map(Spanned::span));
    add("icosahedron", node.icosahedron.as_ref().map(Spanned::span));
    add(
        "dodecahedron",
        node.dodecahedron.as_ref().map(Spanned::span),
    );
    add("mesh", node.mesh.as_ref().map(Spanned::span));
    add("union", node.union.as_ref().map(Spanned::span));
    add(
        "intersection",
        node.intersection.as_ref().map(Spanned::span),
    );
    add("difference", node.difference.as_ref().map(Spanned::span));
    add("complement", node.complement.as_ref().map(Spanned::span));
    add("group", node.group.as_ref().map(Spanned::span));
    add("solid", node.solid.as_ref().map(Spanned::span));
    keys
}

/// The known name nearest to `name` by edit distance, if it is a plausible typo.
/// Names longer than [`NAME_CHARS`] characters get no suggestion (the distance costs
/// the product of the lengths), nor do names whose lengths alone differ too much.
pub(crate) fn closest_name<'n>(
    name: &str,
    known: impl Iterator<Item = &'n str>,
) -> Option<&'n str> {
    let len = name.chars().count();
    if len > NAME_CHARS {
        return None;
    }
    known
        .filter(|k| {
            let k_len = k.chars().count();
            k_len <= NAME_CHARS && len.abs_diff(k_len) <= 2.max(k_len / 3)
        })
        .map(|k| (edit_distance(name, k), k))
        .filter(|(d, k)| *d <= 2.max(k.len() / 3))
        .min()
        .map(|(_, k)| k)
}

/// Levenshtein distance over characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (diag + usize::from(ca != *cb))
                .min(row[j] + 1)
                .min(row[j + 1] + 1);
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

fn vec3(v: &Spanned<Vec3>) -> DVec3 {
    vec3_plain(*v.get_ref())
}

fn vec3_plain(v: Vec3) -> DVec3 {
    DVec3::from_array(v.0)
}

/// The error for a number larger in size than [`MAX_MAGNITUDE`], if `x` is.
fn too_large(v: &Spanned<f64>, what: &str) -> Result<()> {
    let x = *v.get_ref();
    if x.abs() > MAX_MAGNITUDE {
        return Err(BuildError::new(
            v.span(),
            format!("{what} {x:e} is too large: numbers in a scene are of size at most 1e30"),
            "expected a number of size at most 1e30",
        ));
    }
    Ok(())
}

fn finite(v: &Spanned<f64>, what: &str) -> Result<f64> {
    too_large(v, what)?;
    let x = *v.get_ref();
    if x.is_finite() {
        Ok(x)
    } else {
        Err(BuildError::new(
            v.span(),
            format!("{what} must be a finite number"),
            "expected a finite number",
        ))
    }
}

fn positive(v: &Spanned<f64>, what: &str) -> Result<f64> {
    too_large(v, what)?;
    let x = *v.get_ref();
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(BuildError::new(
            v.span(),
            format!("{what} must be positive, not {x}"),
            "expected a number > 0",
        ))
    }
}

fn non_negative(v: &Spanned<f64>, what: &str) -> Result<f64> {
    too_large(v, what)?;
    let x = *v.get_ref();
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(BuildError::new(
            v.span(),
            format!("{what} must not be negative, not {x}"),
            "expected a number >= 0",
        ))
    }
}

fn closed_range(v: &Spanned<f64>, lo: f64, hi: f64, what: &str) -> Result<f64> {
    let x = *v.get_ref();
    if (lo..=hi).contains(&x) {
        Ok(x)
    } else {
        Err(BuildError::new(
            v.span(),
            format!("{what} {x} is out of range"),
            format!("expected {lo} to {hi}"),
        ))
    }
}

fn open_range(v: &Spanned<f64>, lo: f64, hi: f64, what: &str) -> Result<f64> {
    let x = *v.get_ref();
    if x > lo && x < hi {
        Ok(x)
    } else {
        Err(BuildError::new(
            v.span(),
            format!("{what} {x} is out of range"),
            format!("expected a number between {lo} and {hi}, exclusive"),
        ))
    }
}

pub(crate) fn int_in<T: TryFrom<i64>>(
    v: Option<&Spanned<i64>>,
    default: i64,
    lo: i64,
    hi: i64,
    what: &str,
) -> Result<T> {
    let x = v.map_or(default, |s| *s.get_ref());
    if !(lo..=hi).contains(&x) {
        let span = v.map_or(0..0, Spanned::span);
        return Err(BuildError::new(
            span,
            format!("{what} {x} is out of range"),
            format!("expected {lo} to {hi}"),
        ));
    }
    // In lo..=hi, which the callers choose to fit T.
    T::try_from(x).map_err(|_| BuildError::new(0..0, format!("{what} {x} does not fit"), "here"))
}

/// A surface colour: every component in `0..=1`.
fn unit_colour(c: &Spanned<Colour>, what: &str) -> Result<Rgb> {
    let [r, g, b] = c.get_ref().0;
    if [r, g, b].iter().all(|x| (0.0..=1.0).contains(x)) {
        Ok(Rgb::new(r, g, b))
    } else {
        Err(BuildError::new(
            c.span(),
            format!("{what} [{r}, {g}, {b}] is out of range"),
            "expected every component in 0 to 1",
        )
        .with_help("a surface reflects at most all the light that reaches it"))
    }
}

/// A light or background colour: components finite and `>= 0`, may exceed 1.
fn light_colour(c: &Spanned<Colour>, what: &str) -> Result<Rgb> {
    let [r, g, b] = c.get_ref().0;
    if [r, g, b].iter().any(|x| *x > MAX_LIGHT) {
        return Err(BuildError::new(
            c.span(),
            format!("{what} [{r}, {g}, {b}] is too bright"),
            "expected every component at most 1e6",
        )
        .with_help("a light's colour is its intensity; images overflow past about 1e6 (use `exposure` to darken)"));
    }
    if [r, g, b].iter().all(|x| x.is_finite() && *x >= 0.0) {
        Ok(Rgb::new(r, g, b))
    } else {
        Err(BuildError::new(
            c.span(),
            format!("{what} [{r}, {g}, {b}] has a negative component"),
            "expected every component >= 0",
        ))
    }
}

fn ior(v: &Spanned<Ior>) -> Result<f64> {
    let (lo, hi) = IOR_RANGE;
    match v.get_ref() {
        Ior::Value(x) if (lo..=hi).contains(x) => Ok(*x),
        Ior::Value(x) => Err(BuildError::new(
            v.span(),
            format!("refractive index {x} is out of range"),
            format!("expected {lo} to {hi}"),
        )),
        Ior::Named(name) => named_ior(name).ok_or_else(|| {
            let names: Vec<&str> = rt_optics::material::NAMED_IORS
                .iter()
                .map(|(n, _)| *n)
                .collect();
            let known = format!("known substances: {}", names.join(", "));
            let help = match closest_name(name, names.iter().copied()) {
                Some(near) => format!("did you mean `{near}`? {known}"),
                None => known,
            };
            BuildError::new(
                v.span(),
                format!("unknown substance `{name}`"),
                "expected a known substance or a number",
            )
            .with_help(help)
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_past_the_animation_are_refused_before_the_build() {
        use crate::{ErrorKind, parse_frame};
        let src = "version = 1\n[animation]\nframes = 10\n[[objects]]\n\
                   sphere = { center = [0, 0, -5], radius = 1 }\n\
                   animate = [{ translate = [0, 0.1, 0] }]\n";
        assert_eq!(parse_frame(src, "a.toml", 9).unwrap().frames, Some(10));
        let err = parse_frame(src, "a.toml", 10).unwrap_err();
        assert_eq!(err.kind(), ErrorKind::NoSuchFrame);
        assert_eq!(
            err.one_line(),
            "a.toml: frame 10 is past the scene's last frame (10 frames: 0 to 9)"
        );
        // Without a count, up to the most an animation may have. Frame u32::MAX is
        // refused at once: building it would apply the step four billion times.
        let open = src.replace("[animation]\nframes = 10\n", "");
        assert!(parse_frame(&open, "b.toml", 999_999).is_ok());
        let err = parse_frame(&open, "b.toml", u32::MAX).unwrap_err();
        assert_eq!(err.kind(), ErrorKind::NoSuchFrame);
        assert_eq!(
            err.one_line(),
            "b.toml: frame 4294967295 is past the last frame an animation may have \
             (1000000 frames: 0 to 999999)"
        );
        // An invalid count is the build's to report, at its place.
        let bad = src.replace("frames = 10", "frames = 0");
        let err = parse_frame(&bad, "c.toml", 3).unwrap_err();
        assert_eq!(err.kind(), ErrorKind::Invalid);
        assert!(
            err.one_line().starts_with("c.toml:3:10: frame count 0"),
            "{}",
            err.one_line()
        );
    }

    #[test]
    fn edit_distance_and_suggestions() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(
            closest_name("bal", ["ball", "cube"].into_iter()),
            Some("ball")
        );
        assert_eq!(closest_name("zzzzzz", ["ball", "cube"].into_iter()), None);
    }
}
