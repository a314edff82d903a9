//! A bank of run-length hypotheses under one observation model, updated in O(d²) each.
//!
//! Every hypothesis holds the posterior of one candidate segment: regression coefficients
//! `M` (p×d), their covariance factor `V` (p×p), the Cholesky factor `L` of the
//! inverse-Wishart scale `Ψ = LLᵀ` (packed, column-major lower triangle) and `log|Ψ|`.
//! A new sample `x` with features `φ` gives the residual `e = x − Mᵀφ` and `s = 1 + φᵀVφ`;
//! the predictive is a Student-t with `ν − d + 1` degrees of freedom, location `Mᵀφ` and
//! scale `sΨ/(ν − d + 1)`. With `z = L⁻¹e` its log density is
//!
//! `lnΓ((ν+1)/2) − lnΓ((ν−d+1)/2) − (d/2) ln π − (d/2) ln s − ½ ln|Ψ| − ((ν+1)/2) ln(1 + |z|²/s)`
//!
//! and the update is the rank-one `Ψ ← Ψ + eeᵀ/s` (so `ln|Ψ|` grows by the same
//! `ln(1 + |z|²/s)`), `M ← M + g eᵀ`, `V ← V − g(Vφ)ᵀ` with gain `g = Vφ/s`. No inverse and no
//! determinant is ever formed.

use super::prior::{Covariance, ModelSpec, Trend};

/// Packed length of a lower triangle of order `d`.
fn packed_len(d: usize) -> usize {
    d * (d + 1) / 2
}

/// Solves `L z = b` in place for a packed column-major lower-triangular `L`.
fn forward_solve(packed: &[f64], d: usize, z: &mut [f64]) {
    let mut off = 0;
    for k in 0..d {
        let col = &packed[off..off + d - k];
        let zk = z[k] / col[0];
        z[k] = zk;
        for (zi, lik) in z[k + 1..].iter_mut().zip(&col[1..]) {
            *zi -= lik * zk;
        }
        off += d - k;
    }
}

/// Replaces `L` by the Cholesky factor of `LLᵀ + wwᵀ`; `w` is used as scratch.
fn rank_one_update(packed: &mut [f64], d: usize, w: &mut [f64]) {
    let mut off = 0;
    for k in 0..d {
        let col = &mut packed[off..off + d - k];
        let lkk = col[0];
        let wk = w[k];
        let r = lkk.hypot(wk);
        let c = r / lkk;
        let s = wk / lkk;
        let inv_c = 1.0 / c;
        col[0] = r;
        for (lik, wi) in col[1..].iter_mut().zip(w[k + 1..].iter_mut()) {
            let l_new = (*lik + s * *wi) * inv_c;
            *wi = c * *wi - s * l_new;
            *lik = l_new;
        }
        off += d - k;
    }
}

/// Per-sample-count constants of the predictive density.
#[derive(Debug, Clone, Copy)]
struct CountConstants {
    /// `lnΓ(a/2 + d/2) − lnΓ(a/2) − (d/2) ln π` for the full model (a = marginal dof), or the
    /// univariate version for the diagonal model.
    log_norm: f64,
    /// The exponent `(a + d)/2` (full) or `(a + 1)/2` (diagonal).
    power: f64,
}

