//! The automatic choice of the fairing energy per hole, by cross-validation on the mesh
//! around it.

use std::borrow::Cow;

use glam::DVec3;

use super::energies::polyharmonic;
use super::region::{vertex_areas, zone_around, Region};
use super::Fairing;
use crate::holes::Hole;
use crate::mesh::HalfEdgeMesh;
use crate::patch::{Declined, Patch};
use crate::refine::{refine_patch_with, Passes};

/// The widths of the zones around the loop that [`choose_fairing`] predicts, as shares of
/// the hole's radius: a near zone, within a few edges of the rings the prediction starts
/// from, and a wide one, whose inner part is as far from those rings as the hole's middle
/// is from its loop, so that the choice also sees how each energy does far from its
/// boundary data, where a triharmonic patch overshoots. Measured on 40 holes of armadillo,
/// noisy armadillo, spot, fandisk and cow at 0.5 to 10 % (docs/FIDELITY.md): the near zone
/// alone kept the triharmonic patch on every large hole where it overshoots (noisy
/// armadillo 3 %: 24.2 against the thin plate's 6.9), the wide zone alone kept it on small
/// holes of the scans where the near zone rightly refused it (noisy armadillo 1 %: 8.75
/// against 3.32).
const CHOICE_ZONE_SHARES: [f64; 2] = [0.25, 1.0];

/// The cross-validation bridges the hole with a coarser patch than the one it chooses
/// for: one whose edges are the hole's radius over this many (at least the mesh's ring
/// edge length, at most [`CHOICE_MAX_COARSENING`] times it). It is scored on the loop and
/// the zone, which are the mesh's own vertices; the patch's new vertices only carry the
/// surface across. On the 500-edge hole of the scale benchmark's torus the refined patch's
/// 15,163 new vertices become 1,482 (the near width's system: 24,736 points to 11,055).
/// Measured against the choice on the refined patch (docs/FIDELITY.md): the same choice on
/// every hole of the fidelity set, the tri/thin-plate error ratios within 10 %.
const CHOICE_RADIUS_EDGES: f64 = 8.0;

/// The most the cross-validation's patch is coarsened ([`CHOICE_RADIUS_EDGES`]): its edges
/// at most this many times the ring's.
const CHOICE_MAX_COARSENING: f64 = 3.0;

/// `patch` (of radius `radius`) as the cross-validation bridges the hole with it: refined
/// (coarsened) to edges `radius / CHOICE_RADIUS_EDGES` long, at most
/// `CHOICE_MAX_COARSENING` times the ring's; the patch itself where that is no coarser,
/// and where the coarse patch is declined or has no new vertex left.
fn coarse_patch<'a>(mesh: &HalfEdgeMesh, hole: &Hole, patch: &'a Patch, radius: f64) -> Cow<'a, Patch> {
    let ring = hole.ring_mean_edge_length;
    if !(ring > 0.0 && ring.is_finite()) || patch.interior.is_empty() {
        return Cow::Borrowed(patch);
    }
    let density = (radius / (CHOICE_RADIUS_EDGES * ring)).min(CHOICE_MAX_COARSENING);
    if !(density > 1.0) {
        return Cow::Borrowed(patch);
    }
    match refine_patch_with(mesh, hole, patch, density, Passes::BEFORE_FAIRING) {
        Ok(coarse) if !coarse.interior.is_empty() => Cow::Owned(coarse),
        _ => Cow::Borrowed(patch),
    }
}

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
/// [`Fairing::Triharmonic`] where it predicts the mesh around the hole better than the
/// thin plate at every zone width of `CHOICE_ZONE_SHARES`, else [`Fairing::Biharmonic`].
/// A cross-validation: the mesh within the zone width around the loop is taken out too,
/// the widened hole (the patch, the loop and that zone) is faired with each energy from
/// the rings beyond it, and the energy whose surface comes closer to the zone and the loop
/// as they are (area-weighted squared distance of their vertices) wins that width. The
/// curvature continuity of the triharmonic patch carries the curvature of the rings next
/// to the loop into the hole: where the mesh is smooth at the scale of the hole that
/// continues its shape, where it is noisy or detailed at a finer scale (a scan) it
/// continues the noise, overshoots, and predicts the zone worse than the thin plate. A
/// patch without new vertices, or a hole without mesh around it to predict, gets the
/// triharmonic one (a zone width with no mesh vertex in it has no say); a solve that fails
/// is [`Declined`]. The zone of each width is found once for both energies, and a wide
/// hole is bridged by a coarser patch than `patch` (edges of the radius over `CHOICE_RADIUS_EDGES`).
pub fn choose_fairing(mesh: &HalfEdgeMesh, hole: &Hole, patch: &Patch) -> Result<Fairing, Declined> {
    let radius = patch_radius(mesh, patch);
    let patch = coarse_patch(mesh, hole, patch, radius);
    'widths: for share in CHOICE_ZONE_SHARES {
        // a patch without new vertices gets no zone: the region below only checks it
        let zone = if patch.interior.is_empty() {
            Vec::new()
        } else {
            zone_around(mesh, hole, share * radius)?
        };
        let mut errors = [0.0; 2];
        for (error, (order, rings)) in errors.iter_mut().zip([(3, 2), (2, 1)]) {
            let region = Region::new(mesh, hole, &patch, rings, &zone)?;
            if region.n_free == 0 {
                return Ok(Fairing::Triharmonic);
            }
            if region.n_zone == 0 {
                continue 'widths;
            }
            let predicted = polyharmonic(&region, order, true, &[])?.swap_remove(0);
            let mass = vertex_areas(&region);
            let (nb, n) = (region.n_loop, region.n_free);
            *error = (0..nb)
                .chain(nb + n..nb + n + region.n_zone)
                .map(|v| mass[v] * (predicted[v] - region.points[v]).length_squared())
                .sum();
        }
        if errors[1] < errors[0] {
            return Ok(Fairing::Biharmonic);
        }
    }
    Ok(Fairing::Triharmonic)
}
