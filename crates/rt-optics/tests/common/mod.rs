//! Helpers shared by rt-optics' integration tests.

use rt_geom::Hit;
use rt_math::DVec3;

/// A surface point at `point` with outward normal `normal`, as a hit of nothing (no
/// solid, surface tag 0): what [`rt_optics::Scene::direct_light`] is asked about.
pub(crate) fn surface(point: DVec3, normal: DVec3) -> Hit {
    Hit {
        t: 1.0,
        point,
        normal,
        entering: true,
        tag: 0,
        solid: rt_geom::NO_SOLID,
        prim: rt_geom::NO_PRIM,
        mesh: 0,
        local: point,
        local_normal: normal,
        pair_gap: rt_geom::hit::NO_PAIR,
    }
}
