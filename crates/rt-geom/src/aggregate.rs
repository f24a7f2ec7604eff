//! The scene's top-level solids and the queries the tracer asks of them: closest hit,
//! any hit before a distance (shadow rays), containment.
//!
//! Bounded solids sit in a BVH over their boxes (the same conservative obvhs wrapper
//! meshes use, see `accel/bvh.rs`), so the cost of a ray grows with the log of the object
//! count; unbounded ones (planes, complements) are kept beside it and tested on every
//! ray. Scenes of a few solids skip the tree: a short list is faster to scan.

mod shadows;

pub use shadows::MAX_LIGHTS as MAX_CULLED_LIGHTS;

use crate::accel::bvh::{Bvh, BvhKind};
use crate::accel::simd::Baseline;
use crate::hit::NO_SOLID;
use crate::{Aabb, Escape, Hit, Shape, Solid, Sphere, SurfaceTag};
use rt_math::{DVec3, Ray};

/// Where a ray starts: on the surface of one of an aggregate's solids (a shadow,
/// reflected or refracted ray), or anywhere. A ray that leaves a solid it can never
/// meet again (see [`Solid::escape`]) does not test that solid: a shadow ray from a
/// sphere towards a light skips the sphere. The answer is the same (that is what
/// never meeting it again means), for one test less.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Departure {
    solid: u32,
    outward: bool,
}

impl Departure {
    /// A ray from anywhere: every solid is tested.
    pub const ANYWHERE: Departure = Departure {
        solid: NO_SOLID,
        outward: false,
    };

    /// A ray leaving `hit`'s surface in direction `dir`, from the hit point stepped
    /// off the surface to the side `dir` goes to (by [`crate::offset_ray_origin`]).
    #[inline]
    pub fn from_hit(hit: &Hit, dir: DVec3) -> Self {
        Departure {
            solid: hit.solid,
            outward: dir.dot(hit.normal) > 0.0,
        }
    }
}

/// The closest-hit query over `solids`, numbered from `first`, but for solid `skip`
/// and those whose bit (by their place in `solids`, the first 64) is clear in `mask`,
/// improving on `nearest` (the best hit so far and its `t`, or `t_max`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn scan(
    solids: &[Solid],
    first: usize,
    skip: usize,
    mask: u64,
    ray: &Ray,
    t_min: f64,
    nearest: (&mut Option<Hit>, &mut f64),
    scratch: &mut Vec<Hit>,
) {
    let (best, t_far) = nearest;
    for (k, solid) in solids.iter().enumerate() {
        let i = first + k;
        if i == skip || (mask >> k.min(63)) & 1 == 0 {
            continue;
        }
        if let Some(mut hit) = solid.closest_hit(ray, t_min, *t_far, scratch) {
            hit.solid = i as u32;
            *t_far = hit.t;
            *best = Some(hit);
        }
    }
}

/// Below this many bounded solids, a linear scan beats a tree.
const MIN_SOLIDS_FOR_BVH: usize = 8;

/// All top-level solids of a scene.
#[derive(Debug)]
pub struct Aggregate {
    /// Bounded solids, in the tree's order when there is a tree.
    bounded: Vec<Solid>,
    /// Solids with an infinite box.
    unbounded: Vec<Solid>,
    /// Per solid (bounded ones first): its position in the list given to
    /// [`Aggregate::new`].
    inputs: Vec<u32>,
    bvh: Option<Bvh>,
    bounds: Aabb,
    /// [`Solid::escape`] of each solid, bounded ones first.
    escape: Vec<Escape>,
    /// [`Solid::bounds`] of each solid, bounded ones first.
    boxes: Vec<Aabb>,
    /// Per solid: true if it is convex and no other solid's surface comes near it
    /// (see [`Aggregate::new`]).
    isolated: Vec<bool>,
    /// Per solid: true if a mesh in it has vertex normals, which
    /// [`Aggregate::shading_normal`] interpolates.
    smooth: Vec<bool>,
    /// Per solid: the ball near it in which every other solid's answer to
    /// [`Solid::tag_at`] is the same, with the innermost of those answers (see
    /// [`Aggregate::tag_near`]); `None` where some other surface comes near.
    surroundings: Vec<Option<Surroundings>>,
    /// True if some bounded solid is a bare sphere and there is no tree: the scans
    /// then treat spheres apart (see [`Aggregate::scan_with_spheres`]).
    bare_spheres: bool,
    /// Which solids may block each light from each region (see
    /// [`Aggregate::prepare_shadows`]).
    shadows: shadows::ShadowCull,
}

/// A ball around a solid that no other solid's surface meets, so that each other
/// solid holds all of it or none of it, and what those solids hold there.
#[derive(Clone, Copy, Debug)]
struct Surroundings {
    centre: DVec3,
    radius2: f64,
    /// The innermost other solid holding the ball, as a [`Candidate`].
    outer: Option<Candidate>,
}

/// A solid whose material holds a point: the volume of its box (the smaller, the
/// further in), its number, and the tag. See [`Aggregate::tag_at`].
#[derive(Clone, Copy, Debug)]
struct Candidate {
    volume: f64,
    index: usize,
    tag: SurfaceTag,
}

impl Candidate {
    /// The candidate of solid number `index` if it has a material at `point`.
    fn of(solid: &Solid, index: usize, point: DVec3) -> Option<Candidate> {
        let tag = solid.tag_at(point)?;
        let b = solid.bounds();
        let extent = (b.max - b.min).max(DVec3::ZERO);
        let volume = extent.x * extent.y * extent.z;
        // NaN (an infinite box with a zero extent) counts as infinite.
        let volume = if volume.is_nan() {
            f64::INFINITY
        } else {
            volume
        };
        Some(Candidate { volume, index, tag })
    }

