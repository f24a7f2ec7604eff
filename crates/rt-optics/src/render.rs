//! Rendering pixels and tiles: supersampling at fixed positions inside each pixel,
//! each sample paired with a fixed lens position when the camera has an aperture.
//!
//! # Adaptive supersampling
//!
//! With [`ImageSettings::adaptive`] set to a contrast `c`, a pixel is first seen
//! through one *probe*: its sub-pixel sample nearest the centre (the centre itself
//! for odd `aa`). It gets all `aa²` samples only if the probes of its 3 x 3
//! neighbourhood differ by more than `c` in Mitchell's contrast
//! `(max - min) / (max + min)` in some channel (Mitchell, "Generating Antialiased
//! Images at Low Sampling Densities", SIGGRAPH 1987); otherwise its colour is its
//! probe. A supersampled pixel is bit for bit the pixel of full supersampling (the
//! probe is one of its samples, summed in its place). Edges, silhouettes, shadow
//! borders and texture edges are found; a detail thinner than a pixel that no probe
//! sees is not, as with every adaptive sampler of this kind (POV-Ray's method 1).
//! The decision depends only on the coordinates, so tiles and threads cannot change
//! it: a tile traces the probes of the pixels around it too.
//!
//! # Motion blur
//!
//! A renderer given time slices ([`Renderer::with_motion`]: the scene built at `S`
//! fixed instants of the shutter, geometry only; the camera, lights, materials and
//! background are the main scene's) traces each camera sample in one of them: sample
//! `k = j aa + i` of pixel `(x, y)` in slice [`time_slice`]`(x, y, k, aa, S)`, a
//! stratified pattern shuffled per pixel, so that the `aa²` samples of a pixel spread
//! over the slices as evenly as they can and a pixel's colour is the fraction of the
//! shutter each surface covers it (Cook, Porter, Carpenter, "Distributed Ray
//! Tracing", SIGGRAPH 1984, with time sampled at `S` fixed instants rather than
//! continuously: the smear is `S` superimposed images, smooth when `S` and `aa²` are
//! large enough). Everything a sample does (adaptive probes, the passes, the
//! original's tie repair, which traces each neighbour in its own slice) happens in
//! its slice, chosen from its coordinates alone, so tiles and threads still cannot
//! change a bit. Without slices nothing is added to a sample's work: whether there
//! are slices is decided once per tile (or pixel), and the sampling functions are
//! compiled twice, with and without them (a `const MOTION: bool` parameter).

use crate::passes::PassSum;
use crate::sampling::{lens_sample, sample_seed, time_slice};
use crate::{CameraRays, Compat, Film, PassPixel, Rgb, Scene, Tile};
use rt_geom::Hit;
use rt_math::Ray;

/// Image size and samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageSettings {
    /// Width in pixels, at least 1.
    pub width: u32,
    /// Height in pixels, at least 1.
    pub height: u32,
    /// Supersampling: `aa` x `aa` samples a pixel, at least 1.
    pub aa: u32,
    /// `None`: every pixel gets `aa²` samples, as in the original program. `Some(c)`:
    /// adaptive supersampling at contrast `c` (see the module docs).
    pub adaptive: Option<f64>,
    /// Whose rules form the image: rt's (the default) or the original program's
    /// sample positions, recursion and tie repair ([`Compat::Original`]).
    pub compat: Compat,
}

impl ImageSettings {
    /// `width` x `height` pixels of `aa` x `aa` samples each, not adaptive, by rt's
    /// rules.
    pub fn new(width: u32, height: u32, aa: u32) -> Self {
        Self {
            width,
            height,
            aa,
            adaptive: None,
            compat: Compat::Rt,
        }
    }

    /// The same settings with the image formed by `compat`'s rules.
    pub fn with_compat(self, compat: Compat) -> Self {
        Self { compat, ..self }
    }

    /// The contrast at which adaptive supersampling refines a pixel, if it is on and
    /// there is more than one sample a pixel.
    fn contrast(&self) -> Option<f64> {
        self.adaptive.filter(|_| self.aa > 1)
    }
}

/// A scene and an image size: renders any pixel, tile or the whole film.
#[derive(Clone, Debug)]
pub struct Renderer<'a> {
    scene: &'a Scene,
    image: ImageSettings,
    /// Motion blur: the scene's geometry at each instant of the shutter; empty
    /// without motion blur.
    motion: &'a [Scene],
    /// The scene camera's rays for the image size, with what they share worked
    /// out once.
    rays: CameraRays,
}

