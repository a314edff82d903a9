//! The leading eigenvectors of a symmetric matrix by LOBPCG (Knyazev 2001), with or
//! without a preconditioner: a block method, so it converges to the leading invariant
//! subspace even when the leading eigenvalue is repeated, as it is (1, once per cluster) for
//! well-separated clusters — where a single-vector Lanczos iteration cannot resolve it. The
//! matrix and the preconditioner enter only through their products with a block of vectors
//! ([`BlockOperator`]): sparse for the k-nearest-neighbour affinity, dense for every pair.

use nalgebra::{DMatrix, SymmetricEigen};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};

/// A symmetric n × n matrix, as far as LOBPCG needs it.
pub(super) trait BlockOperator {
    /// Its size n.
    fn n(&self) -> usize;
    /// The product with a block `x` of vectors (n × b).
    fn times(&self, x: &DMatrix<f64>) -> DMatrix<f64>;
}

/// A dense symmetric matrix.
impl BlockOperator for DMatrix<f64> {
    fn n(&self) -> usize {
        self.nrows()
    }

    fn times(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        self * x
    }
}

/// Orthonormalises the columns of `block` against the orthonormal columns of `against` and
/// among themselves (block Gram–Schmidt, twice, then a Householder QR); drops columns that
/// vanish.
fn orthonormal_complement(block: &DMatrix<f64>, against: &DMatrix<f64>) -> DMatrix<f64> {
    let mut v = block.clone();
    for _ in 0..2 {
        if against.ncols() > 0 {
            let projection = against.transpose() * &v;
            v -= against * projection;
        }
    }
    let scale = block.column_iter().map(|c| c.norm()).fold(0.0, f64::max);
    if v.ncols() == 0 || scale == 0.0 {
        return DMatrix::zeros(block.nrows(), 0);
    }
    // Cholesky QR twice (fast, and stable enough after two passes); when the block is
    // nearly rank-deficient the Gram matrix is not positive definite: Householder QR then,
    // dropping the columns that vanish.
    let cholesky_qr = |v: &DMatrix<f64>| {
        let gram = v.transpose() * v;
        let r = gram.cholesky()?.l().transpose();
        let r_inv = r.try_inverse()?;
        Some(v * r_inv)
    };
    let well_conditioned = cholesky_qr(&v).and_then(|q| cholesky_qr(&q)).filter(|q| {
        let gram = q.transpose() * q;
        (gram - DMatrix::identity(q.ncols(), q.ncols())).amax() < 1e-8
    });
    let mut q = match well_conditioned {
        Some(q) => q,
        None => {
            let qr = v.clone().qr();
            let (q, r) = (qr.q(), qr.r());
            let kept: Vec<nalgebra::DVector<f64>> = (0..r.ncols().min(r.nrows()))
                .filter(|&c| r[(c, c)].abs() > 1e-10 * scale)
                .map(|c| q.column(c).into_owned())
                .collect();
            if kept.is_empty() {
                return DMatrix::zeros(block.nrows(), 0);
            }
            DMatrix::from_columns(&kept)
        }
    };
    // Once more against `against`: the factorisation keeps the span, rounding may not.
    if against.ncols() > 0 {
        let projection = against.transpose() * &q;
        q -= against * projection;
        if let Some(again) = cholesky_qr(&q) {
            q = again;
        }
    }
    q
}

/// Eigenpairs of a small symmetric matrix, eigenvalues descending.
fn descending(h: DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>) {
    let h = (&h + h.transpose()) * 0.5;
    let eigen = SymmetricEigen::new(h);
    let mut order: Vec<usize> = (0..eigen.eigenvalues.len()).collect();
    order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
    let values = order.iter().map(|&i| eigen.eigenvalues[i]).collect();
    let vectors = DMatrix::from_columns(
        &order
            .iter()
            .map(|&i| eigen.eigenvectors.column(i).into_owned())
            .collect::<Vec<_>>(),
    );
    (values, vectors)
}

/// The `count` largest eigenvalues (descending) and unit eigenvectors of the symmetric
/// `a`, by LOBPCG with a block of `count + 8` vectors drawn from `seed`, until every wanted
/// residual `|a v − λ v|` is below `tolerance` or after `max_iterations`. `precondition`,
/// if given, multiplies the block of residuals into the search directions (a symmetric positive
/// definite approximation of `(σ I − a)⁻¹` for a `σ` above the wanted eigenvalues);
/// without it the residuals themselves are searched along.
pub(super) fn leading_eigenpairs<A: BlockOperator>(
    a: &A,
    count: usize,
    seed: u64,
    tolerance: f64,
    max_iterations: usize,
    precondition: Option<&dyn BlockOperator>,
) -> (Vec<f64>, Vec<Vec<f64>>) {
    let n = a.n();
    let block = (count + 8).min(n);
    let mut rng = StdRng::seed_from_u64(seed);
    let start = DMatrix::from_fn(n, block, |_, _| StandardNormal.sample(&mut rng));
    let mut x = orthonormal_complement(&start, &DMatrix::zeros(n, 0));
    let mut ax = a.times(&x);
    let (mut theta, rotation) = descending(x.transpose() * &ax);
    x = &x * &rotation;
    ax = &ax * &rotation;
    let mut p: Option<DMatrix<f64>> = None;
    for _ in 0..max_iterations {
        let m = x.ncols();
        let mut residual = ax.clone();
        for (c, &t) in theta.iter().enumerate().take(m) {
            residual.column_mut(c).axpy(-t, &x.column(c), 1.0);
        }
        let worst = (0..count.min(m))
            .map(|c| residual.column(c).norm())
            .fold(0.0, f64::max);
        if worst < tolerance {
            break;
        }
        if let Some(precondition) = precondition {
            residual = precondition.times(&residual);
        }
        let search = match &p {
            Some(p) => DMatrix::from_columns(
                &residual
                    .column_iter()
                    .chain(p.column_iter())
                    .map(|c| c.into_owned())
                    .collect::<Vec<_>>(),
            ),
            None => residual,
        };
        let q = orthonormal_complement(&search, &x);
        if q.ncols() == 0 {
            break;
        }
        let aq = a.times(&q);
        // Rayleigh–Ritz on [X Q].
        let basis = DMatrix::from_columns(
            &x.column_iter()
                .chain(q.column_iter())
                .map(|c| c.into_owned())
                .collect::<Vec<_>>(),
        );
        let abasis = DMatrix::from_columns(
            &ax.column_iter()
                .chain(aq.column_iter())
                .map(|c| c.into_owned())
                .collect::<Vec<_>>(),
        );
        let (values, y) = descending(basis.transpose() * &abasis);
        let y = y.columns(0, m).into_owned();
        let yq = y.rows(m, q.ncols()).into_owned();
        let new_x = &basis * &y;
        ax = &abasis * &y;
        p = Some(&q * &yq);
        x = new_x;
        theta = values[..m].to_vec();
    }
    let values = theta[..count.min(x.ncols())].to_vec();
    let vectors = (0..values.len())
        .map(|c| x.column(c).iter().copied().collect())
        .collect();
    (values, vectors)
}
