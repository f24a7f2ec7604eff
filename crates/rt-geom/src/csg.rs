//! Constructive solid geometry: union, intersection and difference of any two solids
//! (complement is a [`Solid`] variant of its own), nestable to any depth.
//!
//! Each child reports every crossing along the ray, marked entering or leaving; the
//! operator walks both lists in order of `t`, tracks whether the ray is inside each
//! child, and keeps exactly the crossings where the combined inside-state changes.
//! So, unlike the original program's union, faces inside a union are dropped (a glass
//! union refracts once at its outer surface), and every kept crossing keeps the
//! surface tag, outward normal and leaf-space position ([`Hit::local`]) of the leaf
//! it belongs to.
//!
//! Crossings of both children at the same `t` (coincident faces, `A op A`) are
//! applied together and give at most one crossing, so `A - A` is empty and two boxes
//! sharing a face unite without an inner wall. Roth, "Ray Casting for Modeling
//! Solids", Computer Graphics and Image Processing 18 (1982), describes the classic
//! interval version of this walk.
//!
//! Scene file:
//! ```toml
//! [solids.bite]
//! difference = ["donut", "ball"]
//! ```

use crate::{Aabb, Hit, Solid};
use rt_math::Ray;

/// A binary set operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SetOp {
    /// Points in either.
    Union,
    /// Points in both.
    Intersection,
    /// Points in the first and not in the second.
    Difference,
}

impl SetOp {
    /// Whether a point is in the result, given whether it is in each operand.
    #[inline]
    pub fn apply(self, in_a: bool, in_b: bool) -> bool {
        match self {
            SetOp::Union => in_a || in_b,
            SetOp::Intersection => in_a && in_b,
            SetOp::Difference => in_a && !in_b,
        }
    }
}

/// Two solids joined by a set operator.
#[derive(Clone, Debug, PartialEq)]
pub struct Csg {
    op: SetOp,
    a: Solid,
    b: Solid,
    bounds: Aabb,
    /// The operands' boxes, padded so that the reciprocal slab test of
    /// [`Aabb::hit_by`] never misses a crossing the operand's own test finds.
    a_box: Aabb,
    b_box: Aabb,
    /// The meshes in `a` and in both operands (see [`Hit::mesh`]).
    a_meshes: u32,
    meshes: u32,
}

/// The relative padding of the operand boxes.
const BOX_PAD: f64 = 1e-9;

/// `b` grown by [`BOX_PAD`] of its size and position.
fn padded(b: Aabb) -> Aabb {
    if b.is_empty() || !b.is_finite() {
        return b;
    }
    let pad = BOX_PAD
        * (b.max - b.min)
            .max(b.min.abs().max(b.max.abs()))
            .max_element();
    Aabb::from_corners(b.min - pad, b.max + pad)
}

/// Crossings closer than this (relative to `max(1, |t|)`) count as simultaneous.
const SAME_T: f64 = 1e-12;

impl Csg {
    /// `a op b`.
    pub fn new(op: SetOp, a: Solid, b: Solid) -> Self {
        let bounds = match op {
            SetOp::Union => a.bounds().union(b.bounds()),
            SetOp::Intersection => a.bounds().intersection(b.bounds()),
            SetOp::Difference => a.bounds(),
        };
        let (a_box, b_box) = (padded(a.bounds()), padded(b.bounds()));
        let a_meshes = a.mesh_count();
        let meshes = a_meshes.saturating_add(b.mesh_count());
        Self {
            op,
            a,
            b,
            bounds,
            a_box,
            b_box,
            a_meshes,
            meshes,
        }
    }

    /// The operator.
    pub fn op(&self) -> SetOp {
        self.op
    }

    /// The operands.
    pub fn operands(&self) -> (&Solid, &Solid) {
        (&self.a, &self.b)
    }

    /// The number of meshes in both operands' trees.
    pub fn mesh_count(&self) -> u32 {
        self.meshes
    }

    /// The operand holding mesh number `index` of the two (see [`Hit::mesh`]), with
    /// that mesh's number within the operand.
    pub(crate) fn operand_with_mesh(&self, index: u32) -> Option<(&Solid, u32)> {
        if index < self.a_meshes {
            Some((&self.a, index))
        } else if index < self.meshes {
            Some((&self.b, index - self.a_meshes))
        } else {
            None
        }
    }

    /// A bounding box of the result.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// True if `point` is in the result. An operand's padded box holds every point
    /// the operand contains, so one whose box does not hold the point is not asked,
    /// and the second is not asked once the first decides: a ray's walk asks this of
    /// operands it meets no crossing of, and a chain of a thousand set operations
    /// otherwise answered by visiting every node below, at every level.
    pub fn contains(&self, point: rt_math::DVec3) -> bool {
        let in_a = self.a_box.contains(point) && self.a.contains(point);
        match (self.op, in_a) {
            (SetOp::Union, true) => true,
            (SetOp::Intersection | SetOp::Difference, false) => false,
            (op, in_a) => {
                let in_b = self.b_box.contains(point) && self.b.contains(point);
                op.apply(in_a, in_b)
            }
        }
    }