    /// The further in of two: the smaller volume, then the lower number.
    fn inner(best: Option<Candidate>, other: Option<Candidate>) -> Option<Candidate> {
        match (best, other) {
            (Some(b), Some(o))
                if o.volume < b.volume || (o.volume == b.volume && o.index < b.index) =>
            {
                Some(o)
            }
            (None, o) => o,
            (b, _) => b,
        }
    }
}

/// The margin added to a solid's bounding ball for [`Surroundings`], relative to the
/// size and position of the ball: far more than the step a spawned ray takes off a
/// surface ([`crate::hit::SPAWN_OFFSET`]), so the points the tracer asks about lie
/// inside.
const SURROUNDINGS_MARGIN: f64 = 1e-6;

/// Which solids a query from a [`Departure`] tests.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Route {
    /// Every solid.
    All,
    /// All but this one, which the ray leaves for good.
    Skip(usize),
    /// Only this one: the ray enters it, and it holds no other surface.
    Only(usize),
}

/// Above this many solids, isolation is not worked out (it compares every pair).
const MAX_SOLIDS_FOR_ISOLATION: usize = 1024;

impl Default for Aggregate {
    fn default() -> Self {
        Self::new(Vec::new())
    }
}

impl Aggregate {
    /// An aggregate of the given solids (and the hierarchy over them).
    pub fn new(solids: Vec<Solid>) -> Self {
        type Numbered = Vec<(u32, Solid)>;
        let (bounded, unbounded): (Numbered, Numbered) = solids
            .into_iter()
            .enumerate()
            .map(|(i, s)| (u32::try_from(i).unwrap_or(u32::MAX), s))
            .partition(|(_, s)| s.bounds().is_finite());
        let (mut inputs, mut bounded): (Vec<u32>, Vec<Solid>) = bounded.into_iter().unzip();
        let (unbounded_inputs, unbounded): (Vec<u32>, Vec<Solid>) = unbounded.into_iter().unzip();
        let bounds = bounded
            .iter()
            .chain(&unbounded)
            .fold(Aabb::EMPTY, |b, s| b.union(s.bounds()));
        let mut bvh = None;
        if bounded.len() >= MIN_SOLIDS_FOR_BVH {
            let (tree, order) = Bvh::build(bounded.len(), |i| bounded[i].bounds(), BvhKind::Wide);
            inputs = order.iter().map(|&i| inputs[i as usize]).collect();
            let mut slots: Vec<Option<Solid>> = bounded.into_iter().map(Some).collect();
            bounded = order
                .iter()
                .map(|&i| {
                    slots[i as usize]
                        .take()
                        .expect("the order is a permutation")
                })
                .collect();
            bvh = Some(tree);
        }
        let boxes: Vec<Aabb> = bounded
            .iter()
            .chain(&unbounded)
            .map(Solid::bounds)
            .collect();
        let escape: Vec<Escape> = bounded
            .iter()
            .chain(&unbounded)
            .map(Solid::escape)
            .collect();
        let all: Vec<&Solid> = bounded.iter().chain(&unbounded).collect();
        let isolated = (0..all.len())
            .map(|i| {
                if escape[i] != Escape::Outward || all.len() > MAX_SOLIDS_FOR_ISOLATION {
                    return false;
                }
                let Some((centre, radius)) = all[i].bounding_ball() else {
                    return false;
                };
                all.iter()
                    .enumerate()
                    .all(|(j, other)| j == i || !other.surface_may_meet_ball(centre, radius))
            })
            .collect();
        let surroundings = (0..all.len())
            .map(|i| {
                if all.len() > MAX_SOLIDS_FOR_ISOLATION {
                    return None;
                }
                let (centre, radius) = all[i].bounding_ball()?;
                let radius =
                    radius + SURROUNDINGS_MARGIN * (1.0 + radius + centre.abs().max_element());
                if !radius.is_finite()
                    || all
                        .iter()
                        .enumerate()
                        .any(|(j, other)| j != i && other.surface_may_meet_ball(centre, radius))
                {
                    return None;
                }
                // Each other solid answers alike anywhere in the ball: ask at the centre.
                let outer = all
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .fold(None, |best, (j, other)| {
                        Candidate::inner(best, Candidate::of(other, j, centre))
                    });
                Some(Surroundings {
                    centre,
                    radius2: radius * radius,
                    outer,
                })
            })
            .collect();
        let bare_spheres = bvh.is_none()
            && bounded.iter().any(|s| {
                matches!(
                    s,
                    Solid::Leaf {
                        shape: Shape::Sphere(_),
                        ..
                    }
                )
            });
        let smooth = all
            .iter()
            .map(|s| {
                let mut any = false;
                s.for_each_mesh(&mut |mesh| any |= mesh.vertex_normals().is_some());
                any
            })
            .collect();
        inputs.extend(unbounded_inputs);
        Self {
            bounded,
            unbounded,
            inputs,
            bvh,
            bounds,
            escape,
            boxes,
            isolated,
            smooth,
            surroundings,
            bare_spheres,
            shadows: shadows::ShadowCull::default(),
        }
    }

