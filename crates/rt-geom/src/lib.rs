//! Geometry for the rt ray tracer: shapes, intersection records, transforms, and the
//! aggregate that finds the closest surface along a ray.
//!
//! This crate knows nothing of colour. Each leaf solid carries an opaque `u32`
//! [`SurfaceTag`] that the caller assigns (rt-optics uses it as a material index) and
//! every [`Hit`] reports it back.
//!
//! Conventions shared by every shape:
//! - A ray is `origin + t * dir` with `dir` of any non-zero length; only hits with
//!   `t_min < t < t_max` count.
//! - Normals are unit length and point *out of* the solid; [`Hit::entering`] says
//!   whether the ray crosses into the solid there.
//! - A hit reports where it is twice: in world space ([`Hit::point`], [`Hit::normal`])
//!   and in its leaf solid's own space, before any transform ([`Hit::local`],
//!   [`Hit::local_normal`]), which is where textures are painted.
//! - Hit-finding is two-stage where it pays: a cheap test returns `t`, the normal is
//!   computed only for a hit that beats the best so far (pbrt-v4's design).
//!
//! ```
//! use rt_geom::{Aggregate, Cuboid, SetOp, Shape, Solid, Sphere};
//! use rt_math::{DVec3, Ray};
//!
//! // A cube with a ball bitten out of its +z face, and a ray down the z axis.
//! let cube = Solid::leaf(Shape::Cuboid(Cuboid::from_corners(DVec3::splat(-1.0), DVec3::ONE)), 1);
//! let ball = Solid::leaf(Shape::Sphere(Sphere::new(DVec3::new(0.0, 0.0, 1.0), 0.5)), 2);
//! let bitten = Solid::csg(SetOp::Difference, cube, ball);
//! let scene = Aggregate::new(vec![bitten]);
//! let ray = Ray::new(DVec3::new(0.0, 0.0, 5.0), DVec3::NEG_Z);
//! let hit = scene.closest_hit(&ray, 0.0, f64::INFINITY, &mut Vec::new()).unwrap();
//! // The ray enters at the bottom of the bite, on the ball's surface (tag 2).
//! assert!((hit.t - 4.5).abs() < 1e-12);
//! assert_eq!(hit.tag, 2);
//! assert!(hit.entering);
//! ```
// `unsafe` is denied everywhere but in `accel/simd.rs`, which runs the traversal
// compiled for the CPU's instruction set once it has checked that the CPU has it, and
// gives the prefetch hint.
#![deny(unsafe_code)]

pub mod aabb;
mod accel;
pub mod aggregate;
pub mod csg;
pub mod hit;
pub mod mesh;
pub mod shape;
pub mod shapes;
pub mod solid;
pub mod transform;

pub use shapes::{cone, cuboid, cylinder, plane, ring, sphere, spheroid, torus};

pub use aabb::Aabb;
pub use aggregate::{Aggregate, Departure};
pub use cone::Cone;
pub use csg::{Csg, SetOp};
pub use cuboid::Cuboid;
pub use cylinder::Cylinder;
pub use hit::{Hit, NO_PRIM, NO_SOLID, SurfaceTag, offset_ray_origin};
pub use mesh::{Mesh, MeshBuilder, MeshError};
pub use plane::Plane;
pub use ring::Ring;
pub use shape::Shape;
pub use solid::{Escape, Group, Solid};
pub use sphere::Sphere;
pub use spheroid::Spheroid;
pub use torus::Torus;
pub use transform::Transform;
