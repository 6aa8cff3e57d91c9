//! The engine of [`fill_holes`]: which methods are tried on a hole and in which order,
//! the fallbacks (less finished, inflated, refilled), the parallel loop over the holes and
//! the rounds that settle conflicts between neighbouring patches.

use std::time::Instant;

use glam::DVec3;
use rayon::prelude::*;

use super::context::Context;
use super::inflate::{bounds_flat_sheet, bounds_sheet, fill_inflated, FLAT_SHEET, SHEET};
use super::methods::RawPatches;
use super::report::{FillMethod, FillOptions, FillReport, HoleReport, HoleStatus, MethodAttempt};
use super::shape::{shape_patch, Shaping};
use super::stitch::{resolve_cross_conflicts, stitch, stitched, EDGE_CONFLICT, PATCH_CONFLICT};
use super::validate::Rejection;
use crate::clean::{shares_positions, unchanged_by_non_destructive, CleanOptions};
use crate::error::{Error, Result};
use crate::fair::Fairing;
use crate::holes::{detect_holes_by_component, Hole};
use crate::intersect::TriangleIndex;
use crate::mesh::{HalfEdgeMesh, Mesh, NonManifoldPolicy};
use crate::patch::{HoleLoop, Patch};

/// Rounds of [`refill_against_stitched`] at most.
const STITCHED_ROUNDS: usize = 4;

/// Whether a hole was left open because its patch conflicted with another hole's.
fn lost_conflict(report: &HoleReport) -> bool {
    matches!(&report.status, HoleStatus::LeftOpen { reason }
        if reason.starts_with(PATCH_CONFLICT) || reason.starts_with(EDGE_CONFLICT))
}

/// Fills again the holes (of `holes`, found in the mesh before stitching) whose patches
/// lost a conflict with a neighbouring hole's, now against `out` with the winners
/// stitched in: the loser's loop is still a hole of `out`, and its new patch is validated
/// against the winners' triangles like against any mesh face. Losers that conflict among
/// themselves go on to the next round, up to [`STITCHED_ROUNDS`]; the patches are
/// appended to `out` and each refilled hole's note says so.
fn refill_against_stitched(
    out: &mut Mesh,
    options: &FillOptions,
    holes: &[Hole],
    reports: &mut [HoleReport],
) -> Result<()> {
    for _ in 0..STITCHED_ROUNDS {
        let losers: Vec<usize> = (0..reports.len()).filter(|&k| lost_conflict(&reports[k])).collect();
        if losers.is_empty() {
            return Ok(());
        }
        let view = View::build(out, false)?;
        // a loop is known by the directed edge from its smallest vertex, in input vertex
        // ids (the stitched view may start it elsewhere)
        let key = |h: &Hole| {
            let n = h.vertices.len();
            let (i, &v) = h.vertices.iter().enumerate().min_by_key(|e| e.1).expect("a loop has vertices");
            (v, h.vertices[(i + 1) % n])
        };
        let mut by_key: Vec<((u32, u32), usize)> =
            view.holes.iter().enumerate().map(|(i, h)| (key(h), i)).collect();
        by_key.sort_unstable();
        let found: Vec<(usize, usize)> = losers
            .iter()
            .filter_map(|&k| {
                by_key
                    .binary_search_by(|e| e.0.cmp(&key(&holes[k])))
                    .ok()
                    .map(|i| (k, by_key[i].1))
                    // through a pinch vertex the stitched view may trace another loop on
                    // that edge: only the same loop is refilled
                    .filter(|&(k, i)| same_cycle(&holes[k].vertices, &view.holes[i].vertices))
            })
            .collect();
        let View {
            he, holes: now, index, ..
        } = view;
        // the shared view is made for the losers' loops alone (which loops pass through the
        // mesh, the edges at their vertices), not for every hole of the stitched mesh
        let refilled: Vec<Hole> = found.iter().map(|&(_, i)| now[i].clone()).collect();
        drop(now);
        let ctx = Context::new(out, &he, &refilled, index, options);
        let (mut round_reports, mut round_patches): (Vec<HoleReport>, Vec<Option<Patch>>) = found
            .par_iter()
            .zip(&refilled)
            .map(|(&(k, _), hole)| fill_one(&ctx, options, k, hole))
            .collect::<Vec<_>>()
            .into_iter()
            .unzip();
        resolve_cross_conflicts(&ctx, &mut round_patches, &mut round_reports, &vec![0; found.len()]);
        drop(ctx);
        let mut progress = false;
        for ((&(k, _), mut report), patch) in found.iter().zip(round_reports).zip(&round_patches) {
            let why = match &reports[k].status {
                HoleStatus::LeftOpen { reason } => reason.clone(),
                _ => String::new(),
            };
            report.seconds += reports[k].seconds;
            if patch.is_some() {
                progress = true;
                let note = format!("refilled after its neighbours' patches were stitched: the first patch {why}");
                report.shape_note = Some(match report.shape_note.take() {
                    Some(n) => format!("{note}; {n}"),
                    None => note,
                });
            }
            reports[k] = report;
        }
        stitch(out, round_patches.iter().flatten());
        if !progress {
            return Ok(());
        }
    }
    Ok(())
}

