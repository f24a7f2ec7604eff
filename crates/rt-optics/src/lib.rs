//! Optics for the rt ray tracer: materials, lights, cameras, the sky
//! ([`Environment`]), the Whitted lighting recursion and the film it writes to. No IO: the film is handed to the caller, who
//! encodes and stores it.
//!
//! Colours are linear RGB in `f64` ([`Rgb`]) while shading; the [`Film`] stores `f32`.
//! Every pixel is computed from its coordinates alone (sample positions, lens
//! positions and area-light samples are fixed patterns, see [`sampling`]), so any
//! split of the image into tiles, and any number of threads, gives the same bits.
//!
//! ```
//! use rt_geom::{Shape, Sphere};
//! use rt_math::DVec3;
//! use rt_optics::{Camera, ImageSettings, Light, Material, Renderer, Rgb, SceneBuilder};
//!
//! let mut b = SceneBuilder::new();
//! b.material("red", Material::matte(Rgb::new(0.8, 0.2, 0.2)))?;
//! b.shape("ball", Shape::Sphere(Sphere::new(DVec3::new(0.0, 0.0, -5.0), 1.0)), "red")?;
//! b.object("ball")?;
//! b.light(Light::Point { position: DVec3::new(0.0, 5.0, 0.0), colour: Rgb::ONE });
//! b.camera(Camera::Zoom { zoom: 1.0 });
//! let scene = b.build();
//!
//! let renderer = Renderer::new(&scene, ImageSettings::new(16, 16, 2));
//! let film = renderer.render();
//! let [r, g, b] = film.pixel(8, 8);
//! assert!(r > g && g == b, "the ball's middle is red");
//! assert_eq!(film.pixel(0, 0), [0.0; 3], "the corner sees the black background");
//! # Ok::<(), rt_optics::BuildError>(())
//! ```
#![forbid(unsafe_code)]

pub mod builder;
pub mod camera;
pub mod compat;
pub mod environment;
pub mod film;
pub mod light;
pub mod material;
pub mod microfacet;
pub mod passes;
pub mod render;
pub mod sampling;
pub mod scene;
pub mod texture;
pub mod tonemap;

pub use builder::{BuildError, SceneBuilder};
pub use camera::{Camera, CameraRays, LookAt, ThinLens};
pub use compat::{Compat, TIE_TOLERANCE};
pub use environment::Environment;
pub use film::{Film, Tile};
pub use light::{Light, Lights};
pub use material::{Material, named_ior};
pub use passes::{NO_SOLID_ID, PassPixel, Surface};
pub use render::{ImageSettings, Renderer, TileReport};
pub use scene::{
    Bounce, MAX_RAYS, Refraction, Scene, ShadowRule, TraceOptions, fresnel_reflectance,
};
pub use texture::Texture;
pub use tonemap::{Rgb8Mapping, ToneMap};

/// A linear RGB colour or intensity; components are usually in `0..=1` but light
/// intensities may exceed 1.
pub type Rgb = rt_math::DVec3;
