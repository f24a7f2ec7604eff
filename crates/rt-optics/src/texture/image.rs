//! Image textures: decoded texels, the maps from a surface point to texture
//! coordinates `(u, v)`, and bilinear lookup with wrapping. No decoding here: the
//! scene reader turns PNG or JPEG into linear texels.

use crate::Rgb;
use rt_math::{DVec2, DVec3};
use std::f64::consts::{PI, TAU};
use std::fmt;
use std::sync::Arc;

/// A decoded image: `width x height` linear RGB texels, row by row from the top row,
/// shared by [`Arc`] so that many materials can use one image.
#[derive(Clone, PartialEq)]
pub struct Texels {
    width: u32,
    height: u32,
    data: Arc<[[f32; 3]]>,
}

impl fmt::Debug for Texels {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // The texels themselves would drown any message they appear in.
        f.debug_struct("Texels")
            .field("width", &self.width)
            .field("height", &self.height)
            .finish_non_exhaustive()
    }
}

impl Texels {
    /// The image of `data`, `width x height` texels row by row from the top, in linear
    /// RGB; `None` unless both sides are at least 1 and `data` holds exactly
    /// `width * height` texels.
    pub fn new(width: u32, height: u32, data: impl Into<Arc<[[f32; 3]]>>) -> Option<Self> {
        let data = data.into();
        let count = u64::from(width) * u64::from(height);
        (width > 0 && height > 0 && data.len() as u64 == count).then_some(Self {
            width,
            height,
            data,
        })
    }

    /// The width in texels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// The height in texels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The texels, row by row from the top.
    pub fn data(&self) -> &[[f32; 3]] {
        &self.data
    }

    /// The texel in column `x` (from the left) and row `y` (from the top).
    #[inline]
    pub fn texel(&self, x: u32, y: u32) -> Rgb {
        let [r, g, b] = self.data[y as usize * self.width as usize + x as usize];
        Rgb::new(f64::from(r), f64::from(g), f64::from(b))
    }

    /// The bilinearly filtered colour at texture coordinates `(u, v)`: `u` runs from
    /// the left edge (0) to the right (1), `v` from the bottom edge (0) to the top (1),
    /// as OBJ and OpenGL texture coordinates do. Texel `(x, y)` is centred at
    /// `u = (x + 1/2) / width`, `v = 1 - (y + 1/2) / height`, and between centres the
    /// four nearest texels are blended by distance (pbrt-v4, `Image::Bilerp`). The
    /// image repeats in `u` and, if `repeat_v`, in `v`; otherwise rows beyond the top
    /// and bottom edges are the edge rows (a clamp). Non-finite coordinates read as 0.
    pub fn bilinear(&self, u: f64, v: f64, repeat_v: bool) -> Rgb {
        let finite = |c: f64| if c.is_finite() { c } else { 0.0 };
        let x = finite(u) * f64::from(self.width) - 0.5;
        let y = (1.0 - finite(v)) * f64::from(self.height) - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let column = |i: i64| i.rem_euclid(i64::from(self.width)) as u32;
        let last_row = i64::from(self.height) - 1;
        let row = |j: i64| {
            if repeat_v {
                j.rem_euclid(i64::from(self.height)) as u32
            } else {
                j.clamp(0, last_row) as u32
            }
        };
        let (xa, xb) = (column(x0), column(x0.saturating_add(1)));
        let (ya, yb) = (row(y0), row(y0.saturating_add(1)));
        let top = (1.0 - fx) * self.texel(xa, ya) + fx * self.texel(xb, ya);
        let bottom = (1.0 - fx) * self.texel(xa, yb) + fx * self.texel(xb, yb);
        (1.0 - fy) * top + fy * bottom
    }
}

/// How a surface point (in the solid's own space) gets its texture coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum UvMapping {
    /// Projection onto a plane: `u = (p - origin) . u_axis`, `v = (p - origin) .
    /// v_axis` (pbrt-v4's `PlanarMapping`). One copy of the image spans `1 / |u_axis|`
    /// along `u_axis` and `1 / |v_axis|` along `v_axis`, its bottom-left corner at
    /// `origin`, repeating beyond; see [`UvMapping::planar`]. For planes, and any flat
    /// face.
    Planar {
        /// Where `(u, v) = (0, 0)`, the image's bottom-left corner.
        origin: DVec3,
        /// The gradient of `u`.
        u_axis: DVec3,
        /// The gradient of `v`.
        v_axis: DVec3,
    },
    /// Longitude and latitude about `center`, the pole along `+z` (the axis of the
    /// crate's spheroids, cylinders and tori): for `d = p - center`,
    /// `u = φ / 2π` for the longitude `φ = atan2(d.y, d.x)` taken in `[0, 2π)` (`u = 0`
    /// on the meridian towards `+x`, growing towards `+y`) and `v = 1 - θ / π` with `θ` the angle from `+z`, so the
    /// image's top row is the north pole. The equirectangular (plate carrée) map of
    /// planet and sky images. The longitude repeats; the latitude is clamped at the
    /// poles.
    Spherical {
        /// The centre of the directions.
        center: DVec3,
    },
    /// The texture coordinates a mesh gives its faces' corners, interpolated across
    /// each triangle ([`rt_geom::Mesh::uv_at`]), repeating beyond `0..1` both ways (the
    /// OBJ convention). Only a hit on a mesh with texture coordinates has them (see
    /// [`rt_geom::Aggregate::surface_uv`]); elsewhere the texture reads as white, so
    /// the material's plain colour shows.
    Mesh,
}