    /// Works out, once, which solids may block each light from each region of each
    /// solid (see `aggregate/shadows.rs`), for [`Aggregate::any_hit_to_light`]:
    /// `lights[k]` is light `k`'s ball `(centre, radius)` (radius 0 for a point
    /// light), or `None` for a light whose shadow rays test every solid (a
    /// directional one). Aggregates of more than 64 bounded solids, and lights past
    /// [`MAX_CULLED_LIGHTS`], are not culled.
    pub fn prepare_shadows(&mut self, lights: &[Option<(DVec3, f64)>]) {
        self.shadows = shadows::ShadowCull::new(&self.bounded, &self.boxes, lights);
    }

    /// The bounded solids (bit `j` for solid `j`) that may block light `light` from
    /// `point` on (or just off) solid `solid`, as [`Aggregate::any_hit_to_light`]
    /// tests them; `None` where there is no culling (every solid is tested).
    #[inline]
    pub fn shadow_occluders(&self, light: usize, solid: usize, point: DVec3) -> Option<u64> {
        self.shadows.occluders(light, solid, point)
    }

    /// [`Aggregate::any_hit_from`] for a shadow ray towards light `light` (as
    /// numbered for [`Aggregate::prepare_shadows`]): the same answer, testing only the
    /// solids that may block that light from the ray's origin.
    #[inline]
    pub fn any_hit_to_light(
        &self,
        ray: &Ray,
        from: Departure,
        light: usize,
        t_min: f64,
        t_max: f64,
        scratch: &mut Vec<Hit>,
    ) -> bool {
        if self.shadows.is_empty() {
            return self.any_hit_from(ray, from, t_min, t_max, scratch);
        }
        let receiver = from.solid as usize;
        let Some(mut mask) = self.shadow_occluders(light, receiver, ray.origin) else {
            return self.any_hit_from(ray, from, t_min, t_max, scratch);
        };
        let skip = match self.route(from) {
            Route::All => usize::MAX,
            Route::Skip(i) => i,
            Route::Only(i) => return self.solid(i).any_hit(ray, t_min, t_max, scratch),
        };
        while mask != 0 {
            let i = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            if i == skip {
                continue;
            }
            let blocks = match &self.bounded[i] {
                Solid::Leaf {
                    shape: Shape::Sphere(ball),
                    ..
                } => ball.any_hit(ray, t_min, t_max),
                solid => solid.any_hit(ray, t_min, t_max, scratch),
            };
            if blocks {
                return true;
            }
        }
        self.any_unbounded(&mut |i, solid: &Solid| {
            i != skip && solid.any_hit(ray, t_min, t_max, scratch)
        })
    }

    /// The position of solid `solid` (a [`crate::Hit::solid`]) in the list the
    /// aggregate was made from ([`Aggregate::new`]), which the aggregate reorders.
    pub fn input_index(&self, solid: u32) -> Option<u32> {
        self.inputs.get(solid as usize).copied()
    }

    /// The solids (bounded ones first, in an order of the aggregate's choosing).
    pub fn solids(&self) -> impl Iterator<Item = &Solid> {
        self.bounded.iter().chain(&self.unbounded)
    }

    /// The number of solids.
    pub fn len(&self) -> usize {
        self.bounded.len() + self.unbounded.len()
    }

    /// True if there are no solids.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The nearest hit with `t_min < t < t_max` on any solid, with [`Hit::solid`] set.
    /// Ties resolve by the aggregate's fixed order, the same on every run and thread.
    ///
    /// `scratch` is working space for set operators, see [`Solid::closest_hit`].
    pub fn closest_hit(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        scratch: &mut Vec<Hit>,
    ) -> Option<Hit> {
        self.closest_hit_from(ray, Departure::ANYWHERE, t_min, t_max, scratch)
    }

    /// [`Aggregate::closest_hit`] for a ray that starts at `from`.
    #[inline]
    pub fn closest_hit_from(
        &self,
        ray: &Ray,
        from: Departure,
        t_min: f64,
        t_max: f64,
        scratch: &mut Vec<Hit>,
    ) -> Option<Hit> {
        self.closest_hit_among(ray, from, t_min, t_max, u64::MAX, scratch)
    }

    /// For a shadow ray `ray` from `from` towards light `light` (as numbered for
    /// [`Aggregate::prepare_shadows`]): the bounded solids that may block it (as
    /// [`Aggregate::shadow_occluders`] gives them), for
    /// [`Aggregate::closest_hit_among`] along the ray. `None` where there is no
    /// culling, and in an aggregate with a tree, whose order of ties a scan would
    /// not keep.
    pub fn shadow_mask(&self, ray: &Ray, from: Departure, light: usize) -> Option<u64> {
        if self.bvh.is_some() || self.shadows.is_empty() {
            return None;
        }
        self.shadow_occluders(light, from.solid as usize, ray.origin)
    }

