//! A bank of run-length hypotheses under one observation model, updated in O(d²) each.
//!
//! Every hypothesis holds the posterior of one candidate segment: regression coefficients
//! `M` (p×d), their covariance factor `V` (p×p), the square-root-free Cholesky factors of
//! the inverse-Wishart scale `Ψ = L D Lᵀ` (L unit lower triangular, packed by columns; D
//! diagonal) and `ln|Ψ|`. A new sample `x` with features `φ` gives the residual
//! `e = x − Mᵀφ` and `s = 1 + φᵀVφ`; the predictive is a Student-t with `ν − d + 1` degrees
//! of freedom, location `Mᵀφ` and scale `sΨ/(ν − d + 1)`. With `q = eᵀΨ⁻¹e` its log density
//! is
//!
//! `lnΓ((ν+1)/2) − lnΓ((ν−d+1)/2) − (d/2) ln π − (d/2) ln s − ½ ln|Ψ| − ((ν+1)/2) ln(1 + q/s)`
//!
//! and the update is the rank-one `Ψ ← Ψ + eeᵀ/s` (so `ln|Ψ|` grows by the same
//! `ln(1 + q/s)`, the matrix determinant lemma), `M ← M + g eᵀ`, `V ← V − g(Vφ)ᵀ` with gain
//! `g = Vφ/s`. The LDLᵀ rank-one update (Gill, Golub, Murray & Saunders 1974, method C1)
//! runs the forward substitution `L⁻¹e` that gives `q` in the same pass over the factor:
//! two multiply-adds per stored entry, one division per column, no square root, and no
//! inverse or determinant is ever formed.

use super::prior::{Covariance, ModelSpec, Trend};

/// Packed length of the strictly lower triangle of order `d`.
fn strict_len(d: usize) -> usize {
    d * d.saturating_sub(1) / 2
}

/// Replaces the factors `L D Lᵀ` of Ψ (L unit lower triangular, strictly lower part packed
/// by columns in `lower`, D in `diag`) by those of `Ψ + α wwᵀ`, and returns `wᵀΨ⁻¹w` for
/// the old Ψ. `w` is used as scratch. Compiled for AVX2+FMA too, chosen at run time.
#[multiversion::multiversion(targets("x86_64+avx2+fma", "aarch64+neon"))]
fn ldl_rank_one_update(lower: &mut [f64], diag: &mut [f64], w: &mut [f64], mut alpha: f64) -> f64 {
    let d = diag.len();
    let mut q = 0.0;
    let mut off = 0;
    for j in 0..d {
        let p = w[j];
        let dj = diag[j];
        let p2 = p * p;
        q += p2 / dj;
        let dbar = dj + alpha * p2;
        let gamma = alpha * p / dbar;
        alpha *= dj / dbar;
        diag[j] = dbar;
        let len = d - 1 - j;
        let col = &mut lower[off..off + len];
        for (l, wi) in col.iter_mut().zip(w[j + 1..].iter_mut()) {
            *wi -= p * *l;
            *l += gamma * *wi;
        }
        off += len;
    }
    q
}

/// Per-sample-count constants of the predictive density.
#[derive(Debug, Clone, Copy)]
struct CountConstants {
    /// `lnΓ((a + k)/2) − lnΓ(a/2) − (k/2) ln π` with `a` the marginal degrees of freedom and
    /// `k = d` (full model) or `k = 1` (each dimension of the diagonal model).
    log_norm: f64,
    /// The exponent `(a + k)/2`.
    power: f64,
    /// `ln s` for the constant-mean model, where `s = 1 + 1/(κ₀ + n)` depends on the count
    /// only (unused by the trend model).
    log_s: f64,
}

/// The bank of hypotheses of one observation model.
#[derive(Debug, Clone)]
pub(crate) struct HypothesisBank {
    d: usize,
    p: usize,
    covariance: Covariance,
    time_scale: f64,
    /// Prior coefficients M₀ (p×d, row-major) and V₀ (p×p).
    m0: Vec<f64>,
    v0: Vec<f64>,
    /// Prior factors of Ψ₀ in the per-hypothesis layout of `psi`, and `log_det` entries.
    psi0: Vec<f64>,
    log_det0: Vec<f64>,
    /// Marginal degrees of freedom of the prior, ν₀ − d + 1.
    dof0: f64,
    constants: Vec<CountConstants>,
    // Per hypothesis, structure of arrays.
    count: Vec<u32>,
    m: Vec<f64>,
    v: Vec<f64>,
    /// Full: D (d values) then the strictly lower part of L packed by columns.
    /// Diagonal: Ψ's diagonal.
    psi: Vec<f64>,
    /// Full: ln|Ψ|. Diagonal: ln Ψ_jj per dimension.
    log_det: Vec<f64>,
    // Scratch.
    e: Vec<f64>,
    w: Vec<f64>,
}

