//! The structured Gauss–Newton step of multiple shooting with continuity, in time
//! and memory linear in the length of the logs.
//!
//! The linearised problem of one iteration is
//!
//! ```text
//! min  Σ_s ½‖r_s + J_s [δp; δx_s]‖²  +  Σ_s ½‖w_s‖²
//! s.t. δx_{s+1} = A_s δx_s + B_s δp − d_s + L_s w_s
//! ```
//!
//! over the parameter step δp, the segment-state steps δx_s and the whitened process
//! noise w_s of each continuity defect d_s = x_{s+1} − φ_s(x_s, p) (L_s L_sᵀ = Q_s, the
//! defect's covariance). It is solved by dynamic programming backwards along each log
//! (a Riccati recursion, as a Rauch–Tung–Striebel smoother in information form): each
//! step eliminates one w_s, whose Hessian block I + L_sᵀ P L_s is positive definite for
//! every Q_s ≥ 0. Q_s = 0 is therefore the equality-constrained (single-shooting) limit
//! and a large Q_s frees the segments. What is left at the first segment is a quadratic
//! in (δp, δx_0); δx_0 is eliminated too, and the logs' Schur complements onto the
//! parameters are summed: the reduced Gauss–Newton matrix of the parameters, whose
//! inverse is their covariance. No matrix of all unknowns is formed.
//!
//! The eliminated pivots also give log det of the whole Gauss–Newton matrix of the states,
//! for the Laplace approximation of the likelihood of Q (see `noise`).

use nalgebra::{DMatrix, DVector};
use std::ops::AddAssign as _;

/// One segment's data for the step: its linearisation in the scaled parameters.
pub(crate) struct SegmentModel<'a> {
    /// ½ Σ r² of the measurements.
    pub cost: f64,
    /// Gradient over (scaled parameters, state unknowns).
    pub g: &'a [f64],
    /// Gauss–Newton matrix over the same directions, row-major.
    pub h: &'a [f64],
    /// Number of state unknowns nx.
    pub nx: usize,
    /// Marquardt scale of each state unknown (the step is damped by λ times it); empty: the
    /// diagonal of `h`.
    pub damping: &'a [f64],
    /// For a segment followed by another: (defect d, Jacobian [B | A] row-major nx × (np + nx), L).
    pub link: Option<(&'a [f64], &'a [f64], &'a DMatrix<f64>)>,
}

/// The step and what it predicts.
pub(crate) struct Step {
    /// Step of the scaled parameters.
    pub dp: DVector<f64>,
    /// Step of each segment's state unknowns, in segment order.
    pub dx: Vec<DVector<f64>>,
    /// Value of the (damped) quadratic model at the step.
    pub model: f64,
    /// log det of the states' Gauss–Newton matrix (with the process-noise normalisation:
    /// Σ log det(I + Lᵀ P L) over the defects plus log det of each first state's block).
    pub logdet: f64,
    /// The reduced Gauss–Newton matrix of the scaled parameters (states eliminated), undamped.
    pub reduced: DMatrix<f64>,
}

/// Forward-pass gains of one eliminated block: w (or δx_0) = −(K [δp; δx] + k).
struct Gain {
    k_mat: DMatrix<f64>,
    k_vec: DVector<f64>,
}

