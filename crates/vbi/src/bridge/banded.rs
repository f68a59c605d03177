//! Symmetric banded matrices and their Cholesky factor, for the FE matrices of long
//! decks: a Hermite beam mesh couples only the DOFs of neighbouring nodes, so K and M
//! have half-bandwidth 3 (DOFs w, θ per node) whatever the length, and a factor-and-solve
//! costs O(n·b²) and O(n·b) instead of O(n³) and O(n²).
//!
//! Storage: the lower band, row by row. Row i holds the entries (i, j) for
//! j = i − b … i at offsets 0 … b (the diagonal last); entries with j < 0 are zero
//! padding. The factor L of A = LLᵀ uses the same layout (no fill-in outside the band).

use nalgebra::DMatrix;

/// A real symmetric n×n matrix with half-bandwidth b (a_ij = 0 for |i − j| > b).
#[derive(Debug, Clone, PartialEq)]
pub struct SymBanded {
    n: usize,
    bandwidth: usize,
    /// Lower band, `n·(b + 1)` values, row i at `i·(b + 1)`, entry (i, j) at offset `b − (i − j)`.
    data: Vec<f64>,
}

impl SymBanded {
    /// The n×n zero matrix with half-bandwidth `bandwidth`.
    pub fn zeros(n: usize, bandwidth: usize) -> Self {
        Self { n, bandwidth, data: vec![0.0; n * (bandwidth + 1)] }
    }

    /// The band of the symmetric dense matrix `a` (its lower triangle within `bandwidth`
    /// of the diagonal; entries outside the band are ignored).
    pub fn from_dense_lower(a: &DMatrix<f64>, bandwidth: usize) -> Self {
        assert_eq!(a.nrows(), a.ncols(), "a banded matrix is square");
        let mut out = Self::zeros(a.nrows(), bandwidth);
        for i in 0..a.nrows() {
            for j in i.saturating_sub(bandwidth)..=i {
                *out.entry_mut(i, j) = a[(i, j)];
            }
        }
        out
    }

    /// Order n.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Half-bandwidth b.
    pub fn bandwidth(&self) -> usize {
        self.bandwidth
    }

    #[inline]
    fn index(&self, i: usize, j: usize) -> usize {
        debug_assert!(j <= i && i - j <= self.bandwidth && i < self.n);
        i * (self.bandwidth + 1) + self.bandwidth - (i - j)
    }

    /// Mutable lower entry (i, j), j ≤ i ≤ j + b.
    #[inline]
    pub(crate) fn entry_mut(&mut self, i: usize, j: usize) -> &mut f64 {
        let k = self.index(i, j);
        &mut self.data[k]
    }

