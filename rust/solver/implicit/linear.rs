//! The sparse linear solve K d = R of one truss iteration: a Jacobi-preconditioned conjugate
//! gradient (the default) or nalgebra-sparse's Cholesky factorisation.

use nalgebra_sparse::{factorization::CscCholesky, CscMatrix, CsrMatrix};

use super::options::LinearSolver;

/// Relative residual of the conjugate gradient.
pub(super) const CG_TOLERANCE: f64 = 1e-10;

/// Solves K d = R; `None` if the factorisation fails (K not positive definite).
pub(super) fn solve_linear(
    k: &CsrMatrix<f64>,
    rhs: &[f64],
    solver: LinearSolver,
) -> Option<Vec<f64>> {
    match solver {
        LinearSolver::Cg => Some(conjugate_gradient(k, rhs, CG_TOLERANCE, 4 * rhs.len() + 100)),
        LinearSolver::Cholesky => {
            let csc = CscMatrix::from(k);
            let chol = CscCholesky::factor(&csc).ok()?;
            let b = nalgebra::DMatrix::from_column_slice(rhs.len(), 1, rhs);
            let x = chol.solve(&b);
            Some(x.column(0).iter().copied().collect())
        }
    }
}

/// y = A x for a CSR matrix, row by row in order.
fn mat_vec(a: &CsrMatrix<f64>, x: &[f64], y: &mut [f64]) {
    for (row, out) in a.row_iter().zip(y.iter_mut()) {
        *out = row.col_indices().iter().zip(row.values()).map(|(&c, &v)| v * x[c]).sum();
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Jacobi-preconditioned conjugate gradient for a symmetric positive definite `a`: x with
/// |b - A x| <= `tolerance` |b|, or the best after `max_iterations`.
pub fn conjugate_gradient(
    a: &CsrMatrix<f64>,
    b: &[f64],
    tolerance: f64,
    max_iterations: usize,
) -> Vec<f64> {
    let n = b.len();
    let mut inv_diag = vec![1.0; n];
    for (i, row) in a.row_iter().enumerate() {
        if let Some(p) = row.col_indices().iter().position(|&c| c == i) {
            let d = row.values()[p];
            if d > 0.0 {
                inv_diag[i] = 1.0 / d;
            }
        }
    }
    let mut x = vec![0.0; n];
    let mut r = b.to_vec();
    let b_norm = dot(b, b).sqrt();
    if b_norm == 0.0 {
        return x;
    }
    let mut z: Vec<f64> = r.iter().zip(&inv_diag).map(|(r, d)| r * d).collect();
    let mut p = z.clone();
    let mut rz = dot(&r, &z);
    let mut ap = vec![0.0; n];
    for _ in 0..max_iterations {
        mat_vec(a, &p, &mut ap);
        let pap = dot(&p, &ap);
        if !(pap > 0.0) {
            break;
        }
        let alpha = rz / pap;
        for i in 0..n {
            x[i] += alpha * p[i];
            r[i] -= alpha * ap[i];
        }
        if dot(&r, &r).sqrt() <= tolerance * b_norm {
            break;
        }
        for i in 0..n {
            z[i] = r[i] * inv_diag[i];
        }
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        for i in 0..n {
            p[i] = z[i] + beta * p[i];
        }
    }
    x
}