/// Whether `a` and `b` list the same vertices in the same cyclic order.
fn same_cycle(a: &[u32], b: &[u32]) -> bool {
    a.len() == b.len()
        && b.iter().position(|&v| Some(&v) == a.first()).is_some_and(|s| {
            a.iter().zip(b[s..].iter().chain(&b[..s])).all(|(x, y)| x == y)
        })
}

/// Largest distance between two loop vertices (exact, quadratic; only asked for when an
/// option needs it).
fn loop_diameter_exceeds(points: &[DVec3], limit: f64) -> bool {
    let l2 = limit * limit;
    points.iter().enumerate().any(|(i, p)| {
        points[i + 1..]
            .iter()
            .any(|q| (*q - *p).length_squared() > l2)
    })
}

/// Whether the faces beside the loop face the way of the hole's plane normal or stand
/// across it: the test of `auto` for a loop that CDT can fill by projection.
fn ring_agrees_with_plane(lp: &HoleLoop, normal: DVec3) -> bool {
    // faces standing across the plane (the rim of a tube) agree; facing against it not
    let mean = lp.face_normals.iter().map(|n| n.dot(normal)).sum::<f64>() / lp.len() as f64;
    mean > -0.2
}

/// The start of the reason of a hole left open because patches crossed another
/// component: its loop lies inside or against another part of the mesh.
pub const CROSSES_OTHER_PART: &str =
    "every patch tried crosses another part of the mesh, component";

/// Loops up to this many edges are filled by minimum weight first.
const SMALL_HOLE_EDGES: usize = 16;

/// The methods `auto` tries on a hole, in order: minimum weight first for small holes,
/// CDT for flat projectable ones, the advancing front for curved projectable ones, and
/// splitting for loops that do not project; the others follow as fallbacks. The outline
/// of a sheet counts as flat and projectable (its patch is inflated behind the sheet, and
/// a CDT pillow is the lowest and quickest to validate).
/// `lp` is the hole's loop (`None` where it has none) and `sheet` whether it bounds a
/// sheet ([`bounds_sheet`]).
fn auto_methods(hole: &Hole, lp: Option<&HoleLoop>, sheet: bool) -> Vec<FillMethod> {
    use FillMethod::*;
    let normal = DVec3::from_array(hole.normal);
    let projectable = hole.projection_is_simple
        && (sheet || lp.is_some_and(|lp| ring_agrees_with_plane(lp, normal)));
    if hole.edge_count() <= SMALL_HOLE_EDGES {
        vec![MinWeight, Cdt, Afm, Split]
    } else if projectable && (sheet || hole.planarity <= FLAT_PLANARITY) {
        vec![Cdt, Afm, Split, MinWeight]
    } else if projectable {
        vec![Afm, Cdt, Eafm, Split, MinWeight]
    } else {
        vec![Split, Afm, Eafm, MinWeight, Cdt]
    }
}

/// Loops whose [`Hole::planarity`] is at most this are flat enough for CDT first.
const FLAT_PLANARITY: f64 = 0.01;

