//! rt-geom's integration tests, one binary: each file below is a module of it, so
//! the shared property checks (`common`) and the crate's generic code are compiled
//! once, not once a file (`autotests = false` in the manifest).

mod common;

mod cone;
mod csg;
mod cuboid;
mod cylinder;
mod departure;
mod mesh;
mod packets;
mod plane;
mod polyhedra;
mod ring;
mod sphere;
mod spheroid;
mod torus;
mod uvs;
mod watertight;
