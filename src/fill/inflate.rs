//! Inflation: the patches of a hole retried under a pressure along its normal, for holes
//! whose plain patches cross something in the opening and for the outlines of sheets.

use glam::DVec3;

use super::context::Context;
use super::methods::RawPatches;
use super::report::{FillMethod, FillOptions, MethodAttempt};
use super::shape::Shaping;
use super::validate::{validate_placement, PatchTopology};
use crate::fair::Fairing;
use crate::holes::Hole;
use crate::mesh::HalfEdgeMesh;
use crate::patch::{Declined, HoleLoop, Patch};

/// Why no flat patch is tried on a loop that `bounds_flat_sheet` (only inflated ones).
pub const FLAT_SHEET: &str =
    "the faces beside the loop lie in its plane over the hole (it bounds a flat sheet): any flat patch would fold onto them";

/// Whether every face beside the loop lies in the hole's plane facing against the patch
/// normal: the loop is the border of a flat sheet, and a patch could only cover the
/// sheet's back.
pub(super) fn bounds_flat_sheet(lp: &HoleLoop, normal: DVec3) -> bool {
    lp.face_normals.iter().all(|n| n.dot(normal) < -0.999)
}

/// Why the inflated patches of a loop that `bounds_sheet` are tried before its plain ones.
pub const SHEET: &str =
    "the faces beside the loop face away from the patch over the hole (it bounds a sheet): a plain patch would have to turn back onto them";

/// Whether every face beside the loop faces against the patch normal to within
/// [`SHEET_DEGREES`]: the surface turns back over the hole at every loop edge, as along
/// the outline of a sheet (a height field, flat or curved), where a plain patch lies on or
/// across the sheet and a pillow behind it is the likely fill.
pub(super) fn bounds_sheet(lp: &HoleLoop, normal: DVec3) -> bool {
    let cos = SHEET_DEGREES.to_radians().cos();
    lp.face_normals.iter().all(|n| n.dot(normal) < -cos)
}

/// Largest angle between a face beside a sheet's outline and the reverse of the patch
/// normal. Measured: the faces beside the outline of a wavy height-field grid (z = 0.05
/// sin 6x cos 5y over the unit square) are within 17.4° of it, and its plain patches all
/// fold onto the sheet or cross it; the open ends of the teapot and suzanne, closed by
/// plain patches, have faces at 52° to 68°.
const SHEET_DEGREES: f64 = 25.0;

/// Heights of the inflated patches of [`fill_inflated`], as shares of the loop's radius
/// (that of the disc with the loop's projected area), tried from the lowest. The lowest
/// that validates is used: on the outline of a flat sheet (woody, alligator), the membrane
/// needs enough height that its triangles leave the sheet at its narrowest parts (woody
/// 1/16, alligator 1/8).
const INFLATION_HEIGHTS: [f64; 5] = [0.0625, 0.125, 0.25, 0.5, 1.0];

