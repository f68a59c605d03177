//! What building a bridge costs, estimated from its spec before the build (for the
//! memory check that runs before any heavy work).

use super::{BridgeSpec, DENSE_EIGEN_MAX_DOFS};

impl BridgeSpec {
    /// About how many FE DOFs the mesh will have: every element end, plus one node per
    /// section boundary inside a span, two DOFs (w, θ) each (supports not removed).
    pub fn estimated_fe_dofs(&self) -> f64 {
        2.0 * ((self.spans.len() * self.elements_per_span) as f64 + 1.0 + self.segments.len() as f64)
    }

    /// Peak memory of [`super::Bridge::build`], bytes, for n =
    /// [`Self::estimated_fe_dofs`]:
    /// - up to [`DENSE_EIGEN_MAX_DOFS`], the dense solve: about eight n × n matrices
    ///   (K, M, the Cholesky factor, the reduced matrix, eigenvectors, the static
    ///   flexibility, workspace); 576 MB estimated for 3002 DOFs against 568 MB peak
    ///   measured when every size was solved densely;
    /// - above, the banded solve: K, M and the factor of K (half-bandwidth 3, four
    ///   values a row each), and about eight n × p blocks, p = max(2·modes, modes + 8):
    ///   the Lanczos basis (at most max(4·modes, modes + 100) vectors) and the blocks of
    ///   the subspace iteration that follows it when it has not converged. 100-span
    ///   viaduct, 3901 DOFs, 50 modes: 25 MB estimated, 16 MB peak measured (`vbi modes`,
    ///   Lanczos converged at 128 vectors; 23 MB with the subspace iteration before).
    pub fn estimated_build_bytes(&self) -> f64 {
        let dofs = self.estimated_fe_dofs();
        if dofs <= DENSE_EIGEN_MAX_DOFS as f64 {
            return 8.0 * 8.0 * dofs * dofs;
        }
        let p = (2 * self.modes).max(self.modes + 8) as f64;
        8.0 * dofs * (3.0 * 4.0 + 8.0 * p)
    }
}