/// Solves the linearised problem for the segments `segs` (grouped by log in order,
/// `logs[i]` the range of log i), with Marquardt damping `lambda` on the diagonal
/// (`p_damping` for the parameters, the local Gauss–Newton diagonal for the states).
/// `want_step`: whether to run the forward pass (the noise search needs only the value).
///
/// Returns `None` when a pivot is not positive definite (a state or parameter the
/// data leave undetermined at this damping).
pub(crate) fn solve(
    np: usize,
    segs: &[SegmentModel<'_>],
    logs: &[std::ops::Range<usize>],
    lambda: f64,
    p_damping: &DVector<f64>,
    want_step: bool,
) -> Option<Step> {
    let mut reduced = DMatrix::<f64>::zeros(np, np);
    let mut reduced_gradient = DVector::<f64>::zeros(np);
    let mut constant = 0.0;
    let mut logdet = 0.0;
    let mut gains: Vec<Option<Gain>> = if want_step { (0..segs.len()).map(|_| None).collect() } else { Vec::new() };
    let mut first_gains: Vec<Gain> = Vec::with_capacity(logs.len());
    for range in logs {
        let last = range.end - 1;
        // V over [δp; δx] of the current segment.
        let (mut vm, mut vq, mut vc) = local(np, &segs[last], lambda);
        for s in (range.start..last).rev() {
            let seg = &segs[s];
            let (d, jac, l) = seg.link?;
            let nx = seg.nx;
            let ny = segs[s + 1].nx;
            let nl = np + nx;
            let nu = nl + ny;
            // [δp; δy] = E u + e0, u = [δp; δx; w].
            let mut e = DMatrix::<f64>::zeros(np + ny, nu);
            for i in 0..np {
                e[(i, i)] = 1.0;
            }
            for r in 0..ny {
                for c in 0..nl {
                    e[(np + r, c)] = jac[r * nl + c];
                }
                for c in 0..ny {
                    e[(np + r, nl + c)] = l[(r, c)];
                }
            }
            let mut e0 = DVector::<f64>::zeros(np + ny);
            for r in 0..ny {
                e0[np + r] = -d[r];
            }
            let ye = &vm * &e;
            let mut hu = e.transpose() * &ye;
            let ym_e0 = &vm * &e0;
            let mut gu = e.transpose() * (&ym_e0 + &vq);
            let cu = 0.5 * e0.dot(&ym_e0) + vq.dot(&e0) + vc;
            let (lh, lg, lc) = local(np, seg, lambda);
            hu.view_mut((0, 0), (nl, nl)).add_assign(&lh);
            for i in 0..ny {
                hu[(nl + i, nl + i)] += 1.0;
            }
            gu.rows_mut(0, nl).add_assign(&lg);
            let hww = hu.view((nl, nl), (ny, ny)).into_owned();
            let ch = hww.cholesky()?;
            logdet += 2.0 * ch.l_dirty().diagonal().iter().take(ny).map(|v| v.ln()).sum::<f64>();
            let hwa = hu.view((nl, 0), (ny, nl)).into_owned();
            let gw = gu.rows(nl, ny).into_owned();
            let kmat = ch.solve(&hwa);
            let kvec = ch.solve(&gw);
            vm = hu.view((0, 0), (nl, nl)) - hwa.transpose() * &kmat;
            // Round-off would otherwise let the recursion drift from symmetry.
            vm = 0.5 * (&vm + vm.transpose());
            vq = gu.rows(0, nl) - hwa.transpose() * &kvec;
            vc = cu + lc - 0.5 * gw.dot(&kvec);
            if want_step {
                gains[s] = Some(Gain { k_mat: kmat, k_vec: kvec });
            }
        }
        // Eliminate the first segment's state.
        let nx = segs[range.start].nx;
        let hxx = vm.view((np, np), (nx, nx)).into_owned();
        let ch = hxx.cholesky()?;
        logdet += 2.0 * ch.l_dirty().diagonal().iter().take(nx).map(|v| v.ln()).sum::<f64>();
        let hxp = vm.view((np, 0), (nx, np)).into_owned();
        let gx = vq.rows(np, nx).into_owned();
        let k0 = ch.solve(&hxp);
        let kv0 = ch.solve(&gx);
        reduced += vm.view((0, 0), (np, np)) - hxp.transpose() * &k0;
        reduced_gradient += vq.rows(0, np) - hxp.transpose() * &kv0;
        constant += vc - 0.5 * gx.dot(&kv0);
        first_gains.push(Gain { k_mat: k0, k_vec: kv0 });
    }
    let mut damped = reduced.clone();
    for i in 0..np {
        damped[(i, i)] += lambda * p_damping[i];
    }
    let (dp, model) = if np == 0 {
        (DVector::zeros(0), constant)
    } else {
        let ch = damped.cholesky()?;
        let dp = -ch.solve(&reduced_gradient);
        let model = constant + 0.5 * reduced_gradient.dot(&dp);
        (dp, model)
    };
    let mut dx = Vec::new();
    if want_step {
        dx = vec![DVector::zeros(0); segs.len()];
        for (li, range) in logs.iter().enumerate() {
            let g0 = &first_gains[li];
            let mut x = -(&g0.k_mat * &dp + &g0.k_vec);
            for s in range.start..range.end {
                if s + 1 < range.end {
                    let seg = &segs[s];
                    let (d, jac, l) = seg.link?;
                    let nx = seg.nx;
                    let ny = segs[s + 1].nx;
                    let nl = np + nx;
                    let mut a = DVector::zeros(nl);
                    a.rows_mut(0, np).copy_from(&dp);
                    a.rows_mut(np, nx).copy_from(&x);
                    let gain = gains[s].as_ref()?;
                    let w = -(&gain.k_mat * &a + &gain.k_vec);
                    let mut y = DVector::zeros(ny);
                    for r in 0..ny {
                        let mut v = -d[r];
                        for c in 0..nl {
                            v += jac[r * nl + c] * a[c];
                        }
                        for c in 0..ny {
                            v += l[(r, c)] * w[c];
                        }
                        y[r] = v;
                    }
                    dx[s] = x;
                    x = y;
                } else {
                    dx[s] = x.clone();
                }
            }
        }
    }
    Some(Step { dp, dx, model, logdet, reduced })
}

/// The segment's own quadratic over [δp; δx]: Gauss–Newton matrix with the states'
/// diagonal damped by `lambda` × their Marquardt scale, gradient and constant.
fn local(np: usize, seg: &SegmentModel<'_>, lambda: f64) -> (DMatrix<f64>, DVector<f64>, f64) {
    let n = np + seg.nx;
    let mut h = DMatrix::from_row_slice(n, n, seg.h);
    for i in np..n {
        let d = seg.damping.get(i - np).copied().unwrap_or(h[(i, i)]);
        h[(i, i)] += lambda * d.max(1e-12);
    }
    (h, DVector::from_column_slice(seg.g), seg.cost)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dense reference: the same linearised problem written over all unknowns
    /// (δp, every δx_s, every w_s) and solved at once.
    fn dense(np: usize, segs: &[SegmentModel<'_>]) -> (DVector<f64>, Vec<DVector<f64>>, f64) {
        // Eliminate the constraints by substitution: unknowns u = [δp, δx_0, w_0, …, w_{S−2}].
        let nx = segs[0].nx;
        let n = np + nx + nx * (segs.len() - 1);
        let mut hh = DMatrix::<f64>::zeros(n, n);
        let mut gg = DVector::<f64>::zeros(n);
        let mut cc = 0.0;
        // δx_s = M_s u + m_s
        let mut m = DMatrix::<f64>::zeros(nx, n);
        for i in 0..nx {
            m[(i, np + i)] = 1.0;
        }
        let mut mv = DVector::<f64>::zeros(nx);
        for (s, seg) in segs.iter().enumerate() {
            let nl = np + nx;
            // [δp; δx_s] = T u + t
            let mut t = DMatrix::<f64>::zeros(nl, n);
            for i in 0..np {
                t[(i, i)] = 1.0;
            }
            t.view_mut((np, 0), (nx, n)).copy_from(&m);
            let mut tv = DVector::<f64>::zeros(nl);
            tv.rows_mut(np, nx).copy_from(&mv);
            let h = DMatrix::from_row_slice(nl, nl, seg.h);
            let g = DVector::from_column_slice(seg.g);
            hh += t.transpose() * &h * &t;
            gg += t.transpose() * (&h * &tv + &g);
            cc += seg.cost + 0.5 * tv.dot(&(&h * &tv)) + g.dot(&tv);
            if let Some((d, jac, l)) = seg.link {
                let j = DMatrix::from_row_slice(nx, nl, jac);
                let wcol = np + nx + nx * s;
                for i in 0..nx {
                    hh[(wcol + i, wcol + i)] += 1.0;
                }
                let mut mn = &j * &t;
                let mut lw = DMatrix::<f64>::zeros(nx, n);
                lw.view_mut((0, wcol), (nx, nx)).copy_from(l);
                mn += lw;
                mv = &j * &tv - DVector::from_column_slice(d);
                m = mn;
            }
        }
        let u = -hh.clone().cholesky().unwrap().solve(&gg);
        let value = cc + 0.5 * gg.dot(&u);
        // States back from u.
        let mut xs = Vec::new();
        let mut x = u.rows(np, nx).into_owned();
        for (s, seg) in segs.iter().enumerate() {
            xs.push(x.clone());
            if let Some((d, jac, l)) = seg.link {
                let j = DMatrix::from_row_slice(nx, np + nx, jac);
                let mut a = DVector::zeros(np + nx);
                a.rows_mut(0, np).copy_from(&u.rows(0, np));
                a.rows_mut(np, nx).copy_from(&x);
                let w = u.rows(np + nx + nx * s, nx).into_owned();
                x = &j * a - DVector::from_column_slice(d) + l * w;
            }
        }
        (u.rows(0, np).into_owned(), xs, value)
    }

    #[test]
    // `&[0..count]` is one chain of all the segments, a slice of one range, as `solve` takes it.
    #[allow(clippy::single_range_in_vec_init)]
    fn the_recursion_gives_the_dense_solution() {
        let (np, nx, count) = (2, 3, 5);
        let n = np + nx;
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut hs = Vec::new();
        let mut gs = Vec::new();
        let mut ds = Vec::new();
        let mut js = Vec::new();
        let mut ls = Vec::new();
        for _ in 0..count {
            let a = DMatrix::from_fn(n + 2, n, |_, _| rnd());
            let h = a.transpose() * a;
            hs.push(h.transpose().as_slice().to_vec());
            gs.push((0..n).map(|_| rnd()).collect::<Vec<_>>());
            ds.push((0..nx).map(|_| rnd()).collect::<Vec<_>>());
            js.push((0..nx * n).map(|_| rnd() + if rnd() > 0.0 { 0.5 } else { 0.0 }).collect::<Vec<_>>());
            ls.push(DMatrix::from_fn(
                nx,
                nx,
                |r, c| if r >= c { 0.3 * rnd() + if r == c { 0.5 } else { 0.0 } } else { 0.0 },
            ));
        }
        let segs: Vec<SegmentModel<'_>> = (0..count)
            .map(|s| SegmentModel {
                cost: 1.0,
                g: &gs[s],
                h: &hs[s],
                nx,
                damping: &[],
                link: (s + 1 < count).then(|| (&ds[s][..], &js[s][..], &ls[s])),
            })
            .collect();
        let step = solve(np, &segs, &[0..count], 0.0, &DVector::zeros(np), true).unwrap();
        let (dp, dx, value) = dense(np, &segs);
        assert!((&step.dp - &dp).norm() < 1e-9 * (1.0 + dp.norm()), "{} vs {}", step.dp, dp);
        for (a, b) in step.dx.iter().zip(&dx) {
            assert!((a - b).norm() < 1e-9 * (1.0 + b.norm()), "{a} vs {b}");
        }
        assert!((step.model - value).abs() < 1e-9 * (1.0 + value.abs()), "{} vs {value}", step.model);
        // With L = 0 the defects close exactly after the step: the equality-constrained limit.
        let zero = DMatrix::zeros(nx, nx);
        let segs0: Vec<SegmentModel<'_>> = (0..count)
            .map(|s| SegmentModel { link: (s + 1 < count).then(|| (&ds[s][..], &js[s][..], &zero)), ..segs[s] })
            .collect();
        let step = solve(np, &segs0, &[0..count], 0.0, &DVector::zeros(np), true).unwrap();
        for s in 0..count - 1 {
            let j = DMatrix::from_row_slice(nx, n, &js[s]);
            let mut a = DVector::zeros(n);
            a.rows_mut(0, np).copy_from(&step.dp);
            a.rows_mut(np, nx).copy_from(&step.dx[s]);
            let defect = &step.dx[s + 1] - (&j * a - DVector::from_column_slice(&ds[s]));
            assert!(defect.norm() < 1e-10, "segment {s}: {defect}");
        }
    }
}