/// The bank of hypotheses of one observation model.
#[derive(Debug, Clone)]
pub(crate) struct HypothesisBank {
    d: usize,
    p: usize,
    covariance: Covariance,
    time_scale: f64,
    /// Prior coefficients M₀ (p×d, row-major), V₀ (p×p), Ψ₀'s factor and log-determinant.
    m0: Vec<f64>,
    v0: Vec<f64>,
    psi0: Vec<f64>,
    log_det0: f64,
    /// Marginal degrees of freedom of the prior, ν₀ − d + 1.
    dof0: f64,
    constants: Vec<CountConstants>,
    // Per hypothesis, structure of arrays.
    count: Vec<u32>,
    m: Vec<f64>,
    v: Vec<f64>,
    /// Full: packed Cholesky factor of Ψ. Diagonal: Ψ's diagonal.
    psi: Vec<f64>,
    /// Full: ln|Ψ| per hypothesis. Diagonal: ln Ψ_jj per dimension.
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
                let mut packed = Vec::with_capacity(packed_len(d));
                let mut log_det = 0.0;
                for k in 0..d {
                    log_det += 2.0 * l[(k, k)].ln();
                    for i in k..d {
                        packed.push(l[(i, k)]);
                    }
                }
                (packed, log_det)
            }
            Covariance::Diagonal => {
                let diag: Vec<f64> = (0..d).map(|i| scale[i * d + i]).collect();
                let log_det = 0.0; // per-dimension logs live in `log_det` per hypothesis
                (diag, log_det)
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
        match self.covariance {
            Covariance::Full => self.log_det.push(self.log_det0),
            Covariance::Diagonal => {
                let d = self.d;
                let start = self.psi.len() - d;
                for j in 0..d {
                    let l = self.psi[start + j].ln();
                    self.log_det.push(l);
                }
            }
        }
    }

    /// Keeps the hypotheses whose flag is set, in order.
    pub(crate) fn retain(&mut self, keep: &[bool]) {
        let (pd, pp) = (self.p * self.d, self.p * self.p);
        let psi_len = self.psi_len();
        let det_len = self.det_len();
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

    fn psi_len(&self) -> usize {
        match self.covariance {
            Covariance::Full => packed_len(self.d),
            Covariance::Diagonal => self.d,
        }
    }

    fn det_len(&self) -> usize {
        match self.covariance {
            Covariance::Full => 1,
            Covariance::Diagonal => self.d,
        }
    }

    fn constants_for(&mut self, count: u32) -> CountConstants {
        let n = count as usize;
        while self.constants.len() <= n {
            let a = self.dof0 + self.constants.len() as f64;
            let k = match self.covariance {
                Covariance::Full => self.d as f64,
                Covariance::Diagonal => 1.0,
            };
            let log_norm = libm::lgamma((a + k) / 2.0)
                - libm::lgamma(a / 2.0)
                - k / 2.0 * std::f64::consts::PI.ln();
            self.constants.push(CountConstants {
                log_norm,
                power: (a + k) / 2.0,
            });
        }
        self.constants[n]
    }

    /// Writes the log predictive density of `x` under every hypothesis into `out`, then adds
    /// `x` to each. `ages[i]` is the number of time steps since hypothesis i's segment began
    /// (the trend feature); `x` must be free of NaN.
    pub(crate) fn predict_and_update(&mut self, x: &[f64], ages: &[usize], out: &mut [f64]) {
        let (d, p) = (self.d, self.p);
        let (pd, pp) = (p * d, p * p);
        let psi_len = self.psi_len();
        let det_len = self.det_len();
        for i in 0..self.len() {
            let consts = self.constants_for(self.count[i]);
            let tau = ages[i] as f64 / self.time_scale;
            let phi = [1.0, tau];
            let phi = &phi[..p];
            let m = &mut self.m[i * pd..(i + 1) * pd];
            let v = &mut self.v[i * pp..(i + 1) * pp];
            // Residual e = x − Mᵀφ.
            for (j, ej) in self.e.iter_mut().enumerate() {
                let mut mean = m[j];
                if p == 2 {
                    mean += m[d + j] * tau;
                }
                *ej = x[j] - mean;
            }
            // vphi = Vφ, s = 1 + φᵀVφ.
            let mut vphi = [0.0; 2];
            for a in 0..p {
                vphi[a] = (0..p).map(|b| v[a * p + b] * phi[b]).sum();
            }
            let s = 1.0 + (0..p).map(|a| phi[a] * vphi[a]).sum::<f64>();
            let psi = &mut self.psi[i * psi_len..(i + 1) * psi_len];
            let log_det = &mut self.log_det[i * det_len..(i + 1) * det_len];
            out[i] = match self.covariance {
                Covariance::Full => {
                    self.w.copy_from_slice(&self.e);
                    forward_solve(psi, d, &mut self.w);
                    let q: f64 = self.w.iter().map(|z| z * z).sum();
                    let growth = (q / s).ln_1p();
                    let lp = consts.log_norm
                        - 0.5 * d as f64 * s.ln()
                        - 0.5 * log_det[0]
                        - consts.power * growth;
                    log_det[0] += growth;
                    let root = 1.0 / s.sqrt();
                    for (wj, ej) in self.w.iter_mut().zip(&self.e) {
                        *wj = ej * root;
                    }
                    rank_one_update(psi, d, &mut self.w);
                    lp
                }
                Covariance::Diagonal => {
                    let mut lp = d as f64 * (consts.log_norm - 0.5 * s.ln());
                    for j in 0..d {
                        let ej = self.e[j];
                        let growth = (ej * ej / (s * psi[j])).ln_1p();
                        lp -= 0.5 * log_det[j] + consts.power * growth;
                        psi[j] += ej * ej / s;
                        log_det[j] += growth;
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

    fn packed_from(l: &nalgebra::DMatrix<f64>) -> Vec<f64> {
        let d = l.nrows();
        let mut out = Vec::new();
        for k in 0..d {
            for i in k..d {
                out.push(l[(i, k)]);
            }
        }
        out
    }

    #[test]
    fn rank_one_update_matches_a_fresh_factorisation() {
        let d = 5;
        let a = nalgebra::DMatrix::from_fn(d, d, |i, j| {
            if i == j {
                3.0 + i as f64
            } else {
                0.3 / (1.0 + (i + j) as f64)
            }
        });
        let w: Vec<f64> = (0..d).map(|i| 0.7 - 0.3 * i as f64).collect();
        let wv = nalgebra::DVector::from_column_slice(&w);
        let expected = nalgebra::Cholesky::new(&a + &wv * wv.transpose())
            .expect("spd")
            .l();
        let mut packed = packed_from(&nalgebra::Cholesky::new(a).expect("spd").l());
        let mut scratch = w.clone();
        rank_one_update(&mut packed, d, &mut scratch);
        for (got, want) in packed.iter().zip(packed_from(&expected)) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
    }

    #[test]
    fn forward_solve_inverts_the_factor() {
        let d = 4;
        let a = nalgebra::DMatrix::from_fn(d, d, |i, j| if i == j { 2.0 } else { 0.5 });
        let l = nalgebra::Cholesky::new(a).expect("spd").l();
        let b = [1.0, -2.0, 0.5, 3.0];
        let mut z = b;
        forward_solve(&packed_from(&l), d, &mut z);
        let back = &l * nalgebra::DVector::from_column_slice(&z);
        for (x, y) in back.iter().zip(b) {
            assert!((x - y).abs() < 1e-12);
        }
    }
}
