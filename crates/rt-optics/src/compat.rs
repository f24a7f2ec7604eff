//! Whose rules form the image: rt's own, or the original program's, bit for bit where
//! the two differ, so that its demos come out as it drew them.
//!
//! The rules were read from the original's source (Don Cross, "Fun with ray
//! tracing", 2013: `scene.cpp` `SaveImage`, `TraceRay`, `CalculateLighting`,
//! `PickClosestIntersection`, `ResolveAmbiguousPixel`; `imager.h`
//! `ConvertPixelValue`). They are listed once here; the renderer
//! ([`crate::Renderer`]), the recursion ([`crate::Scene::trace_original`]), the camera
//! ([`crate::Camera::corner_ray`]) and the tone map ([`crate::ToneMap::OriginalNormalize`])
//! each implement their part.

/// The tie tolerance of the original program: two crossings of a ray whose squared
/// distances from its origin differ by less than this are equally close (its
/// `EPSILON`).
pub const TIE_TOLERANCE: f64 = 1e-6;

/// Whose rules turn a scene into an image.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Compat {
    /// rt's own: each sample at the centre of its sub-pixel, every ray's closest hit
    /// taken as it is, the recursion of [`crate::scene`]'s module docs, tone maps that
    /// round.
    #[default]
    Rt,
    /// The original program's, to reproduce its demos' images to within rounding:
    ///
    /// 1. **Sample positions.** It traces one large image of `W aa` x `H aa` samples;
    ///    sample `(i, j)` (from the left, from the top) looks along
    ///    `((i - W aa / 2) / Z, (H aa / 2 - j) / Z, -1)` with `Z = aa zoom min(W, H)`.
    ///    So a sample sits at the *top-left corner* of its sub-pixel, half a sample
    ///    up and left of rt's, and the middle column has `x = 0` exactly
    ///    ([`crate::Camera::corner_ray`]).
    /// 2. **Ties.** A closest hit is *ambiguous* when another crossing of the ray lies
    ///    within [`TIE_TOLERANCE`] of it in squared distance; one anywhere in a
    ///    sample's recursion makes the whole sample ambiguous. After tracing, an
    ///    ambiguous sample becomes the mean of the non-ambiguous samples among its
    ///    3 x 3 neighbours in the large image (black if there are none). The
    ///    renderer traces a neighbour that lies in another pixel or tile when it
    ///    needs it, so the result does not depend on the tiling.
    /// 3. **Recursion.** Its depth limit counts shaded levels: a camera ray's hit is
    ///    level 1, and surfaces are shaded at levels up to `max_depth` (rt shades one
    ///    more, at depths `0..=max_depth`). The closest hit of a ray one level past
    ///    the limit, and of a refracted ray too dim to follow, is still sought (it can
    ///    be a tie, and a miss brings its sliver of background); a dim reflected ray
    ///    is not traced. Every matte term is gathered, however faint (rt drops one
    ///    below `min_intensity`).
    /// 4. **Tone map** ([`crate::ToneMap::OriginalNormalize`]): the maximum is the
    ///    largest R, G or B of any *sample*, before the `aa` x `aa` average (rt's
    ///    `normalize` takes the largest pixel), and `255 v / max` is truncated (rt
    ///    rounds).
    ///
    /// What is left different is rounding in the geometry (rt's own intersection
    /// code and spawn offsets) and the test point that finds the medium past a
    /// surface: a few pixels by one level.
    Original,
}
