//! The automatic choice of the fairing energy per hole, by cross-validation on the mesh
//! around it.

use glam::DVec3;

use super::energies::polyharmonic;
use super::region::{vertex_areas, Region};
use super::Fairing;
use crate::holes::Hole;
use crate::mesh::HalfEdgeMesh;
use crate::patch::{Declined, Patch};

/// The width of the zone around the loop that [`choose_fairing`] predicts, as a share of
/// the hole's radius: one radius, so that the zone's inner part is as far from the rings
/// the prediction starts from as the hole's middle is from its loop, and the choice sees
/// how each energy does far from its boundary data, where a triharmonic patch overshoots.
/// With a quarter of the radius (the zone within a few edges of the rings) the
/// triharmonic prediction won on every one of 10 holes measured in armadillo, noisy
/// armadillo, spot, fandisk and cow (error ratio 0.07 to 0.51), also on the 5 where its
/// patch had 1.4 to 3.5 times the thin plate's Chamfer; with one radius 3 of those 5 went
/// to the thin plate and the 5 where the triharmonic patch was better stayed with it
/// (docs/FIDELITY.md).
const CHOICE_ZONE_SHARE: f64 = 1.0;

/// The radius of the disc with the area of `patch` (its loop vertices taken from `mesh`).
fn patch_radius(mesh: &HalfEdgeMesh, patch: &Patch) -> f64 {
    let nb = patch.boundary.len();
    let point = |v: u32| match patch.boundary.get(v as usize) {
        Some(&m) if (m as usize) < mesh.n_vertices() => mesh.position(m),
        Some(_) => DVec3::ZERO,
        None => patch
            .interior
            .get(v as usize - nb)
            .map_or(DVec3::ZERO, |p| DVec3::from_array(*p)),
    };
    let area: f64 = patch
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(point);
            0.5 * (b - a).cross(c - a).length()
        })
        .sum();
    (area / std::f64::consts::PI).sqrt()
}

/// The fairing that [`Fairing::Auto`] uses for `patch` (a patch of `hole` in `mesh`):
/// [`Fairing::Triharmonic`] or [`Fairing::Biharmonic`], whichever predicts the mesh
/// around the hole better. A cross-validation: the mesh within `CHOICE_ZONE_SHARE` of
/// the hole's radius around the loop is taken out too, the widened hole (the patch, the
/// loop and that zone) is faired with each energy from the rings beyond it, and the one
/// whose surface comes closer to the zone and the loop as they are (area-weighted squared
/// distance of their vertices) is chosen. The curvature continuity of the triharmonic
/// patch carries the curvature of the rings next to the loop into the hole: where the mesh
/// is smooth at the scale of the hole that continues its shape, where it is noisy or
/// detailed at a finer scale (a scan) it continues the noise, overshoots, and predicts the
/// zone worse than the thin plate. A patch without new vertices, or a hole without mesh
/// around it to predict, gets the triharmonic one; a solve that fails is [`Declined`].
pub fn choose_fairing(mesh: &HalfEdgeMesh, hole: &Hole, patch: &Patch) -> Result<Fairing, Declined> {
    let zone = CHOICE_ZONE_SHARE * patch_radius(mesh, patch);
    let mut best = (f64::INFINITY, Fairing::Triharmonic);
    for (order, rings, fairing) in [(3, 2, Fairing::Triharmonic), (2, 1, Fairing::Biharmonic)] {
        let region = Region::new(mesh, hole, patch, rings, zone)?;
        if region.n_free == 0 || region.n_zone == 0 {
            return Ok(Fairing::Triharmonic);
        }
        let predicted = polyharmonic(&region, order, true, &[])?.swap_remove(0);
        let mass = vertex_areas(&region);
        let (nb, n) = (region.n_loop, region.n_free);
        let error: f64 = (0..nb)
            .chain(nb + n..nb + n + region.n_zone)
            .map(|v| mass[v] * (predicted[v] - region.points[v]).length_squared())
            .sum();
        if error < best.0 {
            best = (error, fairing);
        }
    }
    Ok(best.1)
}
