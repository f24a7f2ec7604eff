//! Textures: surface colours that vary over a solid, looked up where a hit lies in
//! its leaf solid's own space ([`Hit::local`], [`Hit::local_normal`]), so a pattern
//! moves, turns and scales with its solid. A closed set, dispatched by `match`; no IO
//! (image texels arrive decoded, in linear RGB).
//!
//! A [`crate::Material`] uses a texture for its matte colour and, optionally, its
//! gloss colour: the colour at a hit is the material's colour times the texture's
//! (see [`crate::Material::matte_texture`]).

mod chess;
mod image;

pub use chess::ChessBoard;
pub use image::{ImageTexture, Texels, UvMapping};

use crate::Rgb;
use rt_geom::Hit;
use rt_math::{DVec2, DVec3};

/// A texture. See the module docs.
#[derive(Clone, Debug, PartialEq)]
pub enum Texture {
    /// The original program's chess board: 8 x 8 squares on a top face, a border
    /// colour everywhere else. See [`ChessBoard`].
    Chess(ChessBoard),
    /// A checker in space: alternating cubes. See [`Checker3d`].
    Checker3d(Checker3d),
    /// An image, mapped onto the surface. See [`ImageTexture`].
    Image(ImageTexture),
}

impl Texture {
    /// The colour at a surface point `local` with outward unit normal `normal`, both
    /// in the leaf solid's own space.
    #[inline]
    pub fn colour_at(&self, local: DVec3, normal: DVec3) -> Rgb {
        match self {
            Texture::Chess(t) => t.colour_at(local, normal),
            Texture::Checker3d(t) => t.colour_at(local, normal),
            Texture::Image(t) => t.colour_at(local),
        }
    }

    /// The colour at a hit: [`Texture::colour_at`] its leaf-space point and normal,
    /// or, for an image mapped by mesh coordinates, at `mesh_uv`, the hit's texture
    /// coordinates on its mesh if it has them ([`rt_geom::Aggregate::surface_uv`]).
    #[inline]
    pub fn colour_at_hit(&self, hit: &Hit, mesh_uv: Option<DVec2>) -> Rgb {
        match self {
            Texture::Image(t) => t.colour_at_uv(hit.local, mesh_uv),
            _ => self.colour_at(hit.local, hit.local_normal),
        }
    }

    /// True if the texture is an image mapped by a mesh's texture coordinates
    /// ([`UvMapping::Mesh`]), so [`Texture::colour_at_hit`] needs them.
    #[inline]
    pub fn uses_mesh_uvs(&self) -> bool {
        matches!(
            self,
            Texture::Image(ImageTexture {
                mapping: UvMapping::Mesh,
                ..
            })
        )
    }
}

/// A coordinate axis of a solid's own space.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Axis {
    /// The x axis.
    X,
    /// The y axis.
    Y,
    /// The z axis (the original program's "up" for a chess board, cylinders and tori).
    #[default]
    Z,
}

impl Axis {
    /// The index of the axis (x 0, y 1, z 2).
    #[inline]
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// The two other axes' coordinates of `p`, in cyclic order (for Z: x, y; for X:
    /// y, z; for Y: z, x), so that they and this axis form a right-handed frame.
    #[inline]
    pub fn plane_coordinates(self, p: DVec3) -> (f64, f64) {
        match self {
            Axis::X => (p.y, p.z),
            Axis::Y => (p.z, p.x),
            Axis::Z => (p.x, p.y),
        }
    }
}

/// A 3D checker: space divided into cubes of side `size` aligned with the solid's
/// own axes, coloured `a` where `floor(x / size) + floor(y / size) + floor(z / size)`
/// is even (the cube `[0, size)³` among them) and `b` where it is odd. A solid cut
/// from it shows the pattern on every face, curved ones too.
///
/// A face lying exactly on a cube boundary (a box from `0` to `size`, say) would flip
/// between two cubes by the rounding of each hit point. So the point is first moved
/// `1e-6 size` against the outward normal, into the solid: a surface always takes the
/// colour of the cube just behind it, the same on every run, tile and transform
/// (rounding of a local hit point is some `1e-16` of its coordinates, far below the
/// step for any solid within `1e9` cubes of its origin). The step moves the pattern
/// by a millionth of a cube, which no image resolves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Checker3d {
    /// The side of a cube; positive and finite.
    pub size: f64,
    /// The colour of the even cubes.
    pub a: Rgb,
    /// The colour of the odd cubes.
    pub b: Rgb,
}