/// Fills one hole: the methods in order until one's patch validates.
fn fill_one(
    ctx: &Context<'_>,
    options: &FillOptions,
    index: usize,
    hole: &Hole,
) -> (HoleReport, Option<Patch>) {
    let started = Instant::now();
    let mut report = HoleReport {
        index,
        boundary_edges: hole.edge_count(),
        perimeter: hole.perimeter,
        method: None,
        tried: Vec::new(),
        new_vertices: 0,
        new_faces: 0,
        seconds: 0.0,
        status: HoleStatus::Filled,
        refined: false,
        fairing: Fairing::None,
        shape_note: None,
        crossing: None,
    };
    let excluded = if options
        .holes
        .as_ref()
        .is_some_and(|sel| !sel.contains(&index))
    {
        Some("not selected".to_string())
    } else if options.keep_borders && hole.is_outer_border {
        Some("outer border kept (keep_borders)".to_string())
    } else if let Some(max) = options.max_hole_edges.filter(|&m| hole.edge_count() > m) {
        Some(format!(
            "{} boundary edges exceed max_hole_edges {max}",
            hole.edge_count()
        ))
    } else {
        options
            .max_hole_diameter
            .filter(|&d| {
                let points: Vec<DVec3> = hole.vertices.iter().map(|&v| ctx.he.position(v)).collect();
                loop_diameter_exceeds(&points, d)
            })
            .map(|d| format!("diameter exceeds max_hole_diameter {d}"))
    };
    if let Some(reason) = excluded {
        report.status = HoleStatus::Excluded { reason };
        report.seconds = started.elapsed().as_secs_f64();
        return (report, None);
    }
    if hole.edge_count() > crate::limits::LARGEST_HOLE_EDGES {
        report.status = HoleStatus::LeftOpen {
            reason: crate::limits::largest_hole_reason(hole.edge_count()),
        };
        return (report, None);
    }
    if let Err(declined) = super::validate::check_loop_edges(ctx, hole) {
        report.status = HoleStatus::LeftOpen {
            reason: declined.reason,
        };
        return (report, None);
    }
    if let Some(pierced) = ctx.pierced.get(&hole.half_edges[0]) {
        if !options.fill_pierced_loops {
            report.status = HoleStatus::LeftOpen {
                reason: pierced.reason.clone(),
            };
            report.seconds = started.elapsed().as_secs_f64();
            return (report, None);
        }
        report.crossing = Some(pierced.crossing.clone());
    }
    let lp = HoleLoop::new(ctx.he, hole).ok();
    let normal = DVec3::from_array(hole.normal);
    // the flat patches of a flat sheet's outline would lie on the sheet: only inflated ones
    let flat_sheet = lp.as_ref().is_some_and(|lp| bounds_flat_sheet(lp, normal));
    // the outline of a curved sheet: inflated ones first, the plain ones after them
    let sheet = !flat_sheet && lp.as_ref().is_some_and(|lp| bounds_sheet(lp, normal));
    let methods = if options.method == FillMethod::Auto {
        auto_methods(hole, lp.as_ref(), flat_sheet || sheet)
    } else {
        vec![options.method]
    };
    let mut raw = RawPatches::default();
    // the method, its patch, how it is shaped and whether it is inflated
    let mut result: Option<(FillMethod, Patch, Shaping, bool)> = None;
    let mut last_reason = String::new();
    let mut crossed_part = None;
    let mut inflated_failure = None;
    if flat_sheet || sheet {
        last_reason = if flat_sheet { FLAT_SHEET } else { SHEET }.to_string();
        match fill_inflated(ctx, options, hole, &methods, &mut raw, &mut report.tried) {
            Ok(found) => result = Some(found),
            Err(reason) => inflated_failure = Some(reason),
        }
    }
    if result.is_none() && !flat_sheet {
        let plain = fill_plain(ctx, options, hole, &methods, &mut raw, &mut report.tried);
        match plain {
            Ok((method, patch, shaping)) => result = Some((method, patch, shaping, false)),
            Err((reason, part)) => {
                last_reason = reason;
                crossed_part = part;
            }
        }
    }
    if result.is_none() && inflated_failure.is_none() {
        match fill_inflated(ctx, options, hole, &methods, &mut raw, &mut report.tried) {
            Ok(found) => result = Some(found),
            Err(reason) => inflated_failure = Some(reason),
        }
    }
    let result = match (result, inflated_failure) {
        (Some((method, patch, mut shaping, inflated)), _) => {
            if inflated {
                shaping.note = shaping
                    .note
                    .map(|note| format!("{note}; without inflation: {last_reason}"));
            }
            report.record_fill(method, inflated, &patch, shaping);
            Some(patch)
        }
        (None, inflated) => {
            let inflated = inflated.unwrap_or_default();
            let reason = match crossed_part {
                Some(c) => format!("{CROSSES_OTHER_PART} {c} ({last_reason}; {inflated})"),
                None => format!("{last_reason}; {inflated}"),
            };
            report.status = HoleStatus::LeftOpen { reason };
            None
        }
    };
    report.seconds = started.elapsed().as_secs_f64();
    (report, result)
}