    /// Entry (i, j) (either triangle; zero outside the band).
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        if i - j > self.bandwidth { 0.0 } else { self.data[self.index(i, j)] }
    }

    /// The diagonal entry (i, i).
    #[inline]
    pub fn diagonal(&self, i: usize) -> f64 {
        self.data[self.index(i, i)]
    }

    /// The full dense matrix (both triangles).
    pub fn to_dense(&self) -> DMatrix<f64> {
        DMatrix::from_fn(self.n, self.n, |i, j| self.get(i, j))
    }

    /// `self + s·other` (same order; the result has the larger bandwidth).
    pub fn add_scaled(&self, s: f64, other: &SymBanded) -> SymBanded {
        assert_eq!(self.n, other.n, "orders differ");
        let b = self.bandwidth.max(other.bandwidth);
        let mut out = SymBanded::zeros(self.n, b);
        for i in 0..self.n {
            for j in i.saturating_sub(b)..=i {
                *out.entry_mut(i, j) = self.get(i, j) + s * other.get(i, j);
            }
        }
        out
    }

    /// y = A·x (x and y of length n; y is overwritten).
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        self.mul_vec_with(x, y, |a| a);
    }

    /// y = |A|·x, entry-wise absolute values (for rounding-level estimates).
    pub fn abs_mul_vec(&self, x: &[f64], y: &mut [f64]) {
        self.mul_vec_with(x, y, f64::abs);
    }

    #[inline]
    fn mul_vec_with(&self, x: &[f64], y: &mut [f64], f: impl Fn(f64) -> f64) {
        assert!(x.len() == self.n && y.len() == self.n, "vector length differs from the order");
        let b = self.bandwidth;
        y.fill(0.0);
        for i in 0..self.n {
            let row = &self.data[i * (b + 1)..(i + 1) * (b + 1)];
            let lo = i.saturating_sub(b);
            let mut sum = f(row[b]) * x[i];
            let xi = x[i];
            for j in lo..i {
                let a = f(row[b - (i - j)]);
                sum += a * x[j];
                y[j] += a * xi;
            }
            y[i] += sum;
        }
    }

    /// A·X for a dense n×p block X.
    pub fn mul_mat(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        assert_eq!(x.nrows(), self.n, "block height differs from the order");
        let mut out = DMatrix::zeros(self.n, x.ncols());
        for c in 0..x.ncols() {
            self.mul_vec(x.column(c).as_slice(), out.column_mut(c).as_mut_slice());
        }
        out
    }

    /// The Cholesky factor A = LLᵀ, or `None` if a pivot is not positive (A is not
    /// positive definite) or not finite.
    pub fn cholesky(&self) -> Option<BandedCholesky> {
        let (n, b) = (self.n, self.bandwidth);
        let mut l = self.clone();
        for i in 0..n {
            let lo = i.saturating_sub(b);
            for j in lo..=i {
                // s = a_ij − Σ_k l_ik l_jk over k < j inside both rows' bands.
                let k0 = lo.max(j.saturating_sub(b));
                let mut s = l.data[l.index(i, j)];
                for k in k0..j {
                    s -= l.data[l.index(i, k)] * l.data[l.index(j, k)];
                }
                let v = if i == j {
                    if !(s > 0.0 && s.is_finite()) {
                        return None;
                    }
                    s.sqrt()
                } else {
                    s / l.data[l.index(j, j)]
                };
                let idx = l.index(i, j);
                l.data[idx] = v;
            }
        }
        let inverse_diagonal = (0..n).map(|i| 1.0 / l.diagonal(i)).collect();
        Some(BandedCholesky { l, inverse_diagonal })
    }
}

/// The Cholesky factor L (lower, banded) of a symmetric positive definite [`SymBanded`].
#[derive(Debug, Clone, PartialEq)]
pub struct BandedCholesky {
    l: SymBanded,
    /// 1/L_ii: the solves multiply instead of dividing (a division's latency would set
    /// the pace of their row-by-row recurrences).
    inverse_diagonal: Vec<f64>,
}

impl BandedCholesky {
    /// Order n.
    pub fn dim(&self) -> usize {
        self.l.n
    }

    /// Entry (i, j) of L (zero above the diagonal and outside the band).
    pub fn l_entry(&self, i: usize, j: usize) -> f64 {
        if j > i || i - j > self.l.bandwidth { 0.0 } else { self.l.data[self.l.index(i, j)] }
    }

    /// Solves A·x = b in place (`b` becomes x).
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let (n, bw) = (self.l.n, self.l.bandwidth);
        assert_eq!(b.len(), n, "right-hand side length differs from the order");
        let (data, inverse_diagonal) = (&self.l.data, &self.inverse_diagonal);
        // L y = b, row by row.
        for i in 0..n {
            let row = &data[i * (bw + 1)..(i + 1) * (bw + 1)];
            let lo = i.saturating_sub(bw);
            let mut s = b[i];
            for j in lo..i {
                s -= row[bw - (i - j)] * b[j];
            }
            b[i] = s * inverse_diagonal[i];
        }
        // Lᵀ x = y, by columns of Lᵀ (rows of L), last to first.
        for i in (0..n).rev() {
            let row = &data[i * (bw + 1)..(i + 1) * (bw + 1)];
            let xi = b[i] * inverse_diagonal[i];
            b[i] = xi;
            let lo = i.saturating_sub(bw);
            for j in lo..i {
                b[j] -= row[bw - (i - j)] * xi;
            }
        }
    }

    /// A⁻¹·B for a dense n×p block B.
    pub fn solve_mat(&self, b: &DMatrix<f64>) -> DMatrix<f64> {
        let mut x = b.clone();
        for c in 0..x.ncols() {
            self.solve_in_place(x.column_mut(c).as_mut_slice());
        }
        x
    }
}
