//! The reference scan: for each beam, a parry ray cast against each nearby
//! chunk polyline whose bounding box the ray meets, nearest chunks first,
//! each cast limited to the best hit so far.

use rapier2d::parry::query::{Ray, RayCast};
use rapier2d::prelude::Vector;

use super::geometry::{Geometry, aabb_distance, ray_meets_aabb};

/// Fills `best` (one per beam, preset to the range) with the distance to
/// the first boundary along each beam from `(x, y)`; `dirs` are the beams'
/// world-frame unit directions, `order` the chunks to visit.
pub(crate) fn scan(
    geom: &Geometry,
    order: &[u32],
    x: f64,
    y: f64,
    dirs: &[(f64, f64)],
    best: &mut [f64],
) {
    for (j, &(dx, dy)) in dirs.iter().enumerate() {
        let mut b = best[j];
        for &ci in order {
            let c = &geom.chunks[ci as usize];
            if aabb_distance(&c.aabb, x, y) >= b || !ray_meets_aabb(&c.aabb, x, y, dx, dy, b) {
                continue;
            }
            let origin = Vector::new((x - c.centre[0]) as f32, (y - c.centre[1]) as f32);
            let ray = Ray::new(origin, Vector::new(dx as f32, dy as f32));
            if let Some(t) = c.shape.cast_local_ray(&ray, b as f32, false) {
                b = b.min(t as f64);
            }
        }
        best[j] = b;
    }
}
