//! What building a bridge costs, estimated from its spec before the build (for the
//! memory check that runs before any heavy work).

use super::BridgeSpec;

impl BridgeSpec {
    /// About how many FE DOFs the mesh will have: every element end, plus one node per
    /// section boundary inside a span, two DOFs (w, θ) each (supports not removed).
    pub fn estimated_fe_dofs(&self) -> f64 {
        2.0 * ((self.spans.len() * self.elements_per_span) as f64 + 1.0 + self.segments.len() as f64)
    }

    /// Peak memory of [`super::Bridge::build`], bytes: about eight dense n × n matrices
    /// (K, M, the Cholesky factor, the reduced matrix, eigenvectors, the static
    /// flexibility, workspace) for n = [`Self::estimated_fe_dofs`]. 576 MB estimated for
    /// 3002 DOFs against 568 MB peak measured (`vbi check`, 1499 elements).
    pub fn estimated_build_bytes(&self) -> f64 {
        let dofs = self.estimated_fe_dofs();
        8.0 * 8.0 * dofs * dofs
    }
}