impl<'a> Renderer<'a> {
    /// A renderer of `scene` at `image`'s size.
    pub fn new(scene: &'a Scene, image: ImageSettings) -> Self {
        Self {
            scene,
            image,
            motion: &[],
            rays: CameraRays::new(&scene.camera, image.width, image.height),
        }
    }

    /// The same renderer with motion blur: `slices` are the scene at instants of
    /// the shutter, in time order, and each camera sample is traced in the one
    /// [`time_slice`] picks for it (see the module docs). Only their geometry and
    /// shadow preparation matter (and materials must be indexed by the same tags):
    /// the camera that makes the rays is the main scene's, and so is the passes'
    /// background. An empty `slices` renders without motion blur.
    pub fn with_motion(self, slices: &'a [Scene]) -> Self {
        Self {
            motion: slices,
            ..self
        }
    }

    /// The scene that sub-pixel sample `sample` of pixel `(x, y)` is traced in: the
    /// scene itself, or with motion blur its time slice.
    #[inline]
    fn scene_at(&self, x: u32, y: u32, sample: u32) -> &'a Scene {
        if self.motion.is_empty() {
            self.scene
        } else {
            self.slice_at(x, y, sample)
        }
    }

    /// [`Renderer::scene_at`] decided at compile time: `MOTION` says whether the
    /// renderer has time slices. The colour's sampling functions take it as a
    /// parameter, chosen once per pixel or tile, so that without motion blur they
    /// are the code they were before it, not one more test per sample.
    #[inline(always)]
    fn scene_of<const MOTION: bool>(&self, x: u32, y: u32, sample: u32) -> &'a Scene {
        if MOTION {
            self.slice_at(x, y, sample)
        } else {
            self.scene
        }
    }

    /// The time slice of sub-pixel sample `sample` of pixel `(x, y)` (with motion
    /// blur only: `self.motion` is not empty).
    #[inline(never)]
    fn slice_at(&self, x: u32, y: u32, sample: u32) -> &'a Scene {
        let count = u32::try_from(self.motion.len()).unwrap_or(u32::MAX);
        let slice = time_slice(x, y, sample, self.image.aa, count);
        &self.motion[slice as usize]
    }

    /// The image settings.
    pub fn image(&self) -> ImageSettings {
        self.image
    }

    /// An empty film of the image's size.
    pub fn film(&self) -> Film {
        Film::new(self.image.width, self.image.height)
    }

    /// [`Renderer::film`], or the error of allocating it ([`Film::try_new`]).
    pub fn try_film(&self) -> Result<Film, std::collections::TryReserveError> {
        Film::try_new(self.image.width, self.image.height)
    }

    /// The linear colour of pixel `(x, y)`: the box average of `aa` x `aa` samples at
    /// the centres of an even grid of sub-pixels (at their top-left corners under
    /// [`Compat::Original`]). Depends on nothing but the coordinates, so tiles and
    /// threads cannot change it.
    ///
    /// With a thin-lens camera, sub-pixel sample `k = j aa + i` goes through the lens
    /// position [`lens_sample`]`(x, y, k, aa)`: the `aa²` samples of a pixel cover the
    /// `aa` x `aa` strata of the lens once each, in an order shuffled per pixel, all
    /// derived from the pixel's coordinates and the sample index alone.
    pub fn pixel(&self, x: u32, y: u32) -> [f32; 3] {
        self.pixel_with(x, y, &mut Vec::new())
    }

    /// [`Renderer::pixel`] with caller-provided working space for set operators, so
    /// that rendering many pixels allocates once. With adaptive supersampling this
    /// traces the probes of the pixel's neighbours too; [`Renderer::render_tile`]
    /// shares them between pixels.
    pub fn pixel_with(&self, x: u32, y: u32, scratch: &mut Vec<Hit>) -> [f32; 3] {
        if self.motion.is_empty() {
            self.pixel_in::<false>(x, y, scratch)
        } else {
            self.pixel_in::<true>(x, y, scratch)
        }
    }

    /// [`Renderer::pixel_with`], with or without time slices (`MOTION`).
    fn pixel_in<const MOTION: bool>(&self, x: u32, y: u32, scratch: &mut Vec<Hit>) -> [f32; 3] {
        let mut peak = 0.0;
        let Some(contrast) = self.image.contrast() else {
            return to_film(self.supersample::<MOTION>(x, y, None, &mut peak, scratch));
        };
        let probe = self.probe::<MOTION>(x, y, &mut peak, scratch);
        let refine = self.needs_refining(x, y, contrast, |wx, wy| {
            if (wx, wy) == (x, y) {
                probe
            } else {
                self.probe::<MOTION>(wx, wy, &mut peak, scratch)
            }
        });
        if refine {
            to_film(self.supersample::<MOTION>(x, y, Some(probe), &mut peak, scratch))
        } else {
            to_film(probe)
        }
    }

    /// The box average of the pixel's `aa` x `aa` samples; the probe sample's value
    /// is taken from `probe` if given (it is the same trace, summed in its place).
    /// `peak` rises to the largest component of a sample that counts towards
    /// [`Film::sample_peak`] (under [`Compat::Original`] only).
    fn supersample<const MOTION: bool>(
        &self,
        x: u32,
        y: u32,
        probe: Option<Rgb>,
        peak: &mut f32,
        scratch: &mut Vec<Hit>,
    ) -> Rgb {
        let aa = self.image.aa.max(1);
        let step = 1.0 / f64::from(aa);
        let (pi, pj) = probe_index(aa);
        let mut sum = Rgb::ZERO;
        for j in 0..aa {
            for i in 0..aa {
                sum += match probe {
                    Some(value) if (i, j) == (pi, pj) => value,
                    _ => self.sample::<MOTION>(x, y, i, j, peak, scratch),
                };
            }
        }
        match self.image.compat {
            Compat::Rt => sum * (step * step),
            // The original divides the sum by the patch size.
            Compat::Original => sum / f64::from(aa * aa),
        }
    }

    /// Sub-pixel sample `(i, j)` of pixel `(x, y)`: the light along the ray through
    /// the centre of sub-pixel `(i, j)` of the `aa` x `aa` grid, or under
    /// [`Compat::Original`] its repaired value ([`Renderer::original_sample`]).
    ///
    /// With a thin-lens camera, sub-pixel sample `k = j aa + i` goes through the lens
    /// position [`lens_sample`]`(x, y, k, aa)`.
    #[inline]
    fn sample<const MOTION: bool>(
        &self,
        x: u32,
        y: u32,
        i: u32,
        j: u32,
        peak: &mut f32,
        scratch: &mut Vec<Hit>,
    ) -> Rgb {
        let ImageSettings { aa, compat, .. } = self.image;
        let aa = aa.max(1);
        if compat == Compat::Original {
            let si = u64::from(x) * u64::from(aa) + u64::from(i);
            let sj = u64::from(y) * u64::from(aa) + u64::from(j);
            return self.original_sample::<MOTION>(si, sj, peak, scratch);
        }
        let ray = self.rt_ray(x, y, i, j);
        let k = j * aa + i;
        self.scene_of::<MOTION>(x, y, k)
            .trace_seeded(&ray, sample_seed(x, y, k), scratch)
    }

    /// The camera ray of sub-pixel sample `(i, j)` of pixel `(x, y)` by rt's rules:
    /// through the sub-pixel's centre (and lens position [`lens_sample`]`(x, y, j aa
    /// + i, aa)` with an aperture).
    #[inline]
    fn rt_ray(&self, x: u32, y: u32, i: u32, j: u32) -> Ray {
        let aa = self.image.aa.max(1);
        let step = 1.0 / f64::from(aa);
        let fy = f64::from(y) + (f64::from(j) + 0.5) * step;
        let fx = f64::from(x) + (f64::from(i) + 0.5) * step;
        if self.scene.camera.has_aperture() {
            let uv = lens_sample(x, y, j * aa + i, aa);
            self.rays.ray_through_lens(fx, fy, uv)
        } else {
            self.rays.ray(fx, fy)
        }
    }

    /// The camera ray of sub-pixel sample `(i, j)` of pixel `(x, y)` by the image's
    /// rules ([`Compat::Original`]'s corner samples or rt's centred ones).
    fn camera_ray(&self, x: u32, y: u32, i: u32, j: u32) -> Ray {
        let aa = self.image.aa.max(1);
        match self.image.compat {
            Compat::Rt => self.rt_ray(x, y, i, j),
            Compat::Original => self.original_ray(
                u64::from(x) * u64::from(aa) + u64::from(i),
                u64::from(y) * u64::from(aa) + u64::from(j),
            ),
        }
    }

    /// Sample `(si, sj)` of the large image of `width aa` x `height aa` samples under
    /// [`Compat::Original`]: its light if it is not ambiguous (and then `peak` rises
    /// to its largest component), else the mean of the non-ambiguous samples among
    /// its 3 x 3 neighbours in the large image, black if there are none (the
    /// original's `ResolveAmbiguousPixel`). A neighbour is traced again here, in
    /// whatever pixel or tile it lies: a sample is a function of its coordinates, so
    /// the repair does not depend on the tiling, and ambiguous samples are rare
    /// enough (93 of 360,000 in the kaleidoscope) that the extra traces cost nothing
    /// measurable.
    #[inline(never)]
    fn original_sample<const MOTION: bool>(
        &self,
        si: u64,
        sj: u64,
        peak: &mut f32,
        scratch: &mut Vec<Hit>,
    ) -> Rgb {
        if let Some(colour) = self.original_trace::<MOTION>(si, sj, scratch) {
            *peak = peak.max(colour.max_element() as f32);
            return colour;
        }
        let aa = u64::from(self.image.aa.max(1));
        let (wide, high) = (
            u64::from(self.image.width) * aa,
            u64::from(self.image.height) * aa,
        );
        let mut sum = Rgb::ZERO;
        let mut found = 0u32;
        // The original's order: columns outer, rows inner.
        for ni in si.saturating_sub(1)..=(si + 1).min(wide - 1) {
            for nj in sj.saturating_sub(1)..=(sj + 1).min(high - 1) {
                if (ni, nj) == (si, sj) {
                    continue;
                }
                if let Some(colour) = self.original_trace::<MOTION>(ni, nj, scratch) {
                    sum += colour;
                    found += 1;
                }
            }
        }
        if found > 0 {
            sum / f64::from(found)
        } else {
            Rgb::ZERO
        }
    }

    /// The light of sample `(si, sj)` of the large image by the original's camera
    /// and recursion ([`Scene::trace_original`]), `None` if it is ambiguous. With
    /// motion blur, in the time slice of the sample's own pixel and sub-pixel.
    #[inline(always)]
    fn original_trace<const MOTION: bool>(
        &self,
        si: u64,
        sj: u64,
        scratch: &mut Vec<Hit>,
    ) -> Option<Rgb> {
        let ray = self.original_ray(si, sj);
        let scene = if MOTION {
            self.original_slice(si, sj)
        } else {
            self.scene
        };
        // The large image's sample coordinates fit `u32` for any image the film can
        // hold; wrapping would only repeat a rough pattern.
        scene.trace_original_seeded(&ray, sample_seed(si as u32, sj as u32, 0), scratch)
    }

    /// The time slice of sample `(si, sj)` of the large image under
    /// [`Compat::Original`]: that of its pixel and sub-pixel (with motion blur only).
    #[inline(never)]
    fn original_slice(&self, si: u64, sj: u64) -> &'a Scene {
        let aa = self.image.aa.max(1);
        let big = u64::from(aa);
        // Pixel and sub-pixel of the sample (in range: `si < width aa`).
        let (x, i) = ((si / big) as u32, (si % big) as u32);
        let (y, j) = ((sj / big) as u32, (sj % big) as u32);
        self.slice_at(x, y, j * aa + i)
    }

    /// The camera ray of sample `(si, sj)` of the large image under
    /// [`Compat::Original`]: through its corner (and a lens position with an
    /// aperture).
    // Always inlined: it is on every sample of the original's path, and two copies
    // of that path (with and without motion blur) made it look too large to inline.
    #[inline(always)]
    fn original_ray(&self, si: u64, sj: u64) -> Ray {
        let aa = self.image.aa.max(1);
        if self.scene.camera.has_aperture() {
            let step = f64::from(aa);
            let big = u64::from(aa);
            // Pixel and sub-pixel of the sample (in range: `si < width aa`).
            let (x, i) = ((si / big) as u32, (si % big) as u32);
            let (y, j) = ((sj / big) as u32, (sj % big) as u32);
            let uv = lens_sample(x, y, j * aa + i, aa);
            self.rays
                .ray_through_lens(si as f64 / step, sj as f64 / step, uv)
        } else {
            self.rays.corner_ray(si, sj, aa)
        }
    }

    /// True if the probes of pixel `(x, y)` and its neighbours within the image
    /// (`probe_at` gives them) exceed Mitchell's contrast `contrast` in some channel.
    fn needs_refining(
        &self,
        x: u32,
        y: u32,
        contrast: f64,
        mut probe_at: impl FnMut(u32, u32) -> Rgb,
    ) -> bool {
        let mut window = Window::default();
        for wy in y.saturating_sub(1)..(y + 2).min(self.image.height) {
            for wx in x.saturating_sub(1)..(x + 2).min(self.image.width) {
                window.add(probe_at(wx, wy));
            }
        }
        window.exceeds(contrast)
    }

    /// The probe of pixel `(x, y)`: its sample nearest the centre.
    fn probe<const MOTION: bool>(
        &self,
        x: u32,
        y: u32,
        peak: &mut f32,
        scratch: &mut Vec<Hit>,
    ) -> Rgb {
        let (i, j) = probe_index(self.image.aa.max(1));
        self.sample::<MOTION>(x, y, i, j, peak, scratch)
    }

    /// Renders `tile` into `out`, row-major within the tile, and reports the number
    /// of camera samples traced (fewer than the tile's share of
    /// [`Renderer::sample_count`] with adaptive supersampling) and, under
    /// [`Compat::Original`], the tile's sample peak (see [`TileReport`]).
    ///
    /// # Panics
    /// If `out` does not hold exactly `tile.len()` pixels.
    pub fn render_tile(&self, tile: Tile, out: &mut [[f32; 3]]) -> TileReport {
        assert_eq!(out.len(), tile.len(), "the buffer must be the tile's size");
        if self.motion.is_empty() {
            self.render_tile_in::<false>(tile, out)
        } else {
            self.render_tile_in::<true>(tile, out)
        }
    }

    /// [`Renderer::render_tile`], with or without time slices (`MOTION`).
    fn render_tile_in<const MOTION: bool>(&self, tile: Tile, out: &mut [[f32; 3]]) -> TileReport {
        let mut scratch = Vec::new();
        let mut peak = 0.0f32;
        let report = |samples: u64, peak: f32| TileReport {
            samples,
            sample_peak: (self.image.compat == Compat::Original).then_some(peak),
        };
        let Some(contrast) = self.image.contrast() else {
            let coords = (tile.y..tile.y + tile.height)
                .flat_map(|y| (tile.x..tile.x + tile.width).map(move |x| (x, y)));
            for (slot, (x, y)) in out.iter_mut().zip(coords) {
                *slot = to_film(self.supersample::<MOTION>(x, y, None, &mut peak, &mut scratch));
            }
            let aa = u64::from(self.image.aa.max(1));
            return report(tile.len() as u64 * aa * aa, peak);
        };
        // The probes of the tile and of a border of one pixel around it (within the
        // image), row-major. A border probe is a probe of another tile's pixel, which
        // that tile counts towards its peak too: the largest over the tiles is the
        // same.
        let x0 = tile.x.saturating_sub(1);
        let y0 = tile.y.saturating_sub(1);
        let x1 = (tile.x + tile.width + 1).min(self.image.width);
        let y1 = (tile.y + tile.height + 1).min(self.image.height);
        let pw = (x1 - x0) as usize;
        let probes: Vec<Rgb> = (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .map(|(x, y)| self.probe::<MOTION>(x, y, &mut peak, &mut scratch))
            .collect();
        let at = |x: u32, y: u32| probes[(y - y0) as usize * pw + (x - x0) as usize];
        let mut traced = probes.len() as u64;
        let extra = u64::from(self.image.aa.max(1)).pow(2) - 1;
        for (k, slot) in out.iter_mut().enumerate() {
            let x = tile.x + (k as u32 % tile.width);
            let y = tile.y + (k as u32 / tile.width);
            let probe = at(x, y);
            *slot = if self.needs_refining(x, y, contrast, at) {
                traced += extra;
                to_film(self.supersample::<MOTION>(x, y, Some(probe), &mut peak, &mut scratch))
            } else {
                to_film(probe)
            };
        }
        report(traced, peak)
    }

    /// The passes of `tile`'s pixels ([`crate::passes`]) into `out`, row-major within
    /// the tile: each pixel's `aa²` camera rays (the colour's own, whatever
    /// [`ImageSettings::adaptive`] says) traced to their first surface. Like the
    /// colour, a pixel's passes depend on its coordinates alone.
    ///
    /// # Panics
    /// If `out` does not hold exactly `tile.len()` pixels.
    pub fn render_passes(&self, tile: Tile, out: &mut [PassPixel]) {
        assert_eq!(out.len(), tile.len(), "the buffer must be the tile's size");
        let mut scratch = Vec::new();
        let aa = self.image.aa.max(1);
        let probe_at = probe_index(aa);
        let coords = (tile.y..tile.y + tile.height)
            .flat_map(|y| (tile.x..tile.x + tile.width).map(move |x| (x, y)));
        for (slot, (x, y)) in out.iter_mut().zip(coords) {
            let mut sum = PassSum::default();
            let mut probe = None;
            for j in 0..aa {
                for i in 0..aa {
                    let ray = self.camera_ray(x, y, i, j);
                    let scene = self.scene_at(x, y, j * aa + i);
                    let surface = scene.first_surface(&ray, &mut scratch);
                    // A ray that escapes takes the sky's colour (or the background)
                    // as its albedo.
                    let background = match surface {
                        Some(_) => Rgb::ZERO,
                        None => scene.escaped(ray.dir),
                    };
                    sum.add(surface.as_ref(), background);
                    if (i, j) == probe_at {
                        probe = surface;
                    }
                }
            }
            *slot = sum.finish(probe.as_ref());
        }
    }

    /// Renders the whole film on the calling thread.
    pub fn render(&self) -> Film {
        let mut film = self.film();
        let tile = Tile {
            x: 0,
            y: 0,
            width: self.image.width,
            height: self.image.height,
        };
        let report = self.render_tile(tile, film.pixels_mut());
        film.set_sample_peak(report.sample_peak);
        film
    }

    /// The number of camera samples in the whole image with full supersampling (an
    /// upper bound with adaptive supersampling: see [`Renderer::render_tile`]).
    pub fn sample_count(&self) -> u64 {
        let aa = u64::from(self.image.aa.max(1));
        u64::from(self.image.width) * u64::from(self.image.height) * aa * aa
    }
}