/// The plain attempts of [`fill_one`]: each method's patch refined and faired
/// ([`shape_patch`]) in order until one validates finished; else the first that validates
/// less finished; a method whose patch is an earlier method's is passed over, its attempt
/// would end the same. A patch rejected for crossing another part of the mesh ends the plain
/// attempts: fairing decides where a patch lies, not the method's triangulation, so the
/// other methods' patches across the same opening cross that part too (the inflated
/// attempts may clear it). Every declined attempt is added to `tried`; a failure is the
/// reason of the last try and the part crossed.
fn fill_plain(
    ctx: &Context<'_>,
    options: &FillOptions,
    hole: &Hole,
    methods: &[FillMethod],
    raw: &mut RawPatches,
    tried: &mut Vec<MethodAttempt>,
) -> std::result::Result<(FillMethod, Patch, Shaping), (String, Option<u32>)> {
    let mut fallback: Option<(FillMethod, Patch, Shaping)> = None;
    let mut last_reason = String::new();
    let mut crossed_part = None;
    for (i, &method) in methods.iter().enumerate() {
        let patch = raw.get(ctx, method, hole);
        if raw.repeats_earlier(method, &methods[..i], false, tried) {
            continue;
        }
        let outcome = patch
            .map_err(Rejection::from)
            .and_then(|patch| shape_patch(ctx, options, hole, patch));
        match outcome {
            Ok((patch, shaping)) if shaping.is_finished(options) => {
                return Ok((method, patch, shaping));
            }
            Ok((patch, shaping)) => {
                // a less finished patch of this method; a later method may shape fully
                tried.push(MethodAttempt {
                    method,
                    inflated: false,
                    declined: Some(format!(
                        "{} (kept as a fallback)",
                        shaping.note.as_deref().unwrap_or("not fully shaped")
                    )),
                });
                fallback.get_or_insert((method, patch, shaping));
            }
            Err(Rejection {
                declined,
                mesh_face,
            }) => {
                last_reason = format!("{}: {}", method.name(), declined.reason);
                tried.push(MethodAttempt {
                    method,
                    inflated: false,
                    declined: Some(declined.reason),
                });
                let part = mesh_face.and_then(|f| ctx.face_component.get(f as usize).copied());
                if let Some(c) = part.filter(|&c| c as usize != hole.component && c != u32::MAX) {
                    crossed_part = Some(c);
                    break;
                }
            }
        }
    }
    match fallback {
        Some((method, patch, shaping)) => {
            // the kept fallback becomes the last attempt, the one used
            if let Some(k) = tried.iter().position(|a| a.method == method && !a.inflated) {
                tried.remove(k);
            }
            Ok((method, patch, shaping))
        }
        None => Err((last_reason, crossed_part)),
    }
}

/// Refills the holes whose patches conflicted with another hole's patch, with the weaker
/// fairings of [`Fairing::fallbacks`] and then none, one round each, until no conflict is
/// left or no weaker fairing is; the patches accepted in earlier rounds keep priority.
fn refill_conflicts(
    ctx: &Context<'_>,
    options: &FillOptions,
    holes: &[Hole],
    patches: &mut [Option<Patch>],
    reports: &mut [HoleReport],
    mut conflicted: Vec<usize>,
) {
    let mut round = vec![0u32; holes.len()];
    let weaker = options
        .fairing
        .fallbacks()
        .iter()
        .copied()
        .chain((options.fairing != Fairing::None).then_some(Fairing::None));
    for (r, fairing) in weaker.enumerate() {
        if conflicted.is_empty() {
            break;
        }
        let retry = FillOptions {
            fairing,
            ..options.clone()
        };
        let refilled: Vec<(usize, HoleReport, Option<Patch>)> = conflicted
            .par_iter()
            .map(|&k| {
                let (report, patch) = fill_one(ctx, &retry, k, &holes[k]);
                (k, report, patch)
            })
            .collect();
        let mut unfilled = Vec::new();
        for (k, mut report, patch) in refilled {
            let Some(patch) = patch else {
                unfilled.push(k);
                continue;
            };
            let why = match &reports[k].status {
                HoleStatus::LeftOpen { reason } => reason.clone(),
                _ => String::new(),
            };
            let note = format!("refilled with fairing {}: the first patch {why}", fairing.name());
            report.shape_note = Some(match report.shape_note.take() {
                Some(n) => format!("{note}; {n}"),
                None => note,
            });
            report.seconds += reports[k].seconds;
            reports[k] = report;
            patches[k] = Some(patch);
            round[k] = r as u32 + 1;
        }
        conflicted = resolve_cross_conflicts(ctx, patches, reports, &round);
        conflicted.extend(unfilled);
        conflicted.sort_unstable();
    }
}