/// The inflated attempts of [`fill_one`] for a hole whose plain patches all failed
/// validation, typically because they cross something that sits in the hole (an object in
/// the opening), or whose loop is a sheet's outline ([`bounds_sheet`]): each method's
/// patch, refined, is inflated by [`crate::fair::inflate_patch`] — the fairing energy
/// under a pressure along the hole's normal, outward (the way the patch faces) and
/// inward — to the heights of [`INFLATION_HEIGHTS`] from the lowest, the thin plate before
/// the membrane where the options fair with the thin plate, until one validates. The
/// inflated patches of a method share its triangles, so their topology is checked once (a
/// method whose triangulation fails it is dropped before any solve), each candidate only
/// for its shape and intersections, the membrane is solved only when a thin plate
/// candidate fails, and a method whose patch is an earlier one's is passed over. When every candidate of a method intersects the mesh, the other
/// methods are not tried: the energy and the load, not the triangulation, decide where an
/// inflated patch lies, so theirs would intersect it too. The note says the patch was
/// inflated, which way, with which energy and how high; each method that gives no
/// candidate that validates is added to `tried` as an inflated attempt with the reason of
/// its last candidate, and a failure is the reason of the last try.
pub(super) fn fill_inflated(
    ctx: &Context<'_>,
    options: &FillOptions,
    hole: &Hole,
    methods: &[FillMethod],
    raw: &mut RawPatches,
    tried: &mut Vec<MethodAttempt>,
) -> std::result::Result<(FillMethod, Patch, Shaping, bool), String> {
    let energies: &[Fairing] = if matches!(options.fairing, Fairing::Biharmonic | Fairing::Triharmonic | Fairing::Auto) {
        &[Fairing::Biharmonic, Fairing::Harmonic]
    } else {
        &[Fairing::Harmonic]
    };
    let radius = if hole.projected_area > 0.0 {
        (hole.projected_area / std::f64::consts::PI).sqrt()
    } else {
        hole.perimeter / std::f64::consts::TAU
    };
    let sides = [("outward", 1.0), ("inward", -1.0)];
    let heights: Vec<f64> = INFLATION_HEIGHTS
        .iter()
        .flat_map(|&share| sides.map(|(_, sign)| sign * share * radius))
        .collect();
    let mut last = "inflation: no method gave a patch".to_string();
    for (i, &method) in methods.iter().enumerate() {
        let patch = raw.get(ctx, method, hole);
        if raw.repeats_earlier(method, &methods[..i], true, tried) {
            continue;
        }
        let mut decline = |reason: String, last: &mut String| {
            *last = format!("inflation: {}: {reason}", method.name());
            tried.push(MethodAttempt {
                method,
                inflated: true,
                declined: Some(reason),
            });
        };
        let raw = match patch {
            Ok(p) => p,
            Err(d) => {
                decline(d.reason, &mut last);
                continue;
            }
        };
        let (base, refined) = match options
            .refine
            .then(|| crate::refine::refine_patch(ctx.he, hole, &raw, options.density))
        {
            Some(Ok(p)) => (p, true),
            _ => (raw, false),
        };
        let base = split_loop_triangles(ctx.he, base);
        let topology = match PatchTopology::check(ctx, hole, &base) {
            Ok(t) => t,
            Err(d) => {
                decline(d.reason, &mut last);
                continue;
            }
        };
        // each energy's candidates, solved when first needed (`None`: not yet)
        let mut inflated: Vec<Option<std::result::Result<Vec<Patch>, Declined>>> =
            vec![None; energies.len()];
        let mut failure = String::new();
        let mut only_mesh_hits = true;
        for (k, &height) in heights.iter().enumerate() {
            let (share, side) = (INFLATION_HEIGHTS[k / 2], sides[k % 2].0);
            for (e, &energy) in energies.iter().enumerate() {
                let candidates = inflated[e].get_or_insert_with(|| {
                    crate::fair::inflate_patch(ctx.he, hole, &base, energy, hole.normal, &heights)
                });
                let patches = match candidates {
                    Ok(patches) => patches,
                    Err(d) => {
                        failure = d.reason.clone();
                        only_mesh_hits = false;
                        continue;
                    }
                };
                match validate_placement(ctx, hole, &patches[k], &topology) {
                    Ok(()) => {
                        let shaping = Shaping {
                            refined,
                            fairing: energy,
                            note: Some(format!(
                                "inflated {side}: {} under pressure, height {share} × loop radius ({:.4})",
                                if energy == Fairing::Biharmonic { "thin plate" } else { "membrane" },
                                height.abs()
                            )),
                        };
                        return Ok((method, patches.swap_remove(k), shaping, true));
                    }
                    Err(r) => {
                        only_mesh_hits &= r.mesh_face.is_some();
                        failure = format!(
                            "every candidate up to {share} × loop radius rejected, the last: {}",
                            r.declined.reason
                        )
                    }
                }
            }
        }
        decline(failure, &mut last);
        if only_mesh_hits {
            break;
        }
    }
    Err(last)
}

/// `patch` with every triangle whose three corners are loop vertices split, so that each
/// triangle has a vertex that inflation moves (a triangle on the loop alone stays where the
/// loop is, and on a flat sheet's outline it lies on the sheet): at the midpoint of its
/// longest edge inside the patch, which splits the triangle beyond that edge too, or, for a
/// triangle whose three edges are loop edges, at its centroid.
fn split_loop_triangles(mesh: &HalfEdgeMesh, mut patch: Patch) -> Patch {
    let nb = patch.boundary.len() as u32;
    let is_loop_edge = |a: u32, b: u32| (a + 1) % nb == b || (b + 1) % nb == a;
    while let Some(k) = patch.triangles.iter().position(|t| t.iter().all(|&v| v < nb)) {
        let pos = |v: u32| {
            if v < nb {
                mesh.position(patch.boundary[v as usize])
            } else {
                DVec3::from_array(patch.interior[(v - nb) as usize])
            }
        };
        let t = patch.triangles[k];
        let m = nb + patch.interior.len() as u32;
        let chord = (0..3)
            .filter(|&e| !is_loop_edge(t[e], t[(e + 1) % 3]))
            .max_by(|&e, &f| {
                let len = |e: usize| (pos(t[(e + 1) % 3]) - pos(t[e])).length_squared();
                len(e).total_cmp(&len(f))
            });
        let across = chord.and_then(|e| {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            patch
                .triangles
                .iter()
                .position(|u| (0..3).any(|i| u[i] == b && u[(i + 1) % 3] == a))
                .map(|j| (e, j))
        });
        match across {
            Some((e, j)) => {
                let (a, b, c) = (t[e], t[(e + 1) % 3], t[(e + 2) % 3]);
                let u = patch.triangles[j];
                let i = (0..3).find(|&i| u[i] == b).unwrap_or(0);
                let d = u[(i + 2) % 3];
                patch.interior.push((0.5 * (pos(a) + pos(b))).to_array());
                patch.triangles[k] = [a, m, c];
                patch.triangles[j] = [b, m, d];
                patch.triangles.push([m, b, c]);
                patch.triangles.push([m, a, d]);
            }
            None => {
                let [a, b, c] = t;
                patch.interior.push(((pos(a) + pos(b) + pos(c)) / 3.0).to_array());
                patch.triangles[k] = [a, b, m];
                patch.triangles.push([b, c, m]);
                patch.triangles.push([c, a, m]);
            }
        }
    }
    patch
}