    /// [`Aggregate::closest_hit_from`] among the bounded solids whose bit is set in
    /// `mask` (and every unbounded one), for a ray none of the others can meet in the
    /// range, such as a shadow ray with [`Aggregate::shadow_mask`]: then the same
    /// answer. An aggregate with a tree asks every solid.
    #[inline]
    pub fn closest_hit_among(
        &self,
        ray: &Ray,
        from: Departure,
        t_min: f64,
        t_max: f64,
        mask: u64,
        scratch: &mut Vec<Hit>,
    ) -> Option<Hit> {
        let skip = match self.route(from) {
            Route::All => usize::MAX,
            Route::Skip(i) => i,
            Route::Only(i) => {
                // Commonly a ray inside a glass ball: a leaf, asked in place.
                let solid = self.solid(i);
                let mut hit = solid.closest_hit_inline(ray, t_min, t_max, scratch)?;
                hit.solid = i as u32;
                return Some(hit);
            }
        };
        let mut best: Option<Hit> = None;
        let mut t_far = t_max;
        if let Some(bvh) = &self.bvh {
            bvh.closest_hit(Baseline, ray, t_min, t_max, |i: usize, t_limit: f64| {
                if i == skip {
                    return None;
                }
                let mut hit =
                    self.bounded[i].closest_hit(ray, t_min, t_limit.min(t_far), scratch)?;
                hit.solid = i as u32;
                t_far = hit.t;
                best = Some(hit);
                Some(hit.t)
            });
        } else if self.bare_spheres {
            let nearest = (&mut best, &mut t_far);
            self.scan_with_spheres(skip, mask, ray, t_min, nearest, scratch);
        } else {
            let nearest = (&mut best, &mut t_far);
            scan(&self.bounded, 0, skip, mask, ray, t_min, nearest, scratch);
        }
        // Unbounded solids are never spheres.
        let offset = self.bounded.len();
        let nearest = (&mut best, &mut t_far);
        scan(
            &self.unbounded,
            offset,
            skip,
            u64::MAX,
            ray,
            t_min,
            nearest,
            scratch,
        );
        best
    }

    /// The closest-hit query over the bounded solids without a tree, but for solid
    /// `skip`, improving on `nearest` (the best hit so far and its `t`, or `t_max`),
    /// for an aggregate with bare spheres.
    ///
    /// A bare sphere (the commonest solid of a small scene) is asked for its nearest
    /// parameter alone, and its hit record is built only if it is still the nearest
    /// at the end: a record for every sphere a ray passes through would be work
    /// thrown away. The hits, and the fixed order that settles ties, are those of a
    /// plain scan.
    ///
    /// Measured and left out (callgrind, `cargo xtask bench-peers`'s spheres at
    /// 256x192): the camera rays of a pixel's samples scanned four at a time, each
    /// sphere tested for all four in one AVX2 step (bit for bit the scalar test).
    /// The camera queries fell from 517 to 439 instructions a ray, but gathering the
    /// bundle, its records and its bookkeeping took back all but 0.8% of the whole
    /// render. A first pass over the spheres in `f64` lanes, to skip those a ray
    /// clearly misses, cost 4.9% more in SSE2 (two lanes): the scalar rejection is
    /// about 20 instructions.
    #[inline]
    fn scan_with_spheres(
        &self,
        skip: usize,
        mask: u64,
        ray: &Ray,
        t_min: f64,
        nearest: (&mut Option<Hit>, &mut f64),
        scratch: &mut Vec<Hit>,
    ) {
        let (best, t_far) = nearest;
        // The sphere that is the nearest so far, if one is: (number, sphere, tag,
        // entering); its `t` is `t_far`.
        let mut ball: Option<(usize, &Sphere, SurfaceTag, bool, f64)> = None;
        for (i, solid) in self.bounded.iter().enumerate() {
            if i == skip || (mask >> i.min(63)) & 1 == 0 {
                continue;
            }
            if let Solid::Leaf {
                shape: Shape::Sphere(sphere),
                tag,
            } = solid
            {
                if let Some((t, entering, other)) = sphere.nearest_with_pair(ray, t_min, *t_far) {
                    *t_far = t;
                    ball = Some((i, sphere, *tag, entering, other));
                }
            } else if let Some(mut hit) = solid.closest_hit(ray, t_min, *t_far, scratch) {
                hit.solid = i as u32;
                *t_far = hit.t;
                *best = Some(hit);
                ball = None;
            }
        }
        if let Some((i, sphere, tag, entering, other)) = ball {
            let mut hit = sphere.hit_at(ray, *t_far, entering, tag);
            hit.solid = i as u32;
            hit = hit.with_pair(other);
            *best = Some(hit);
        }
    }

    /// True if any surface crosses the ray with `t_min < t < t_max` (shadow rays).
    pub fn any_hit(&self, ray: &Ray, t_min: f64, t_max: f64, scratch: &mut Vec<Hit>) -> bool {
        self.any_hit_from(ray, Departure::ANYWHERE, t_min, t_max, scratch)
    }

    /// [`Aggregate::any_hit`] for a ray that starts at `from`.
    pub fn any_hit_from(
        &self,
        ray: &Ray,
        from: Departure,
        t_min: f64,
        t_max: f64,
        scratch: &mut Vec<Hit>,
    ) -> bool {
        let skip = match self.route(from) {
            Route::All => usize::MAX,
            Route::Skip(i) => i,
            // The ray leaves the solid before it meets anything else, so it crosses
            // its surface within any `t_max` that reaches anything else.
            Route::Only(i) => return self.solid(i).any_hit(ray, t_min, t_max, scratch),
        };
        let mut crosses =
            |i: usize, solid: &Solid| i != skip && solid.any_hit(ray, t_min, t_max, scratch);
        let bounded = match &self.bvh {
            Some(bvh) => bvh.any_hit(Baseline, ray, t_min, t_max, |i| {
                crosses(i, &self.bounded[i])
            }),
            None if !self.bare_spheres => {
                self.bounded.iter().enumerate().any(|(i, s)| crosses(i, s))
            }
            None => self.bounded.iter().enumerate().any(|(i, s)| match s {
                Solid::Leaf {
                    shape: Shape::Sphere(ball),
                    ..
                } => i != skip && ball.any_hit(ray, t_min, t_max),
                _ => crosses(i, s),
            }),
        };
        bounded || self.any_unbounded(&mut crosses)
    }