impl Checker3d {
    /// The fraction of a cube that a point is moved into the solid before its cube is
    /// found (see the type's docs).
    pub const INWARD_STEP: f64 = 1e-6;

    /// The colour at a point with outward unit normal `normal` (see the type's docs).
    #[inline]
    pub fn colour_at(&self, local: DVec3, normal: DVec3) -> Rgb {
        let p = local - (Self::INWARD_STEP * self.size) * normal;
        let q = p / self.size;
        // The common case in integers: the same parity as the sum below (three
        // floors under 2^50 add exactly in f64 too), without libm's `floor` and
        // `fmod`, which baseline x86-64 calls rather than inlines.
        if let (Some(x), Some(y), Some(z)) = (small_floor(q.x), small_floor(q.y), small_floor(q.z))
        {
            return if (x + y + z) & 1 == 0 { self.a } else { self.b };
        }
        let cell = q.floor();
        // Integers below 2^53 add exactly in f64, and parity survives the sum.
        let sum = cell.x + cell.y + cell.z;
        if sum.rem_euclid(2.0) == 0.0 {
            self.a
        } else {
            self.b
        }
    }
}

/// `x.floor()` as an integer where `|x| < 2^50` (`None` elsewhere, and for NaN): the
/// truncation, one less where truncating rounded up.
#[inline]
fn small_floor(x: f64) -> Option<i64> {
    const LIMIT: f64 = (1u64 << 50) as f64;
    if x.abs() < LIMIT {
        let t = x as i64;
        Some(if t as f64 > x { t - 1 } else { t })
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_floor_is_floor_below_its_limit() {
        for x in [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            2.999_999,
            -2.000_001,
            1e15,
            -1e15 - 0.5,
            1.125e15,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
        ] {
            assert_eq!(small_floor(x), Some(x.floor() as i64), "{x}");
        }
        for x in [2e15, -2e15, f64::INFINITY, f64::NAN] {
            assert_eq!(small_floor(x), None, "{x}");
        }
    }

    #[test]
    fn the_checker_s_integer_parity_is_the_float_one() {
        let t = Checker3d {
            size: 0.37,
            a: Rgb::X,
            b: Rgb::Y,
        };
        let float_parity = |p: DVec3, n: DVec3| {
            let q = (p - (Checker3d::INWARD_STEP * t.size) * n) / t.size;
            let c = q.floor();
            if (c.x + c.y + c.z).rem_euclid(2.0) == 0.0 {
                t.a
            } else {
                t.b
            }
        };
        let mut k = 0u32;
        for i in -40..40 {
            for j in -7..7 {
                k += 1;
                let p = DVec3::new(
                    f64::from(i) * 0.1234,
                    f64::from(j) * 0.37,
                    f64::from(k % 13) * -0.05,
                );
                let n = DVec3::new(0.0, 1.0, 0.0);
                assert_eq!(t.colour_at(p, n), float_parity(p, n), "{p}");
            }
        }
        // Far out, the float path: the same answer as before.
        let far = DVec3::new(1e300, -3.0, 0.2);
        assert_eq!(t.colour_at(far, DVec3::Y), float_parity(far, DVec3::Y));
    }

    #[test]
    fn plane_coordinates_make_a_right_handed_frame() {
        let unit = |i: usize| {
            let mut e = DVec3::ZERO;
            e[i] = 1.0;
            e
        };
        for axis in [Axis::X, Axis::Y, Axis::Z] {
            let i = axis.index();
            let (u, v) = (unit((i + 1) % 3), unit((i + 2) % 3));
            assert_eq!(axis.plane_coordinates(u), (1.0, 0.0));
            assert_eq!(axis.plane_coordinates(v), (0.0, 1.0));
            assert_eq!(u.cross(v), unit(i), "{axis:?}");
        }
    }

    #[test]
    fn checker_is_safe_on_any_input() {
        let c = Checker3d {
            size: 1.0,
            a: Rgb::X,
            b: Rgb::Y,
        };
        for p in [1e300, -1e300, f64::INFINITY, f64::NAN] {
            let colour = c.colour_at(DVec3::splat(p), DVec3::Z);
            assert!(colour == c.a || colour == c.b);
        }
    }
}