impl HypothesisBank {
    pub(crate) fn new(spec: &ModelSpec) -> Self {
        let prior = &spec.prior;
        let d = prior.dim();
        let (p, time_scale, slope_kappa) = match spec.trend {
            Trend::Constant => (1, 1.0, 0.0),
            Trend::Linear {
                time_scale,
                slope_kappa,
            } => (2, time_scale, slope_kappa),
        };
        let mut m0 = vec![0.0; p * d];
        m0[..d].copy_from_slice(prior.mean());
        let mut v0 = vec![0.0; p * p];
        v0[0] = 1.0 / prior.kappa();
        if p == 2 {
            v0[3] = 1.0 / slope_kappa;
        }
        let scale = prior.scale();
        let (psi0, log_det0) = match spec.covariance {
            Covariance::Full => {
                let matrix = nalgebra::DMatrix::from_row_slice(d, d, scale);
                // The prior's constructor checked positive definiteness.
                let l = nalgebra::Cholesky::new(matrix)
                    .map(|c| c.l())
                    .unwrap_or_else(|| nalgebra::DMatrix::identity(d, d));
                let mut psi = Vec::with_capacity(d + strict_len(d));
                psi.extend((0..d).map(|k| l[(k, k)] * l[(k, k)]));
                for k in 0..d {
                    psi.extend((k + 1..d).map(|i| l[(i, k)] / l[(k, k)]));
                }
                let log_det = psi[..d].iter().map(|dk| dk.ln()).sum();
                (psi, vec![log_det])
            }
            Covariance::Diagonal => {
                let diag: Vec<f64> = (0..d).map(|i| scale[i * d + i]).collect();
                let logs = diag.iter().map(|v| v.ln()).collect();
                (diag, logs)
            }
        };
        Self {
            d,
            p,
            covariance: spec.covariance,
            time_scale,
            m0,
            v0,
            psi0,
            log_det0,
            dof0: prior.dof() - d as f64 + 1.0,
            constants: Vec::new(),
            count: Vec::new(),
            m: Vec::new(),
            v: Vec::new(),
            psi: Vec::new(),
            log_det: Vec::new(),
            e: vec![0.0; d],
            w: vec![0.0; d],
        }
    }

    pub(crate) fn len(&self) -> usize {
        self.count.len()
    }

    /// Appends a hypothesis holding the prior (a segment that has seen no sample).
    pub(crate) fn push_prior(&mut self) {
        self.count.push(0);
        self.m.extend_from_slice(&self.m0);
        self.v.extend_from_slice(&self.v0);
        self.psi.extend_from_slice(&self.psi0);
        self.log_det.extend_from_slice(&self.log_det0);
    }

    /// Keeps the hypotheses whose flag is set, in order.
    pub(crate) fn retain(&mut self, keep: &[bool]) {
        let (pd, pp) = (self.p * self.d, self.p * self.p);
        let (psi_len, det_len) = (self.psi0.len(), self.log_det0.len());
        let mut dst = 0;
        for (src, &k) in keep.iter().enumerate() {
            if !k {
                continue;
            }
            if dst != src {
                self.count[dst] = self.count[src];
                self.m.copy_within(src * pd..(src + 1) * pd, dst * pd);
                self.v.copy_within(src * pp..(src + 1) * pp, dst * pp);
                self.psi
                    .copy_within(src * psi_len..(src + 1) * psi_len, dst * psi_len);
                self.log_det
                    .copy_within(src * det_len..(src + 1) * det_len, dst * det_len);
            }
            dst += 1;
        }
        self.count.truncate(dst);
        self.m.truncate(dst * pd);
        self.v.truncate(dst * pp);
        self.psi.truncate(dst * psi_len);
        self.log_det.truncate(dst * det_len);
    }

    /// Extends the table of per-count constants to cover `max_count`.
    fn ensure_constants(&mut self, max_count: usize) {
        let k = match self.covariance {
            Covariance::Full => self.d as f64,
            Covariance::Diagonal => 1.0,
        };
        while self.constants.len() <= max_count {
            let a = self.dof0 + self.constants.len() as f64;
            let log_norm = libm::lgamma((a + k) / 2.0)
                - libm::lgamma(a / 2.0)
                - k / 2.0 * std::f64::consts::PI.ln();
            let n = self.constants.len() as f64;
            let log_s = (1.0 + 1.0 / (1.0 / self.v0[0] + n)).ln();
            self.constants.push(CountConstants {
                log_norm,
                power: (a + k) / 2.0,
                log_s,
            });
        }
    }