    /// True if `hit`, the closest hit of `ray` (from `from`, as
    /// [`Aggregate::closest_hit_from`] found it), is a *tie*: the ray crosses another
    /// surface whose squared distance from the ray's origin is within `tolerance` of
    /// the hit's. The original program calls such a closest hit ambiguous (its
    /// `PickClosestIntersection` counts the crossings within `EPSILON = 1e-6` in
    /// squared distance of the closest) and repairs the sample from its neighbours;
    /// rt-optics asks this for every closest hit of a sample's recursion when a scene
    /// wants the original's image formation (its `Compat::Original`).
    ///
    /// A ray meets the other surface at `t` with `|t² - hit.t²| |d|² < tolerance`
    /// (the ray `o + t d`). Other solids are asked for any crossing in that window;
    /// the hit's own solid for the list of its crossings there, from one solve: two
    /// or more (such as both sides of a sphere the ray only grazes) are a tie. (Asking
    /// it for a crossing past `hit.t` instead would find the hit itself again,
    /// solved a second time with other rounding: the window is only about
    /// `1e-8` wide at the gallery's distances, where a torus root moves by that
    /// much between two solves; on `torus2` that made 3% of the samples ties.) A crossing
    /// of the hit's own solid at exactly `hit.t` (two faces of one cuboid at its edge,
    /// two triangles of one mesh at their shared edge) is the same crossing here,
    /// where the original lists each face: such a tie is not seen. It takes a ray
    /// through an edge exactly, which the original's demos meet only where two
    /// *solids* meet (the kaleidoscope's mirrors at `x = 0`).
    ///
    /// Only scenes that ask for the original's image formation pay for this query:
    /// the closest-hit query itself is unchanged.
    pub fn is_tie(
        &self,
        ray: &Ray,
        from: Departure,
        hit: &Hit,
        tolerance: f64,
        scratch: &mut Vec<Hit>,
    ) -> bool {
        let d2 = ray.dir.length_squared();
        let t2 = hit.t * hit.t;
        let window = tolerance / d2;
        let lo = (t2 - window).max(0.0).sqrt();
        let hi = (t2 + window).sqrt();
        if !(hi > hit.t) {
            // A window below the resolution of `t`: no other parameter fits in it.
            return false;
        }
        let own = hit.solid as usize;
        let skip = match self.route(from) {
            Route::All => usize::MAX,
            Route::Skip(i) => i,
            // Only this solid can be met before the ray leaves it.
            Route::Only(i) => {
                return i == own && own_crossings(self.solid(i), hit, ray, lo, hi, scratch) >= 2;
            }
        };
        // The window's stretch of the ray, in a box padded for the rounding of its
        // corners (made when first needed): another solid's crossing in the window
        // lies in both boxes.
        let mut stretch = None;
        let mut crosses = |i: usize, solid: &Solid| {
            if i == skip {
                false
            } else if i == own {
                own_crossings(solid, hit, ray, lo, hi, scratch) >= 2
            } else {
                let stretch = stretch.get_or_insert_with(|| {
                    let (a, b) = (ray.at(lo), ray.at(hi));
                    let pad = 1e-9 * (a.abs().max(b.abs()).max_element() + 1e-300);
                    Aabb::from_corners(a.min(b) - pad, a.max(b) + pad)
                });
                self.boxes[i].overlaps(stretch) && solid.any_hit(ray, lo, hi, scratch)
            }
        };
        let bounded = match &self.bvh {
            Some(bvh) => bvh.any_hit(Baseline, ray, lo, hi, |i| crosses(i, &self.bounded[i])),
            None => self.bounded.iter().enumerate().any(|(i, s)| crosses(i, s)),
        };
        bounded || self.any_unbounded(&mut crosses)
    }

    /// True if `crosses(i, solid)` holds for an unbounded solid (numbered after the
    /// bounded ones, as [`Hit::solid`] numbers them).
    fn any_unbounded(&self, crosses: &mut impl FnMut(usize, &Solid) -> bool) -> bool {
        let offset = self.bounded.len();
        self.unbounded
            .iter()
            .enumerate()
            .any(|(i, s)| crosses(offset + i, s))
    }

    /// The normal to shade `hit` with: the vertex normal interpolated at the hit
    /// ([`crate::Mesh::normal_at`] at [`Hit::local`]) where the hit is on a mesh with
    /// vertex normals, anywhere in a solid's tree (set operations, groups and
    /// transforms included; [`Solid::mesh_normal`] finds it by [`Hit::mesh`] and
    /// carries it to world space); else the geometric [`Hit::normal`]. Turned to the side of [`Hit::normal`], so
    /// complements, differences and back faces stay consistent.
    #[inline]
    pub fn shading_normal(&self, hit: &Hit) -> DVec3 {
        let i = hit.solid as usize;
        if hit.prim == crate::hit::NO_PRIM || !self.smooth.get(i).copied().unwrap_or(false) {
            return hit.normal;
        }
        self.interpolated_normal(hit).unwrap_or(hit.normal)
    }

    /// [`Aggregate::shading_normal`] for a hit on a smooth solid.
    fn interpolated_normal(&self, hit: &Hit) -> Option<DVec3> {
        let solid = self.solids_get(hit.solid as usize)?;
        let n = solid.mesh_normal(hit.mesh, |mesh| {
            mesh.normal_at(hit.prim as usize, hit.local)
        })?;
        Some(if n.dot(hit.normal) < 0.0 { -n } else { n })
    }

