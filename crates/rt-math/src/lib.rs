//! Vectors, rays and robust polynomial root solvers: the numeric floor every other rt
//! crate stands on. No geometry, no colour, no IO.
//!
//! All geometry is `f64`: the vector types are re-exported from [glam]'s `f64` family
//! so that every crate agrees on one `DVec3`.
//!
//! ```
//! use rt_math::roots::{solve_quadratic, solve_quartic};
//! use rt_math::{DVec3, Ray};
//!
//! // (x - 1)(x - 2)(x - 3)(x - 4): real roots, sorted.
//! let roots = solve_quartic(1.0, -10.0, 35.0, -50.0, 24.0);
//! assert_eq!(roots.len(), 4);
//! assert!((roots[0] - 1.0).abs() < 1e-12 && (roots[3] - 4.0).abs() < 1e-12);
//!
//! // Where a ray meets the unit sphere: |o + t d|² = 1.
//! let ray = Ray::new(DVec3::new(0.0, 0.0, 5.0), DVec3::NEG_Z);
//! let (o, d) = (ray.origin, ray.dir);
//! let t = solve_quadratic(d.dot(d), 2.0 * o.dot(d), o.dot(o) - 1.0);
//! assert_eq!(t.as_slice(), &[4.0, 6.0]);
//! assert_eq!(ray.at(t[0]), DVec3::new(0.0, 0.0, 1.0));
//! ```
#![forbid(unsafe_code)]

pub mod ray;
pub mod roots;

pub use glam::{BVec4A, DAffine3, DMat3, DMat4, DQuat, DVec2, DVec3, Vec3A, Vec4, dvec2, dvec3};
pub use ray::Ray;
pub use roots::{
    Roots, solve_cubic, solve_cubic_in, solve_quadratic, solve_quartic, solve_quartic_factored,
    solve_quartic_in,
};
