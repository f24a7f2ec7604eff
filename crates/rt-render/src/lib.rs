//! Rendering as a library: the parallel, deterministic render driver of the rt ray
//! tracer and the image files it writes.
//!
//! - [`render`] and [`render_region`] render a [`rt_optics::Renderer`]'s image, or
//!   any rectangle of it, on a rayon pool of any size: the bits are the same for any
//!   thread count and any split into regions, because every pixel depends on its
//!   coordinates alone.
//! - [`write_image`] and [`write_encoded`] encode PNG (8-bit, tone-mapped; our own
//!   parallel zlib writer, the same bytes at any thread count) and OpenEXR (linear
//!   f32, with passes and a record of what the image is) and store them atomically
//!   ([`atomic`]): a failed or killed write never leaves a truncated file.
//! - [`exr`] and [`merge_parts`]: EXR parts of one image (tiles rendered anywhere)
//!   checked and put back together into exactly the bits of a whole render.
//!
//! ```
//! use rt_geom::{Aggregate, Shape, Solid, Sphere};
//! use rt_math::DVec3;
//! use rt_optics::{Camera, ImageSettings, Light, Material, Renderer, Scene, TraceOptions};
//!
//! let ball = Solid::leaf(Shape::Sphere(Sphere::new(DVec3::new(0.0, 0.0, -5.0), 1.0)), 0);
//! let scene = Scene {
//!     geometry: Aggregate::new(vec![ball]),
//!     materials: vec![Material::matte(DVec3::new(0.8, 0.3, 0.2))],
//!     lights: vec![Light::Point {
//!         position: DVec3::new(5.0, 5.0, 0.0),
//!         colour: DVec3::ONE,
//!     }]
//!     .into(),
//!     background: DVec3::ZERO,
//!     environment: None,
//!     camera: Camera::Zoom { zoom: 1.0 },
//!     options: TraceOptions::default(),
//! };
//! let renderer = Renderer::new(&scene, ImageSettings::new(32, 24, 2));
//! let rendered = rt_render::render(&renderer, 2)?;
//! assert_eq!(rendered.film.width(), 32);
//! // The same bits on one thread.
//! assert_eq!(rt_render::render(&renderer, 1)?.film, rendered.film);
//! # Ok::<(), rt_render::RenderError>(())
//! ```
#![forbid(unsafe_code)]

pub mod atomic;
mod driver;
pub mod exr;
mod merge;
mod png;
mod write;

pub use driver::{MAX_FILM_PIXELS, Progress, RenderError, Rendered, render, render_region};
pub use exr::{ImageInfo, Pass};
pub use merge::{MAX_PARTS, MergeError, MergeErrorKind, Merged, merge_parts};
pub use write::{
    Destination, Encoded, OutputFormat, PngCompression, WriteError, check_folder,
    is_complete_image, png_bytes, write_encoded, write_image,
};

/// Part `k` of `n` of `0..total` cut as evenly as can be: `[k total / n, (k + 1)
/// total / n)`. The parts cover the range once, in order, and differ in length by at
/// most one. Tile `k` of `n` of an image is its rows `share(height, k, n)`.
pub fn share(total: u64, k: u32, n: u32) -> (u64, u64) {
    let (k, n) = (u128::from(k), u128::from(n.max(1)));
    let total = u128::from(total);
    ((k * total / n) as u64, ((k + 1) * total / n) as u64)
}