    /// Writes the log predictive density of `x` under every hypothesis into `out`, then adds
    /// `x` to each. `ages[i]` is the number of time steps since hypothesis i's segment began
    /// (the trend feature); `x` must be free of NaN.
    pub(crate) fn predict_and_update(&mut self, x: &[f64], ages: &[usize], out: &mut [f64]) {
        let (d, p) = (self.d, self.p);
        let (pd, pp) = (p * d, p * p);
        let (psi_len, det_len) = (self.psi0.len(), self.log_det0.len());
        let max_count = self.count.iter().copied().max().unwrap_or(0) as usize;
        self.ensure_constants(max_count);
        let half_d = 0.5 * d as f64;
        for i in 0..self.len() {
            let consts = self.constants[self.count[i] as usize];
            let m = &mut self.m[i * pd..(i + 1) * pd];
            let v = &mut self.v[i * pp..(i + 1) * pp];
            // Residual e = x − Mᵀφ; vphi = Vφ; s = 1 + φᵀVφ.
            let (vphi, s, log_s) = if p == 1 {
                for ((ej, xj), mj) in self.e.iter_mut().zip(x).zip(&m[..d]) {
                    *ej = xj - mj;
                }
                ([v[0], 0.0], 1.0 + v[0], consts.log_s)
            } else {
                let tau = ages[i] as f64 / self.time_scale;
                let (intercept, slope) = m.split_at(d);
                for (((ej, xj), a), b) in self.e.iter_mut().zip(x).zip(intercept).zip(slope) {
                    *ej = xj - a - b * tau;
                }
                let vphi = [v[0] + v[1] * tau, v[2] + v[3] * tau];
                let s = 1.0 + vphi[0] + tau * vphi[1];
                (vphi, s, s.ln())
            };
            let psi = &mut self.psi[i * psi_len..(i + 1) * psi_len];
            let log_det = &mut self.log_det[i * det_len..(i + 1) * det_len];
            out[i] = match self.covariance {
                Covariance::Full => {
                    self.w.copy_from_slice(&self.e);
                    let (diag, lower) = psi.split_at_mut(d);
                    let q = ldl_rank_one_update(lower, diag, &mut self.w, 1.0 / s);
                    // ln rather than ln_1p: q/s is never so small that the absolute error (1e-16) matters,
                    // and ln is several times faster.
                    let growth = (1.0 + q / s).ln();
                    let lp =
                        consts.log_norm - half_d * log_s - 0.5 * log_det[0] - consts.power * growth;
                    log_det[0] += growth;
                    lp
                }
                Covariance::Diagonal => {
                    let mut lp = d as f64 * (consts.log_norm - 0.5 * log_s);
                    for ((ej, psi_j), log_j) in
                        self.e.iter().zip(psi.iter_mut()).zip(log_det.iter_mut())
                    {
                        let r = ej * ej / s;
                        let growth = (1.0 + r / *psi_j).ln();
                        lp -= 0.5 * *log_j + consts.power * growth;
                        *psi_j += r;
                        *log_j += growth;
                    }
                    lp
                }
            };
            // Coefficients: g = Vφ/s; M += g eᵀ; V −= g (Vφ)ᵀ.
            for a in 0..p {
                let g = vphi[a] / s;
                for (mj, ej) in m[a * d..(a + 1) * d].iter_mut().zip(&self.e) {
                    *mj += g * ej;
                }
                for b in 0..p {
                    v[a * p + b] -= g * vphi[b];
                }
            }
            self.count[i] += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ldl_update_matches_a_fresh_factorisation_and_returns_the_quadratic_form() {
        let d = 5;
        let a = nalgebra::DMatrix::from_fn(d, d, |i, j| {
            if i == j {
                3.0 + i as f64
            } else {
                0.3 / (1.0 + (i + j) as f64)
            }
        });
        let w: Vec<f64> = (0..d).map(|i| 0.7 - 0.3 * i as f64).collect();
        let alpha = 0.8;
        let wv = nalgebra::DVector::from_column_slice(&w);
        let updated = &a + &wv * wv.transpose() * alpha;
        let factor = |m: &nalgebra::DMatrix<f64>| {
            let l = nalgebra::Cholesky::new(m.clone()).expect("spd").l();
            let diag: Vec<f64> = (0..d).map(|k| l[(k, k)] * l[(k, k)]).collect();
            let lower: Vec<f64> = (0..d)
                .flat_map(|k| ((k + 1)..d).map(move |i| (i, k)))
                .map(|(i, k)| l[(i, k)] / l[(k, k)])
                .collect();
            (diag, lower)
        };
        let (mut diag, mut lower) = factor(&a);
        let mut scratch = w.clone();
        let q = ldl_rank_one_update(&mut lower, &mut diag, &mut scratch, alpha);
        let expected_q =
            (wv.transpose() * a.clone().try_inverse().expect("invertible") * &wv)[(0, 0)];
        assert!((q - expected_q).abs() < 1e-12);
        let (want_diag, want_lower) = factor(&updated);
        for (got, want) in diag
            .iter()
            .chain(&lower)
            .zip(want_diag.iter().chain(&want_lower))
        {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
    }
}
