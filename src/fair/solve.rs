//! Assembly helpers and the sparse symmetric positive definite solve of the fairing
//! systems.

use std::cell::RefCell;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, SymbolicCholesky, SymmetricOrdering};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use glam::DVec3;

use crate::patch::Declined;

/// A symmetric matrix being assembled column by column, lower triangle only.
pub(crate) struct LowerColumns {
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
}

impl LowerColumns {
    pub(crate) fn with_capacity(n: usize, nnz: usize) -> LowerColumns {
        let mut col_ptr = Vec::with_capacity(n + 1);
        col_ptr.push(0);
        LowerColumns {
            col_ptr,
            row_idx: Vec::with_capacity(nnz),
            values: Vec::with_capacity(nnz),
        }
    }
    pub(crate) fn push(&mut self, row: usize, value: f64) {
        self.row_idx.push(row);
        self.values.push(value);
    }
    pub(crate) fn end_column(&mut self) {
        self.col_ptr.push(self.row_idx.len());
    }
}

/// The symbolic factorisation (AMD ordering, elimination tree, supernodes) of the last
/// system solved on this thread, with the pattern it was made for.
struct LastSymbolic {
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    cholesky: SymbolicCholesky<usize>,
}

thread_local! {
    /// Consecutive solves of one pattern — the passes of a thin-plate or triharmonic
    /// fairing, whose weights change but not their graph, and the steps of implicit
    /// fairing — share the symbolic factorisation: the numeric one, and so the solution,
    /// is the same as with a fresh one. One per worker thread, replaced by the next
    /// pattern.
    static LAST_SYMBOLIC: RefCell<Option<LastSymbolic>> = const { RefCell::new(None) };
}

/// Solves `A X = B` for a symmetric positive definite `A` given by its lower triangle and
/// the columns of `b` (column-major, `n × k`, three per right-hand side of points), in
/// place: one factorisation of faer's sparse Cholesky with an AMD ordering for all
/// columns, sequential (each hole is one task of the engine's pool). The symbolic part is
/// that of the solve before on this thread where the pattern (`col_ptr`, `row_idx`) is the
/// same.
pub(crate) fn solve_spd(a: &LowerColumns, b: &mut [f64]) -> Result<(), Declined> {
    let n = a.col_ptr.len() - 1;
    if n == 0 {
        return Ok(());
    }
    let columns = b.len() / n;
    if columns == 0 || b.len() != columns * n || a.col_ptr[n] != a.row_idx.len() || a.row_idx.iter().any(|&r| r >= n) {
        return Err(Declined::new("fairing: malformed system"));
    }
    if a.values.iter().any(|v| !v.is_finite()) || b.iter().any(|v| !v.is_finite()) {
        return Err(Declined::new("fairing: the system has a non-finite entry"));
    }
    let symbolic =
        SymbolicSparseColMatRef::new_unsorted_checked(n, n, &a.col_ptr, None, &a.row_idx);
    LAST_SYMBOLIC.with_borrow_mut(|last| {
        let same = last
            .as_ref()
            .is_some_and(|l| l.col_ptr == a.col_ptr && l.row_idx == a.row_idx);
        if !same {
            *last = None;
            let cholesky = factorize_symbolic_cholesky(
                symbolic,
                Side::Lower,
                SymmetricOrdering::Amd,
                Default::default(),
            )
            .map_err(|e| failed(&format!("{e:?}")))?;
            *last = Some(LastSymbolic {
                col_ptr: a.col_ptr.clone(),
                row_idx: a.row_idx.clone(),
                cholesky,
            });
        }
        match last {
            Some(l) => solve_numeric(&l.cholesky, SparseColMatRef::new(symbolic, &a.values), b, columns),
            None => Err(failed("no symbolic factorisation")),
        }
    })
}

fn failed(what: &str) -> Declined {
    Declined::new(format!("fairing: sparse Cholesky failed ({what})"))
}

/// The numeric factorisation of `matrix` with the symbolic one `cholesky`, and the solve
/// of its `columns` right-hand sides `b` in place.
fn solve_numeric(
    cholesky: &SymbolicCholesky<usize>,
    matrix: SparseColMatRef<'_, usize, f64>,
    b: &mut [f64],
    columns: usize,
) -> Result<(), Declined> {
    let n = matrix.nrows();
    let mut l_values = vec![0.0f64; cholesky.len_val()];
    let mut work = MemBuffer::try_new(
        cholesky
            .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default())
            .or(cholesky.solve_in_place_scratch::<f64>(columns, Par::Seq)),
    )
    .map_err(|_| failed("out of memory"))?;
    let llt = cholesky
        .factorize_numeric_llt::<f64>(
            &mut l_values,
            matrix,
            Side::Lower,
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut work),
            Default::default(),
        )
        .map_err(|_| failed("the system is not positive definite"))?;
    llt.solve_in_place_with_conj(
        Conj::No,
        MatMut::from_column_major_slice_mut(b, n, columns),
        Par::Seq,
        MemStack::new(&mut work),
    );
    if b.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(failed("non-finite solution"))
    }
}

/// Dense accumulator of one column (Gustavson's sparse product).
pub(super) struct Accumulator {
    value: Vec<f64>,
    seen: Vec<bool>,
    rows: Vec<usize>,
}

impl Accumulator {
    pub(super) fn new(n: usize) -> Accumulator {
        Accumulator {
            value: vec![0.0; n],
            seen: vec![false; n],
            rows: Vec::new(),
        }
    }
    pub(super) fn add(&mut self, row: usize, v: f64) {
        if !self.seen[row] {
            self.seen[row] = true;
            self.rows.push(row);
        }
        self.value[row] += v;
    }
    /// The accumulated `(row, value)` pairs, clearing the accumulator.
    pub(super) fn drain(&mut self) -> Vec<(usize, f64)> {
        let out = self.rows.iter().map(|&r| (r, self.value[r])).collect();
        for &r in &self.rows {
            self.value[r] = 0.0;
            self.seen[r] = false;
        }
        self.rows.clear();
        out
    }
}

/// Right-hand side layout: column-major `n × 3` per right-hand side of points, the
/// right-hand sides one after the other.
pub(super) fn set_row(b: &mut [f64], n: usize, i: usize, p: DVec3) {
    b[i] = p.x;
    b[n + i] = p.y;
    b[2 * n + i] = p.z;
}

pub(super) fn get_row(b: &[f64], n: usize, i: usize) -> DVec3 {
    DVec3::new(b[i], b[n + i], b[2 * n + i])
}

/// The points of each right-hand side of a solved `b` with `n` rows.
pub(super) fn solutions(b: &[f64], n: usize) -> Vec<Vec<DVec3>> {
    b.chunks_exact(3 * n)
        .map(|x| (0..n).map(|i| get_row(x, n, i)).collect())
        .collect()
}
