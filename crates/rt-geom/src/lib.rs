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