/// What rendering a tile reports besides its pixels ([`Renderer::render_tile`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TileReport {
    /// The number of camera samples traced.
    pub samples: u64,
    /// Under [`Compat::Original`], the largest R, G or B of the non-ambiguous samples
    /// traced for the tile's pixels (0 if there are none; with adaptive
    /// supersampling, of the samples traced); `None` under [`Compat::Rt`]. The
    /// largest over the tiles of an image is its [`Film::sample_peak`], whatever the
    /// tiling.
    pub sample_peak: Option<f32>,
}

impl TileReport {
    /// The report of two tiles together: samples summed, the larger peak.
    pub fn merge(self, other: TileReport) -> TileReport {
        let sample_peak = match (self.sample_peak, other.sample_peak) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
        TileReport {
            samples: self.samples + other.samples,
            sample_peak,
        }
    }
}

/// The sub-pixel sample nearest the pixel's centre, as `(i, j)`.
fn probe_index(aa: u32) -> (u32, u32) {
    (aa / 2, aa / 2)
}

/// The film stores f32 by design; shading stays in f64 until here.
fn to_film(c: Rgb) -> [f32; 3] {
    [c.x as f32, c.y as f32, c.z as f32]
}

/// The per-channel range of the probes around a pixel.
struct Window {
    min: Rgb,
    max: Rgb,
}

impl Default for Window {
    fn default() -> Self {
        Self {
            min: Rgb::splat(f64::INFINITY),
            max: Rgb::splat(f64::NEG_INFINITY),
        }
    }
}

impl Window {
    fn add(&mut self, c: Rgb) {
        self.min = self.min.min(c);
        self.max = self.max.max(c);
    }

    /// True if Mitchell's contrast `(max - min) / (max + min)` exceeds `contrast` in
    /// some channel (colours are never negative; an all-black channel has none).
    fn exceeds(&self, contrast: f64) -> bool {
        let spread = self.max - self.min;
        let level = self.max + self.min;
        (0..3).any(|c| spread[c] > contrast * level[c])
    }
}
