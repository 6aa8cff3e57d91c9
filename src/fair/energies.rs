//! The systems of the energies: membrane, thin plate and triharmonic (one least-squares
//! form), and Desbrun et al.'s implicit fairing.

use glam::DVec3;

use super::operators::{cotangent_edges, merge_edges, Graph};
use super::region::{vertex_areas, Region};
use super::solve::{get_row, set_row, solutions, solve_spd, Accumulator, LowerColumns};
use crate::patch::Declined;

/// Backward-Euler steps of implicit fairing.
const IMPLICIT_STEPS: usize = 3;

/// `L x = 0` at the free vertices, clamped cotangent weights of the patch; with a
/// pressure `p` (force per unit area at each free vertex), `−L x = M p` — a membrane under
/// that load. The unloaded solution, then one per load of `loads`, from one factorisation.
pub(super) fn harmonic(region: &Region, loads: &[Vec<DVec3>]) -> Result<Vec<Vec<DVec3>>, Declined> {
    let edges = cotangent_edges(&region.points, &region.triangles, true);
    let graph = Graph::new(region.points.len(), &edges);
    let (nb, n) = (region.n_loop, region.n_free);
    let mass = if loads.is_empty() {
        Vec::new()
    } else {
        vertex_areas(region)
    };
    let mut a = LowerColumns::with_capacity(n, 4 * n);
    let mut b = vec![0.0; 3 * n * (1 + loads.len())];
    for i in 0..n {
        let v = (nb + i) as u32;
        a.push(i, graph.degree(v));
        let mut fixed = DVec3::ZERO;
        for (u, w) in graph.row(v) {
            if region.is_free(u) {
                if u > v {
                    a.push(u as usize - nb, -w);
                }
            } else {
                fixed += w * region.points[u as usize];
            }
        }
        a.end_column();
        set_row(&mut b, n, i, fixed);
        for (k, pressure) in loads.iter().enumerate() {
            set_row(&mut b[3 * n * (k + 1)..], n, i, fixed + mass[v as usize] * pressure[i]);
        }
    }
    solve_spd(&a, &mut b)?;
    Ok(solutions(&b, n))
}

/// The minimum of the thin-plate (`order` 2, `∫|Δx|²`) or triharmonic (`order` 3,
/// `∫|∇Δx|²`) energy over the region, for the new vertices and the zone's (and the loop's,
/// with `loop_free`); the rest stays fixed.
///
/// Discretely, with `L` the clamped cotangent Laplacian and `M` the Voronoi masses of the
/// region and `R` the vertices whose faces are all in it (the rows where `L` is the
/// mesh's): the thin plate is `Σ_{r∈R} |(L x)_r|² / M_r` and the triharmonic energy
/// `Σ_{rs} w_rs |y_r − y_s|²` over the edges between vertices of `R`, `y = M⁻¹ L x`
/// (Botsch & Kobbelt's `L M⁻¹ L x = 0` and `L M⁻¹ L M⁻¹ L x = 0` at the unknowns). Both
/// are `|B x|²` for a sparse `B`, so the minimum solves `(Bᵀ B)_{uu} x_u = −(Bᵀ B)_{uf}
/// x_f` for the unknowns `u` and the fixed `f`, symmetric positive definite, assembled by
/// columns (Gustavson's product). With a pressure `p` per load (force per unit area at
/// each new vertex), `M p` joins the right-hand side (a thin plate under that load). The
/// unloaded solution, then one per load, from one factorisation: the positions of the
/// unknowns in the region's order.
pub(super) fn polyharmonic(
    region: &Region,
    order: usize,
    loop_free: bool,
    loads: &[Vec<DVec3>],
) -> Result<Vec<Vec<DVec3>>, Declined> {
    let edges = cotangent_edges(&region.points, &region.triangles, true);
    let nv = region.points.len();
    let graph = Graph::new(nv, &edges);
    let (nb, n) = (region.n_loop, region.n_free);
    // the unknowns: the loop's vertices (with `loop_free`), the new ones and the zone's
    let first = if loop_free { 0 } else { nb };
    let unknowns = nb + n + region.n_zone - first;
    let is_unknown = |v: usize| v >= first && v < first + unknowns;
    let mass = vertex_areas(region);
    if mass[..nb + n].iter().any(|&m| !(m > 0.0)) {
        return Err(Declined::new("fairing: a vertex has no area"));
    }
    let is_row: Vec<bool> = (0..nv).map(|v| region.complete[v] && mass[v] > 0.0).collect();
    let degree: Vec<f64> = (0..nv as u32).map(|r| graph.degree(r)).collect();
    // the rows of B that involve an unknown, compressed
    let mut b_start = vec![0usize];
    let mut b_entries: Vec<(u32, f64)> = Vec::new();
    let mut acc = Accumulator::new(nv);
    let add_laplacian = |acc: &mut Accumulator, r: u32, scale: f64| {
        acc.add(r as usize, -degree[r as usize] * scale);
        for (u, w) in graph.row(r) {
            acc.add(u as usize, w * scale);
        }
    };
    let mut push_row = |acc: &mut Accumulator| {
        let row = acc.drain();
        if row.iter().any(|&(c, _)| is_unknown(c)) {
            b_entries.extend(row.into_iter().map(|(c, v)| (c as u32, v)));
            b_start.push(b_entries.len());
        }
    };
    if order == 2 {
        for r in (0..nv as u32).filter(|&r| is_row[r as usize]) {
            add_laplacian(&mut acc, r, 1.0 / mass[r as usize].sqrt());
            push_row(&mut acc);
        }
    } else {
        for &(r, s, w) in &edges {
            if is_row[r as usize] && is_row[s as usize] {
                let c = w.sqrt();
                add_laplacian(&mut acc, r, c / mass[r as usize]);
                add_laplacian(&mut acc, s, -c / mass[s as usize]);
                push_row(&mut acc);
            }
        }
    }
    // the rows of B at each unknown column
    let mut column_start = vec![0usize; unknowns + 1];
    for &(c, _) in &b_entries {
        if is_unknown(c as usize) {
            column_start[c as usize - first + 1] += 1;
        }
    }
    for i in 0..unknowns {
        column_start[i + 1] += column_start[i];
    }
    let mut column_rows = vec![(0u32, 0.0f64); column_start[unknowns]];
    let mut fill = column_start.clone();
    for row in 0..b_start.len() - 1 {
        for &(c, v) in &b_entries[b_start[row]..b_start[row + 1]] {
            if is_unknown(c as usize) {
                let k = &mut fill[c as usize - first];
                column_rows[*k] = (row as u32, v);
                *k += 1;
            }
        }
    }
    let mut a = LowerColumns::with_capacity(unknowns, 60 * unknowns);
    let mut b = vec![0.0; 3 * unknowns * (1 + loads.len())];
    let mut q = Accumulator::new(nv);
    for i in 0..unknowns {
        let v = first + i;
        // column v of BᵀB
        for &(row, b_rv) in &column_rows[column_start[i]..column_start[i + 1]] {
            let row = row as usize;
            for &(c, value) in &b_entries[b_start[row]..b_start[row + 1]] {
                q.add(c as usize, b_rv * value);
            }
        }
        let mut rhs = DVec3::ZERO;
        for (c, q_cv) in q.drain() {
            if is_unknown(c) {
                if c >= v {
                    a.push(c - first, q_cv);
                }
            } else {
                rhs -= q_cv * region.points[c];
            }
        }
        a.end_column();
        set_row(&mut b, unknowns, i, rhs);
        for (k, pressure) in loads.iter().enumerate() {
            let load = if region.is_free(v as u32) { mass[v] * pressure[v - nb] } else { DVec3::ZERO };
            set_row(&mut b[3 * unknowns * (k + 1)..], unknowns, i, rhs + load);
        }
    }
    solve_spd(&a, &mut b)?;
    Ok(solutions(&b, unknowns))
}