    /// The texture coordinates at a hit on a mesh with them ([`crate::Mesh::uv_at`]
    /// at [`Hit::local`]), anywhere in a solid's tree; `None` on any other surface.
    pub fn surface_uv(&self, hit: &Hit) -> Option<rt_math::DVec2> {
        if hit.prim == crate::hit::NO_PRIM {
            return None;
        }
        self.solids_get(hit.solid as usize)?
            .mesh(hit.mesh)?
            .uv_at(hit.prim as usize, hit.local)
    }

    /// Solid number `i`, if there is one.
    fn solids_get(&self, i: usize) -> Option<&Solid> {
        (i < self.len()).then(|| self.solid(i))
    }

    /// Which solids a ray from `from` tests.
    ///
    /// A ray that leaves a convex or flat solid for good skips it. A ray that enters
    /// an isolated convex solid tests only that one: it travels inside until it leaves
    /// through the solid's own surface, and no other surface lies in between.
    #[inline]
    fn route(&self, from: Departure) -> Route {
        let i = from.solid as usize;
        match self.escape.get(i) {
            Some(Escape::Either) => Route::Skip(i),
            Some(Escape::Outward) if from.outward => Route::Skip(i),
            Some(Escape::Outward) if self.isolated[i] => Route::Only(i),
            _ => Route::All,
        }
    }

    /// Solid number `i` in the aggregate's order.
    #[inline]
    fn solid(&self, i: usize) -> &Solid {
        match self.bounded.get(i) {
            Some(solid) => solid,
            None => &self.unbounded[i - self.bounded.len()],
        }
    }

    /// True if solid number `i` (in [`Aggregate::solids`] order) is convex and no
    /// other solid's surface comes within its bounding ball, so that a ray entering
    /// it meets its surface first (worked out for aggregates of up to 1024 solids).
    pub fn is_isolated(&self, i: usize) -> bool {
        self.isolated.get(i).copied().unwrap_or(false)
    }

    /// True if some solid contains `point`.
    pub fn contains(&self, point: DVec3) -> bool {
        self.solids().any(|s| s.contains(point))
    }

    /// The surface tag standing for the material at `point` (see [`Solid::tag_at`]),
    /// or `None` if no solid has a material there: what a tracer asks to learn which
    /// medium a refracted ray enters.
    ///
    /// Where several solids contain the point (a glass ball inside a water ball), the
    /// innermost speaks: the one with the smallest bounding-box volume, so an
    /// unbounded solid (a sea below a plane) yields to any bounded one; equal volumes
    /// resolve by the aggregate's fixed order. Bounded solids are found through the
    /// tree, by a degenerate ray query at the point (every box that holds the point is
    /// visited, as for `Mesh::crossing_number`).
    pub fn tag_at(&self, point: DVec3) -> Option<SurfaceTag> {
        let mut best: Option<Candidate> = None;
        let mut consider = |index: usize, solid: &Solid| {
            best = Candidate::inner(best, Candidate::of(solid, index, point));
        };
        match &self.bvh {
            Some(bvh) => {
                let probe = Ray::new(point, DVec3::X);
                bvh.for_each_candidate(Baseline, &probe, 0.0, 0.0, |i| {
                    consider(i, &self.bounded[i])
                });
            }
            None => {
                for (i, solid) in self.bounded.iter().enumerate() {
                    consider(i, solid);
                }
            }
        }
        let offset = self.bounded.len();
        for (i, solid) in self.unbounded.iter().enumerate() {
            consider(offset + i, solid);
        }
        best.map(|c| c.tag)
    }

    /// [`Aggregate::tag_at`] for a point near the surface of solid number `solid` (in
    /// [`Aggregate::solids`] order, as [`Hit::solid`] names it): the same answer,
    /// found faster where no other solid's surface comes near that solid. Each other
    /// solid then holds all of a ball around it or none, so their answer was worked
    /// out once, when the aggregate was made, and only `solid` itself is asked.
    /// What a tracer asks for the medium beyond a hit.
    pub fn tag_near(&self, solid: u32, point: DVec3) -> Option<SurfaceTag> {
        let i = solid as usize;
        match self.surroundings.get(i).copied().flatten() {
            Some(around) if (point - around.centre).length_squared() <= around.radius2 => {
                Candidate::inner(around.outer, Candidate::of(self.solid(i), i, point))
                    .map(|c| c.tag)
            }
            _ => self.tag_at(point),
        }
    }

    /// The box around every solid (infinite if any solid is unbounded).
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }
}