/// A rough measure of the work of filling `hole`: its boundary edges plus the number of
/// triangles of the ring's size that cover its projected area.
fn expected_work(hole: &Hole) -> f64 {
    let size = hole.ring_mean_edge_length;
    let covered = if size > 0.0 { hole.projected_area / (size * size) } else { 0.0 };
    hole.edge_count() as f64 + if covered.is_finite() { covered } else { 0.0 }
}

/// The half-edge view of a mesh, its face components and holes, the face index, and
/// whether two vertices share a position (when asked).
struct View<'a> {
    he: HalfEdgeMesh,
    holes: Vec<Hole>,
    index: TriangleIndex<'a>,
    shares_positions: Option<bool>,
}

impl<'a> View<'a> {
    /// The face index and the position check need only the mesh: they run beside the
    /// half-edge view and each other.
    fn build(mesh: &'a Mesh, check_positions: bool) -> Result<View<'a>> {
        let (view, (index, shares_positions)) = rayon::join(
            || {
                HalfEdgeMesh::build(mesh, NonManifoldPolicy::Split).map(|he| {
                    let holes = detect_holes_by_component(&he, he.face_components().0);
                    (he, holes)
                })
            },
            || {
                rayon::join(
                    || TriangleIndex::new(&mesh.positions, &mesh.triangles),
                    || check_positions.then(|| shares_positions(&mesh.positions)),
                )
            },
        );
        let (he, holes) = view?;
        Ok(View {
            he,
            holes,
            index,
            shares_positions,
        })
    }
}

fn fill_impl(mesh: &Mesh, options: &FillOptions) -> Result<(Mesh, FillReport)> {
    let started = Instant::now();
    let cleaned: Mesh;
    let mut mesh = mesh;
    let mut view = View::build(mesh, options.clean_first)?;
    let mut clean_report = None;
    if let Some(shared) = view.shares_positions {
        // the view of the input serves when cleaning would not change it (the usual case)
        let unchanged = unchanged_by_non_destructive(mesh, &view.he, shared);
        clean_report = Some(match unchanged {
            Some(report) => report,
            None => {
                let (c, report) = crate::clean::clean(mesh, &CleanOptions::non_destructive())?;
                // the quick test is conservative (shared positions need not weld): a
                // cleaning that changed nothing keeps the view of the input
                if c != *mesh {
                    cleaned = c;
                    mesh = &cleaned;
                    view = View::build(mesh, false)?;
                }
                report
            }
        });
    }
    let View {
        he, holes, index, ..
    } = view;
    let ctx = Context::new(mesh, &he, &holes, index, options);
    crate::cancel::check()?;
    // the largest holes first, each taken by the next free thread (longest first keeps
    // the threads evenly loaded); results go back to hole order
    let mut order: Vec<usize> = (0..holes.len()).collect();
    order.sort_by(|&a, &b| expected_work(&holes[b]).total_cmp(&expected_work(&holes[a])));
    // a cancelled fill stops between holes (crate::cancel)
    let cancel = crate::cancel::current().unwrap_or_default();
    let mut results: Vec<(usize, (HoleReport, Option<Patch>))> = order
        .into_iter()
        .par_bridge()
        .map(|k| {
            if cancel.is_cancelled() {
                return Err(Error::Cancelled);
            }
            Ok((k, fill_one(&ctx, options, k, &holes[k])))
        })
        .collect::<Result<_>>()?;
    results.sort_unstable_by_key(|r| r.0);
    let (mut reports, mut patches): (Vec<HoleReport>, Vec<Option<Patch>>) =
        results.into_iter().map(|r| r.1).unzip();
    let conflicted =
        resolve_cross_conflicts(&ctx, &mut patches, &mut reports, &vec![0; holes.len()]);
    crate::cancel::check()?;
    refill_conflicts(&ctx, options, &holes, &mut patches, &mut reports, conflicted);
    drop(ctx);
    crate::cancel::check()?;
    // stitch: originals keep their indices and order
    let mut out = stitched(mesh, patches.iter().flatten());
    refill_against_stitched(&mut out, options, &holes, &mut reports)?;
    let report = FillReport {
        holes: reports,
        input_vertices: mesh.positions.len(),
        input_faces: mesh.triangles.len(),
        output_vertices: out.positions.len(),
        output_faces: out.triangles.len(),
        seconds: started.elapsed().as_secs_f64(),
        clean: clean_report,
    };
    Ok((out, report))
}

/// Fills the holes of `mesh` and reports what happened to each.
///
/// The mesh is viewed as a [`HalfEdgeMesh`] (non-manifold parts split, see
/// [`NonManifoldPolicy::Split`]), its boundary loops found by [`detect_holes`](crate::detect_holes), and every
/// hole that the options select filled in parallel into an independent [`Patch`] from
/// the read-only mesh, then refined to the density of the mesh around its hole and faired
/// ([`FillOptions::refine`], [`FillOptions::density`], [`FillOptions::fairing`]; see
/// [`crate::refine`] and [`crate::fair`]). Each patch is validated before it is used (a
/// refined or faired patch that fails is replaced by the less finished one that passes, and
/// [`HoleReport::shape_note`] says why): it must form an oriented
/// disc on the loop, add no edge the mesh already has, have no degenerate or folded
/// triangle, and intersect neither itself, nor the mesh, nor an earlier hole's patch. With
/// [`FillMethod::Auto`] the next method is tried when one declines or fails validation.
/// When every patch fails (it crosses something in the hole, or the loop is the outline of
/// a flat sheet), the patches are retried inflated — the fairing energy under a pressure
/// along the hole's normal (stronger near the loop), both ways, to heights of up to the loop's radius
/// ([`crate::fair::inflate_patch`]) — and the note says how much. A hole that no patch
/// fills cleanly stays open and its report says why; one whose loop itself passes through
/// a mesh face ([`LOOP_PASSES_THROUGH_MESH`](crate::fill::LOOP_PASSES_THROUGH_MESH)) is filled crossing only what its loop crosses
/// ([`FillOptions::fill_pierced_loops`], the default), or left open at once without that
/// option. A hole whose patch loses a conflict with a neighbouring hole's patch (they
/// intersect, or add the same edge) is refilled with weaker fairings and, if it still
/// conflicts, against the mesh with the winners stitched in (its note says so). The
/// patches are stitched in hole order, those refilled against stitched ones after them:
/// the output starts with the input's vertices and triangles, unchanged, followed by the
/// new ones. The output is the same for any thread count.
///
/// Pipeline of Liu, Burschka & Hirzinger, "Filling holes in triangular meshes in
/// engineering" (water-tight repair); methods cited in their modules.
///
/// ```
/// use holefill::{fill::{fill_holes, FillOptions}, Mesh};
/// // a tetrahedron without one face: one triangular hole
/// let mesh = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
///     vec![[0, 2, 1], [0, 1, 3], [1, 2, 3]],
/// ).unwrap();
/// let (filled, report) = fill_holes(&mesh, &FillOptions::default()).unwrap();
/// assert_eq!(report.filled(), 1);
/// assert_eq!(filled.triangles.len(), 4);
/// assert_eq!(&filled.triangles[..3], &mesh.triangles[..]);
/// ```
pub fn fill_holes(mesh: &Mesh, options: &FillOptions) -> Result<(Mesh, FillReport)> {
    if !(options.density > 0.0 && options.density.is_finite()) {
        return Err(Error::InvalidOption {
            name: "density",
            reason: format!("{} is not a positive number", options.density),
        });
    }
    if let Some(d) = options.max_hole_diameter {
        if !(d >= 0.0) {
            return Err(Error::InvalidOption {
                name: "max_hole_diameter",
                reason: format!("{d} is not a length"),
            });
        }
    }
    crate::threads::on_threads(options.threads, || fill_impl(mesh, options))
}
