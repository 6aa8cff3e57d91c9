//! Inflation of a patch: the membrane or thin plate under a pressure, scaled to heights.

use glam::DVec3;

use super::energies::{harmonic, polyharmonic};
use super::region::{distance_to_fixed, Region};
use super::Fairing;
use crate::holes::Hole;
use crate::mesh::HalfEdgeMesh;
use crate::patch::{Declined, Patch};

/// Inflates the new vertices of `patch` (a patch of `hole` in `mesh`) to each of `heights`:
/// the surface of the membrane ([`Fairing::Harmonic`]) or thin plate
/// ([`Fairing::Biharmonic`]) energy under a pressure along `direction`, the load scaled so
/// that the largest displacement along `direction` from the unloaded surface (the one
/// [`fair_patch`](super::fair_patch) gives) is the height. The loop (and for the thin plate the mesh's first
/// ring) stays fixed, so the patch keeps meeting the mesh along its loop and bulges
/// between: a dome over a hole, a pillow over the outline of a flat sheet. A negative
/// height bulges the other way. One patch per height comes back, in order.
///
/// The energy is minimised with the load's work subtracted, `E(x) − ∫ p·x dA`: `−L x = M p`
/// for the membrane, `L M⁻¹ L x = M p` for the thin plate (the systems of the
/// [module](super) with a right-hand side; the pressured membrane and the clamped plate of
/// S. Timoshenko, S. Woinowsky-Krieger, *Theory of plates and shells*, 1959). The pressure
/// at each new vertex is inversely proportional to its distance to the fixed vertices
/// (along the patch's edges), not uniform: under a uniform pressure a membrane rises with
/// the square of the local width, so the narrow parts of a loop stay flat while the wide
/// ones bulge, and a pillow on a flat sheet's outline folds onto the sheet at its narrow
/// parts unless it is made very high (alligator's jaws: half its loop radius with a
/// uniform pressure, an eighth with this one). The systems are linear, so every height is
/// the unloaded surface plus the response to that load, scaled: one factorisation with two
/// right-hand sides. A patch without new vertices, another energy, a direction that is
/// zero, a height that is not finite or a load that raises no vertex along the direction
/// is [`Declined`].
///
/// ```
/// use holefill::{detect_holes, fair::{inflate_patch, Fairing}, HalfEdgeMesh, Mesh, NonManifoldPolicy, Patch};
/// // a flat square ring around a square hole, and a patch with one new vertex in the plane
/// let mut positions = Vec::new();
/// for (x, y) in [(0., 0.), (3., 0.), (3., 3.), (0., 3.), (1., 1.), (2., 1.), (2., 2.), (1., 2.)] {
///     positions.push([x, y, 0.0]);
/// }
/// let triangles = vec![
///     [0, 1, 5], [0, 5, 4], [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7],
/// ];
/// let mesh = Mesh::new(positions, triangles).unwrap();
/// let he = HalfEdgeMesh::build(&mesh, NonManifoldPolicy::Split).unwrap();
/// let hole = detect_holes(&he).into_iter().find(|h| !h.is_outer_border).unwrap();
/// let patch = Patch {
///     boundary: hole.vertices.clone(),
///     interior: vec![[1.5, 1.5, 0.0]],
///     triangles: vec![[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]],
/// };
/// let up = [0.0, 0.0, 1.0];
/// let domes = inflate_patch(&he, &hole, &patch, Fairing::Harmonic, up, &[0.25, -0.25]).unwrap();
/// assert!((domes[0].interior[0][2] - 0.25).abs() < 1e-12);
/// assert!((domes[1].interior[0][2] + 0.25).abs() < 1e-12);
/// assert_eq!(domes[0].triangles, patch.triangles);
/// ```
pub fn inflate_patch(
    mesh: &HalfEdgeMesh,
    hole: &Hole,
    patch: &Patch,
    energy: Fairing,
    direction: [f64; 3],
    heights: &[f64],
) -> Result<Vec<Patch>, Declined> {
    let solve = match energy {
        Fairing::Harmonic => harmonic,
        Fairing::Biharmonic => |region: &Region, loads: &[Vec<DVec3>]| polyharmonic(region, 2, false, loads),
        other => {
            return Err(Declined::new(format!(
                "inflation: the {} fairing has no pressure form",
                other.name()
            )))
        }
    };
    let direction = DVec3::from_array(direction).normalize_or_zero();
    if direction == DVec3::ZERO || !heights.iter().all(|h| h.is_finite()) {
        return Err(Declined::new(
            "inflation: the direction or a height is not usable",
        ));
    }
    let region = Region::new(mesh, hole, patch, usize::from(energy == Fairing::Biharmonic), &[])?;
    if region.n_free == 0 {
        return Err(Declined::new("inflation: the patch has no new vertex to move"));
    }
    // the pressure at each new vertex, inversely proportional to its distance to the
    // fixed vertices
    let pressure: Vec<DVec3> = distance_to_fixed(&region)
        .iter()
        .map(|&d| direction / d)
        .collect();
    let [unloaded, loaded]: [Vec<DVec3>; 2] = solve(&region, &[pressure])?
        .try_into()
        .map_err(|_| Declined::new("inflation: the solve lost a load"))?;
    let response: Vec<DVec3> = loaded
        .iter()
        .zip(&unloaded)
        .map(|(loaded, rest)| *loaded - *rest)
        .collect();
    let peak = response
        .iter()
        .map(|u| u.dot(direction))
        .fold(0.0, f64::max);
    if !(peak > 0.0 && peak.is_finite()) {
        return Err(Declined::new("inflation: the load raises no vertex"));
    }
    Ok(heights
        .iter()
        .map(|&height| Patch {
            boundary: patch.boundary.clone(),
            interior: unloaded
                .iter()
                .zip(&response)
                .map(|(rest, u)| (*rest + (height / peak) * *u).to_array())
                .collect(),
            triangles: patch.triangles.clone(),
        })
        .collect())
}