impl UvMapping {
    /// The planar map that lays one copy of the image on the parallelogram with corner
    /// `origin` and edges `width` (along the image's rows, left to right) and `height`
    /// (bottom to top). The edges should be perpendicular, and non-zero; each
    /// coordinate is the projection on its own edge.
    pub fn planar(origin: DVec3, width: DVec3, height: DVec3) -> Self {
        UvMapping::Planar {
            origin,
            u_axis: width / width.length_squared(),
            v_axis: height / height.length_squared(),
        }
    }

    /// The texture coordinates of a point, for the projections; `None` for
    /// [`UvMapping::Mesh`], whose coordinates come from the mesh.
    #[inline]
    pub fn uv(&self, local: DVec3) -> Option<DVec2> {
        Some(match *self {
            UvMapping::Planar {
                origin,
                u_axis,
                v_axis,
            } => {
                let d = local - origin;
                DVec2::new(d.dot(u_axis), d.dot(v_axis))
            }
            UvMapping::Spherical { center } => {
                let d = local - center;
                let phi = d.y.atan2(d.x);
                let phi = if phi < 0.0 { phi + TAU } else { phi };
                // atan2 keeps the polar angle precise near the poles, where acos of
                // `z / |d|` would not.
                let theta = d.x.hypot(d.y).atan2(d.z);
                DVec2::new(phi / TAU, 1.0 - theta / PI)
            }
            UvMapping::Mesh => return None,
        })
    }

    /// True if the image repeats along `v` (false where `v` ends at poles).
    fn repeats_v(&self) -> bool {
        !matches!(self, UvMapping::Spherical { .. })
    }
}

/// An image on a surface: the texels and how the surface maps onto them.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageTexture {
    /// The image.
    pub texels: Texels,
    /// From surface points to texture coordinates.
    pub mapping: UvMapping,
}

impl ImageTexture {
    /// The filtered image colour at a surface point (see [`Texels::bilinear`]), by a
    /// projection; white for [`UvMapping::Mesh`] (see [`ImageTexture::colour_at_uv`]).
    #[inline]
    pub fn colour_at(&self, local: DVec3) -> Rgb {
        self.colour_at_uv(local, None)
    }

    /// The filtered image colour at a surface point `local` whose mesh gives it the
    /// texture coordinates `mesh_uv`: those for [`UvMapping::Mesh`] (white where there
    /// are none), the projection of `local` for the other mappings.
    #[inline]
    pub fn colour_at_uv(&self, local: DVec3, mesh_uv: Option<DVec2>) -> Rgb {
        match self.mapping.uv(local).or(mesh_uv) {
            Some(uv) => self.texels.bilinear(uv.x, uv.y, self.mapping.repeats_v()),
            None => Rgb::ONE,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lookups_stay_in_the_image_for_any_coordinates() {
        let one = Texels::new(1, 1, vec![[0.25, 0.5, 1.0]]).unwrap();
        let two = Texels::new(2, 1, vec![[0.0; 3], [1.0; 3]]).unwrap();
        for c in [0.0, -1e-20, 1e-300, 1.0, -7.5, 1e300, -1e300, f64::INFINITY] {
            for repeat in [true, false] {
                assert_eq!(one.bilinear(c, -c, repeat), Rgb::new(0.25, 0.5, 1.0));
                let v = two.bilinear(c, c, repeat);
                assert!(
                    v.cmpge(Rgb::ZERO).all() && v.cmple(Rgb::ONE).all(),
                    "{c}: {v}"
                );
            }
        }
    }

    #[test]
    fn planar_spans_one_copy_on_its_edges() {
        let m = UvMapping::planar(DVec3::new(1.0, 2.0, 3.0), 4.0 * DVec3::Z, 0.5 * DVec3::X);
        assert_eq!(m.uv(DVec3::new(1.0, 2.0, 3.0)), Some(DVec2::ZERO));
        assert_eq!(m.uv(DVec3::new(1.5, 9.0, 7.0)), Some(DVec2::ONE));
    }
}