    /// Appends the result's crossings with `t_min < t < t_max`, nearest first. Uses
    /// the tail of `out` as scratch and leaves only the result behind.
    pub fn append_hits(&self, ray: &Ray, t_min: f64, t_max: f64, out: &mut Vec<Hit>) {
        self.walk(ray, t_min, t_max, out, false);
    }

    /// The result's nearest crossing with `t_min < t < t_max`: the walk of
    /// [`Csg::append_hits`], stopped at its first crossing. `scratch` is working
    /// space; its contents are kept.
    pub fn first_hit(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        scratch: &mut Vec<Hit>,
    ) -> Option<Hit> {
        let start = scratch.len();
        self.walk(ray, t_min, t_max, scratch, true);
        let first = scratch.get(start).copied();
        scratch.truncate(start);
        first
    }

    /// Appends the result's crossings (only the first if `first_only`).
    ///
    /// An operand whose (padded) box the ray misses within the range has no
    /// crossings there and holds no point of the ray there, so it is not asked:
    /// the walk below gives the same crossings without it.
    fn walk(&self, ray: &Ray, t_min: f64, t_max: f64, out: &mut Vec<Hit>, first_only: bool) {
        // Unbounded operands (a complement) have an infinite box, which every ray
        // passes. The result's own box adds nothing for a union or a difference (it
        // is the union of the operands' boxes, or the first one's); for an
        // intersection a ray can pass both boxes and miss their overlap.
        let inv = ray.dir.recip();
        let near_a = self.a_box.hit_by_inverse(ray.origin, inv, t_min, t_max);
        if !near_a && self.op != SetOp::Union {
            return;
        }
        let near_b = self.b_box.hit_by_inverse(ray.origin, inv, t_min, t_max);
        let empty = match self.op {
            SetOp::Union => !near_a && !near_b,
            SetOp::Intersection => {
                !near_b || !self.bounds.hit_by_inverse(ray.origin, inv, t_min, t_max)
            }
            SetOp::Difference => false,
        };
        if empty {
            return;
        }
        let start = out.len();
        if near_a {
            self.a.append_hits(ray, t_min, t_max, out);
        }
        let mid = out.len();
        if near_b {
            self.b.append_hits(ray, t_min, t_max, out);
        }
        let end = out.len();

        let mut in_a = near_a && inside_at_start(&self.a, &out[start..mid], ray, t_min, t_max);
        let mut in_b = near_b && inside_at_start(&self.b, &out[mid..end], ray, t_min, t_max);
        let mut inside = self.op.apply(in_a, in_b);
        let (mut i, mut j) = (start, mid);
        while i < mid || j < end {
            // The earliest pending crossing opens a group of simultaneous ones.
            let t0 = match (i < mid, j < end) {
                (true, true) => out[i].t.min(out[j].t),
                (true, false) => out[i].t,
                _ => out[j].t,
            };
            let tol = SAME_T * t0.abs().max(1.0);
            let was_a = in_a;
            let first_b = j;
            while i < mid && out[i].t <= t0 + tol {
                in_a = out[i].entering;
                i += 1;
            }
            while j < end && out[j].t <= t0 + tol {
                in_b = out[j].entering;
                j += 1;
            }
            let now = self.op.apply(in_a, in_b);
            if now == inside {
                continue;
            }
            inside = now;
            // Report the crossing of an operand that moved the same way as the result
            // (one always exists: union and intersection are monotone in each operand,
            // a difference in its first and, reversed, in its second). Within the
            // group, an operand's last crossing is the one that set its state.
            let pick = if in_a != was_a && in_a == now {
                i - 1
            } else {
                debug_assert!(j > first_b);
                j - 1
            };
            let mut hit = out[pick];
            if pick >= mid && hit.prim != crate::NO_PRIM {
                // The second operand's meshes come after the first's.
                hit.mesh += self.a_meshes;
            }
            if self.op == SetOp::Difference && pick >= mid {
                // The second operand's surface bounds the result from its far side
                // (as in its complement, the local normal turns with the world one).
                hit.normal = -hit.normal;
                hit.local_normal = -hit.local_normal;
            }
            hit.entering = now;
            out.push(hit);
            if first_only {
                break;
            }
        }
        out.copy_within(end.., start);
        out.truncate(start + (out.len() - end));
    }
}

/// Whether the ray is inside `solid` just after `t_min`: the opposite of its first
/// crossing's sense, or, with no crossing in range, containment at a point inside the
/// range (the state cannot change where there is no crossing).
fn inside_at_start(solid: &Solid, hits: &[Hit], ray: &Ray, t_min: f64, t_max: f64) -> bool {
    match hits.first() {
        Some(hit) => !hit.entering,
        None => {
            let t = if t_max.is_finite() {
                0.5 * (t_min + t_max)
            } else {
                t_min.max(0.0) + 1.0
            };
            solid.contains(ray.at(t))
        }
    }
}