/// Desbrun et al.'s implicit fairing: `IMPLICIT_STEPS` steps of `(I − λdt L) x' = x` with
/// the scale-dependent umbrella operator, made symmetric by scaling row `i` by `E_i / 2`:
/// `(D + λdt K) x' = D x` with `K` the graph Laplacian of weights `1/|e_ij|` and `D_i =
/// E_i / 2`. The weights follow the mesh from step to step; `λdt` is chosen so that the
/// whole flow diffuses over the hole's radius (perimeter / 2π).
pub(super) fn implicit(region: &Region) -> Result<Vec<DVec3>, Declined> {
    let (nb, n) = (region.n_loop, region.n_free);
    let perimeter: f64 = (0..nb)
        .map(|i| (region.points[(i + 1) % nb] - region.points[i]).length())
        .sum();
    let radius = perimeter / std::f64::consts::TAU;
    let lambda_dt = radius * radius / IMPLICIT_STEPS as f64;
    let mut points = region.points.clone();
    for _ in 0..IMPLICIT_STEPS {
        let mut edges: Vec<(u32, u32, f64)> = Vec::with_capacity(3 * region.triangles.len());
        for t in &region.triangles {
            for k in 0..3 {
                let (i, j) = (t[k], t[(k + 1) % 3]);
                edges.push((i.min(j), i.max(j), 0.0));
            }
        }
        let mut edges = merge_edges(edges, None);
        let mut lengths = Vec::with_capacity(edges.len());
        for e in &mut edges {
            let len = (points[e.1 as usize] - points[e.0 as usize]).length();
            if !(len > 0.0) {
                return Err(Declined::new(
                    "fairing: the patch has an edge of length zero",
                ));
            }
            e.2 = 1.0 / len;
            lengths.push((e.0, e.1, len));
        }
        let graph = Graph::new(points.len(), &edges);
        let half_length = Graph::new(points.len(), &lengths);
        let mut a = LowerColumns::with_capacity(n, 7 * n);
        let mut b = vec![0.0; 3 * n];
        for i in 0..n {
            let v = (nb + i) as u32;
            let d = 0.5 * half_length.degree(v);
            a.push(i, d + lambda_dt * graph.degree(v));
            let mut rhs = d * points[v as usize];
            for (u, w) in graph.row(v) {
                if region.is_free(u) {
                    if u > v {
                        a.push(u as usize - nb, -lambda_dt * w);
                    }
                } else {
                    rhs += lambda_dt * w * points[u as usize];
                }
            }
            a.end_column();
            set_row(&mut b, n, i, rhs);
        }
        solve_spd(&a, &mut b)?;
        for i in 0..n {
            points[nb + i] = get_row(&b, n, i);
        }
    }
    Ok(points[nb..nb + n].to_vec())
}
