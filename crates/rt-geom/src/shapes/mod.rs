//! The analytic shapes, one file each; [`crate::Shape`] is their closed enum. Each is
//! also reachable at the crate's root (`rt_geom::sphere`, `rt_geom::Sphere`, ...).

pub mod cone;
pub mod cuboid;
pub mod cylinder;
pub mod plane;
pub mod ring;
pub mod sphere;
pub mod spheroid;
pub mod torus;