/// The number of crossings with `lo < t < hi` of `solid`, on which `ray` found its
/// closest hit `hit`, from one list ([`Solid::count_hits`]; `scratch` is left as it
/// was). A hit that knows its pair ([`Hit::pair_gap`]: a convex leaf's other
/// crossing) gives the count without solving again, where the rounding of the gap
/// leaves no doubt: the list is that pair.
fn own_crossings(
    solid: &Solid,
    hit: &Hit,
    ray: &Ray,
    lo: f64,
    hi: f64,
    scratch: &mut Vec<Hit>,
) -> usize {
    match hit.pair_within(lo, hi) {
        Some(other) => usize::from(lo < hit.t && hit.t < hi) + usize::from(other),
        None => solid.count_hits(ray, lo, hi, scratch),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Plane, SetOp, Transform};

    fn ball(x: f64, tag: u32) -> Solid {
        Solid::leaf(
            Shape::Sphere(Sphere::new(DVec3::new(x, 0.0, -10.0), 0.4)),
            tag,
        )
    }

    /// A small scene (scanned, no tree) of bare spheres between other solids gives the
    /// hits of a plain scan, the full record included: a sphere's record is built
    /// only for the nearest, whether a later solid or a later sphere supersedes it.
    #[test]
    fn scan_defers_sphere_records_without_changing_hits() {
        let board = Solid::leaf(
            Shape::Cuboid(crate::Cuboid::from_corners(
                DVec3::new(-3.0, -1.2, -12.0),
                DVec3::new(3.0, -0.9, -8.0),
            )),
            50,
        )
        .transformed(Transform::rotate_about(DVec3::new(0.0, -1.0, -10.0), DVec3::X, 8.0).unwrap());
        // In front of the first ball, after it in the order.
        let tile = Solid::leaf(
            Shape::Cuboid(crate::Cuboid::from_corners(
                DVec3::new(-0.4, -0.1, -6.2),
                DVec3::new(-0.2, 0.1, -6.0),
            )),
            60,
        );
        let solids = vec![
            ball(-0.5, 1),
            board,
            tile,
            ball(0.0, 2),
            Solid::leaf(
                Shape::Sphere(Sphere::new(DVec3::new(0.2, 0.1, -10.3), 0.5)),
                3,
            ),
            Solid::leaf(
                Shape::Plane(Plane::through(DVec3::new(0.0, -2.0, 0.0), DVec3::Y)),
                99,
            ),
        ];
        let scene = Aggregate::new(solids.clone());
        assert!(scene.bvh.is_none());
        let mut scratch = Vec::new();
        let mut kinds = std::collections::BTreeSet::new();
        for k in 0..4000 {
            let x = f64::from(k % 80) * 0.025 - 1.0;
            let y = f64::from(k / 80) * 0.03 - 1.2;
            let ray = Ray::new(DVec3::new(0.1, 0.2, 0.0), DVec3::new(x, y, -10.0));
            let mut scan: Option<Hit> = None;
            for (i, solid) in solids.iter().enumerate() {
                let limit = scan.map_or(f64::INFINITY, |h| h.t);
                if let Some(mut hit) = solid.closest_hit(&ray, 0.0, limit, &mut scratch) {
                    hit.solid = i as u32;
                    scan = Some(hit);
                }
            }
            let got = scene.closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch);
            assert_eq!(got, scan, "ray {k}");
            kinds.insert(got.map(|h| h.tag));
            let shadow = scene.any_hit(&ray, 0.0, 1.0, &mut scratch);
            let expected = solids
                .iter()
                .any(|s| s.any_hit(&ray, 0.0, 1.0, &mut scratch));
            assert_eq!(shadow, expected, "ray {k}");
        }
        // Every solid was the nearest somewhere, and some rays hit nothing.
        assert_eq!(kinds.len(), 7, "{kinds:?}");
    }

    /// `tag_near` answers as `tag_at` does, near every solid and far from them: a glass
    /// ball in a water ball above a sea, a ball beside them, a torus whose hole holds
    /// a ball (a neighbour's surface near: no shortcut), and a row of balls (a tree).
    #[test]
    fn tag_near_agrees_with_tag_at() {
        let sphere =
            |c: DVec3, r: f64, tag: u32| Solid::leaf(Shape::Sphere(Sphere::new(c, r)), tag);
        let sea = Solid::leaf(
            Shape::Plane(Plane::through(DVec3::new(0.0, -3.0, 0.0), DVec3::Y)),
            9,
        );
        let small = vec![
            sphere(DVec3::new(0.0, 0.0, -10.0), 0.5, 1),
            sphere(DVec3::new(0.0, 0.0, -10.0), 2.0, 2),
            sphere(DVec3::new(4.0, 0.0, -10.0), 1.0, 3),
            Solid::leaf(Shape::Torus(crate::Torus::new(2.0, 0.5)), 4)
                .transformed(Transform::translate(DVec3::new(-6.0, 0.0, -10.0))),
            sphere(DVec3::new(-6.0, 0.0, -10.0), 0.3, 5),
            sea,
        ];
        let mut row: Vec<Solid> = (0..12)
            .map(|i| {
                sphere(
                    DVec3::new(f64::from(i) - 6.0, 5.0, -10.0),
                    0.4,
                    10 + i as u32,
                )
            })
            .collect();
        row.push(sphere(DVec3::new(0.0, 5.0, -10.0), 8.0, 30));
        let mut rng = 0x1234_5678_9abc_def0_u64;
        let mut uniform = || {
            rng = rng
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (rng >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for solids in [small, row] {
            let scene = Aggregate::new(solids);
            let shortcuts = scene.surroundings.iter().filter(|s| s.is_some()).count();
            assert!(shortcuts >= 2, "{shortcuts} solids have surroundings");
            let mut answers = std::collections::BTreeSet::new();
            for (i, solid) in scene.solids().enumerate() {
                let Some((centre, radius)) = solid.bounding_ball() else {
                    continue;
                };
                for _ in 0..3000 {
                    // Points in and just around the ball, and now and then far away.
                    let scale = if uniform() > 0.9 { 20.0 } else { 1.05 * radius };
                    let p = centre + scale * DVec3::new(uniform(), uniform(), uniform());
                    let expected = scene.tag_at(p);
                    assert_eq!(scene.tag_near(i as u32, p), expected, "solid {i} at {p}");
                    answers.insert(expected);
                }
            }
            assert!(answers.len() >= 5, "{answers:?}");
            // A solid number from no aggregate query takes the full lookup.
            let p = DVec3::new(0.1, 0.0, -10.0);
            assert_eq!(scene.tag_near(crate::NO_SOLID, p), scene.tag_at(p));
        }
    }

    /// The tree gives the same hits as a scan, for a row of spheres and a floor.
    #[test]
    fn tree_and_scan_agree() {
        let row: Vec<Solid> = (0..40)
            .map(|i| ball(f64::from(i) - 20.0, i as u32))
            .collect();
        let floor = Solid::leaf(
            Shape::Plane(Plane::through(DVec3::new(0.0, -1.0, 0.0), DVec3::Y)),
            99,
        );
        let mut with_floor = row.clone();
        with_floor.push(floor.clone());
        let tree = Aggregate::new(with_floor);
        assert!(tree.bvh.is_some());
        assert_eq!(tree.len(), 41);
        let mut scratch = Vec::new();
        for k in 0..2000 {
            let x = f64::from(k) * 0.02 - 20.0;
            let ray = Ray::new(DVec3::new(0.0, 0.3, 0.0), DVec3::new(x, -0.35, -10.0));
            let scan = row
                .iter()
                .chain(std::iter::once(&floor))
                .filter_map(|s| s.closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch))
                .min_by(|a, b| a.t.total_cmp(&b.t));
            let got = tree.closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch);
            assert_eq!(
                got.map(|h| (h.t, h.tag)),
                scan.map(|h| (h.t, h.tag)),
                "ray {k}"
            );
            let shadow = tree.any_hit(&ray, 0.0, f64::INFINITY, &mut scratch);
            assert_eq!(shadow, scan.is_some());
        }
    }

    /// The tie test of the original's image formation: a ray that meets a single
    /// solid's surface once, away from its silhouette, is never a tie, however its
    /// crossing is solved (a torus root solved twice differs by more than the
    /// window); a ray that grazes a sphere meets it twice at one distance, and two
    /// solids sharing a face meet the ray there together.
    #[test]
    fn ties_are_coincident_crossings_not_the_hit_solved_twice() {
        let torus = Solid::csg(
            SetOp::Union,
            Solid::leaf(
                Shape::Torus(crate::Torus {
                    major: 3.0,
                    minor: 1.0,
                }),
                0,
            )
            .transformed(Transform::translate(DVec3::new(1.5, 0.0, 0.0))),
            Solid::leaf(
                Shape::Torus(crate::Torus {
                    major: 3.0,
                    minor: 1.0,
                }),
                0,
            )
            .transformed(Transform::rotate_about(DVec3::ZERO, DVec3::X, -90.0).unwrap())
            .transformed(Transform::translate(DVec3::new(-1.5, 0.0, 0.0))),
        )
        .transformed(Transform::rotate_about(DVec3::ZERO, DVec3::X, -45.0).unwrap())
        .transformed(Transform::translate(DVec3::new(0.0, 0.0, -50.0)));
        let scene = Aggregate::new(vec![torus]);
        let mut scratch = Vec::new();
        let mut hits = 0;
        for j in 0..60 {
            for i in 0..60 {
                let dir = DVec3::new(
                    (f64::from(i) - 30.0) / 220.0,
                    (f64::from(j) - 30.0) / 220.0,
                    -1.0,
                );
                let ray = Ray::new(DVec3::ZERO, dir);
                let Some(hit) = scene.closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch) else {
                    continue;
                };
                // Off the silhouette: the ray enters the surface steeply.
                if hit.normal.dot(dir.normalize()).abs() < 0.05 {
                    continue;
                }
                hits += 1;
                assert!(
                    !scene.is_tie(&ray, Departure::ANYWHERE, &hit, 1e-6, &mut scratch),
                    "ray {i}, {j} at t = {}",
                    hit.t
                );
            }
        }
        assert!(hits > 1000, "{hits}");

        // A ray tangent to a ball: both crossings at t = 10.
        let ball = Aggregate::new(vec![Solid::leaf(
            Shape::Sphere(Sphere::new(DVec3::new(1.0, 0.0, -10.0), 1.0)),
            0,
        )]);
        let ray = Ray::new(DVec3::ZERO, DVec3::NEG_Z);
        let hit = ball
            .closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch)
            .unwrap();
        assert!(ball.is_tie(&ray, Departure::ANYWHERE, &hit, 1e-6, &mut scratch));

        // Two boxes sharing the face z = -10 over |x|, |y| <= 1, and beside it not.
        let boxes = Aggregate::new(vec![
            Solid::leaf(
                Shape::Cuboid(crate::Cuboid::from_corners(
                    DVec3::new(-3.0, -3.0, -12.0),
                    DVec3::new(3.0, 3.0, -10.0),
                )),
                0,
            ),
            Solid::leaf(
                Shape::Cuboid(crate::Cuboid::from_corners(
                    DVec3::new(-1.0, -1.0, -11.0),
                    DVec3::new(1.0, 1.0, -10.0),
                )),
                1,
            ),
        ]);
        for (x, tie) in [(0.05, true), (0.2, false)] {
            let ray = Ray::new(DVec3::ZERO, DVec3::new(x, 0.0, -1.0));
            let hit = boxes
                .closest_hit(&ray, 0.0, f64::INFINITY, &mut scratch)
                .unwrap();
            assert_eq!(
                boxes.is_tie(&ray, Departure::ANYWHERE, &hit, 1e-6, &mut scratch),
                tie,
                "x = {x}"
            );
        }
        assert!(scratch.is_empty());
    }
}
