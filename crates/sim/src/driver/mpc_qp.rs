//! The MPC's quadratic program, condensed so that only the inputs and the
//! slacks of the soft constraints are variables, and its solution by
//! clarabel.
//!
//! The horizon has `N` steps; the input (wheel-angle rate, rad/s) is
//! blocked: `B` moves, each held over `N / B` consecutive steps, and the
//! constraints are checked at the end of each block. Each soft constraint
//! `s` bounds a linear function `w_{s,b} . x_{k_b}` of the predicted state
//! at the block ends (the lateral offset against the track edges; the front
//! and rear slip angles against the tyres' grip). Variables
//! `z = [u_0..u_{B-1}, sigma_{0,0}..sigma_{0,B-1}, sigma_{1,0}, ...]`: the
//! moves, then `B` slacks per soft constraint. Cost, with `x_k` the
//! predicted states (`x_{k+1} = c_k + sum_b Gamma[k][b] u_b`):
//!
//! ```text
//! sum_k x_k' Q_k x_k + r_u sum_b u_b^2 + sum_s (rho_1s sum_b sigma_sb + rho_2s sum_b sigma_sb^2)
//! ```
//!
//! (`Q_N = terminal_factor * Q`). Constraints, all `A z <= b` (one
//! nonnegative cone of `4B + 3BS` rows), with `k_b` the last step of block b:
//!
//! ```text
//! rows 0B..2B  |u_b| <= u_max                              (hard: steering rate)
//! rows 2B..4B  |delta_{k_b}| <= delta_max_b                (hard: steering lock)
//! per soft constraint s, from row 4B + 3Bs:
//!   2B rows    |w_sb . x_{k_b}| - sigma_sb <= bound_sb      (soft)
//!   B rows     -sigma_sb <= 0
//! ```
//!
//! `delta_max_b` is the lock, or during a takeover's braking the wheel
//! angle the front tyres can use after the deceleration, but never below
//! `|delta_0| - u_max t_b` (what full rate towards straight reaches by the
//! block's end), so the hard rows are always feasible (`u` at full rate
//! towards straight) and the slacks make the rest feasible, so a failure
//! means numerical trouble, which the caller handles by falling back.
//! Every entry of the lower-triangular blocks is stored, zero or not, so
//! the sparsity pattern depends only on `N`, `B` and the number of soft
//! constraints.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};

use super::mpc_model::{DELTA, NX, State};

/// Weights and bounds of one QP.
#[derive(Debug, Clone)]
pub(crate) struct QpSpec {
    /// Diagonal state weights `Q` (per unit of each state squared).
    pub q: [f64; NX],
    /// Factor on `Q` at the last step.
    pub terminal_factor: f64,
    /// Weight on the input, per (rad/s)^2.
    pub r_u: f64,
    /// Largest wheel-angle rate, rad/s.
    pub u_max: f64,
    /// Largest wheel angle at the end of each block, rad.
    pub delta_max: Vec<f64>,
    /// The soft constraints; the first is the track edges (its slack is
    /// [`QpSolution::max_slack`]).
    pub soft: Vec<SoftBound>,
    /// Steps per input block.
    pub block: usize,
    /// Interior-point iteration limit.
    pub max_iterations: u32,
}

/// A soft bound on a linear function of the predicted state at each
/// block end: `|w[b] . x_{k_b}| - sigma_b <= bound[b]`, each unit of
/// `sigma` costing `rho_1 sigma + rho_2 sigma^2`.
#[derive(Debug, Clone)]
pub(crate) struct SoftBound {
    /// The function's weights at each block end.
    pub w: Vec<State>,
    /// The bound at each block end (at least 0).
    pub bound: Vec<f64>,
    /// Linear slack weight.
    pub rho_1: f64,
    /// Quadratic slack weight.
    pub rho_2: f64,
}

/// What a solve gives back.
#[derive(Debug, Clone)]
pub(crate) struct QpSolution {
    /// The planned wheel-angle rate of each step, rad/s (`N` values).
    pub u: Vec<f64>,
    /// The largest slack of the first soft constraint (the track edges), m.
    pub max_slack: f64,
    /// Interior-point iterations.
    pub iterations: u32,
}

/// Why a solve did not give a plan.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum QpFailure {
    /// clarabel refused the problem data.
    Setup(String),
    /// clarabel finished with another status than `Solved`.
    Status(SolverStatus),
    /// The solution holds a non-finite number.
    NotFinite,
}

/// What a kept solver must share with a new problem: the horizon, the
/// moves, the steps per move and the number of soft constraints (they fix
/// the sparsity pattern) and the iteration limit (a setting).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Shape {
    n: usize,
    nb: usize,
    block: usize,
    ns: usize,
    max_iter: u32,
}

/// clarabel's solver, kept between solves of the same [`Shape`]: a new
/// problem only overwrites its data (clarabel's data updates), so the
/// ordering and symbolic factorisation of the KKT system are done once per
/// driver instead of every solve. Equilibration is off, so nothing of an
/// earlier problem carries into a later one: a solve on a kept solver gives
/// the same bits as one on a new solver (tested), and a clone of the
/// workspace starts empty without changing any plan.
#[derive(Default)]
pub(crate) struct QpWorkspace {
    solver: Option<(Shape, DefaultSolver<f64>)>,
}

impl Clone for QpWorkspace {
    fn clone(&self) -> Self {
        QpWorkspace::default()
    }
}

impl std::fmt::Debug for QpWorkspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("QpWorkspace")
            .field("shape", &self.solver.as_ref().map(|(s, _)| s))
            .finish()
    }
}

/// A CSC matrix's column pointers, row indices and values.
type Csc = (Vec<usize>, Vec<usize>, Vec<f64>);

impl QpWorkspace {
    /// The solver holding this problem: the kept one with its data
    /// overwritten when the shape matches, else a new one.
    fn solver_for(
        &mut self,
        shape: Shape,
        p: Csc,
        q: Vec<f64>,
        a: Csc,
        b: Vec<f64>,
    ) -> Result<&mut DefaultSolver<f64>, QpFailure> {
        if matches!(&self.solver, Some((s, _)) if *s == shape) {
            let (_, solver) = self.solver.as_mut().expect("checked above");
            solver
                .update_data(&p.2, &q, &a.2, &b)
                .map_err(|e| QpFailure::Setup(e.to_string()))?;
        } else {
            self.solver = None;
            let nz = q.len();
            let m = b.len();
            let p = CscMatrix::new(nz, nz, p.0, p.1, p.2);
            let a = CscMatrix::new(m, nz, a.0, a.1, a.2);
            let solver = DefaultSolver::new(
                &p,
                &q,
                &a,
                &b,
                &[NonnegativeConeT(m)],
                settings(shape.max_iter),
            )
            .map_err(|e| QpFailure::Setup(e.to_string()))?;
            self.solver = Some((shape, solver));
        }
        Ok(&mut self.solver.as_mut().expect("set above").1)
    }
}

/// clarabel's settings for the MPC: no presolve and no dropped zeros (so
/// data updates are allowed); no equilibration (so a kept solver carries
/// nothing of earlier problems); tolerances of 1e-6 (rad/s and metres, far
/// below what the wheel can resolve); no iterative refinement of the
/// linear solves (the KKT system is small and well conditioned; without
/// refinement a solve costs half, and on 400 states along oakfield the
/// first command moved by at most 3.4e-5 of full lock against clarabel's
/// defaults).
fn settings(max_iter: u32) -> DefaultSettings<f64> {
    DefaultSettings {
        verbose: false,
        max_iter,
        presolve_enable: false,
        input_sparse_dropzeros: false,
        equilibrate_enable: false,
        tol_gap_abs: 1e-6,
        tol_gap_rel: 1e-6,
        tol_feas: 1e-6,
        iterative_refinement_enable: false,
        ..DefaultSettings::default()
    }
}

/// Builds and solves the QP for the free response `c` with the blocked map
/// `gamma` (`[N][B]`, see `mpc_model::blocked_gamma`).
pub(crate) fn solve(
    c: &[State],
    gamma: &[Vec<State>],
    spec: &QpSpec,
    ws: &mut QpWorkspace,
) -> Result<QpSolution, QpFailure> {
    let n = c.len();
    let nb = gamma.first().map_or(0, Vec::len);
    let block = spec.block.max(1);
    let ends: Vec<usize> = (0..nb).map(|b| ((b + 1) * block).min(n) - 1).collect();
    let weight = |k: usize, s: usize| {
        spec.q[s]
            * if k + 1 == n {
                spec.terminal_factor
            } else {
                1.0
            }
    };
    // Hessian of the inputs 2 (Gamma' Q Gamma + r_u I) and linear term
    // 2 Gamma' Q c; gamma[k][b] is zero for blocks starting after step k.
    let mut h = vec![0.0; nb * nb]; // [nb x nb], row-major, upper part used
    let mut lin = vec![0.0; nb];
    for i in 0..nb {
        for j in i..nb {
            let mut acc = 0.0;
            for (k, row) in gamma.iter().enumerate().skip(j * block) {
                let (gi, gj) = (&row[i], &row[j]);
                for s in 0..NX {
                    acc += weight(k, s) * gi[s] * gj[s];
                }
            }
            h[i * nb + j] = 2.0 * acc;
        }
        h[i * nb + i] += 2.0 * spec.r_u;
        let mut acc = 0.0;
        for (k, (row, ck)) in gamma.iter().zip(c).enumerate().skip(i * block) {
            for s in 0..NX {
                acc += weight(k, s) * row[i][s] * ck[s];
            }
        }
        lin[i] = 2.0 * acc;
    }
    let ns = spec.soft.len();
    let nz = nb * (1 + ns);
    lin.resize(nz, 0.0);
    for (si, soft) in spec.soft.iter().enumerate() {
        for l in &mut lin[nb * (1 + si)..nb * (2 + si)] {
            *l = soft.rho_1;
        }
    }
    // P: upper triangle, column by column.
    let mut p_colptr = Vec::with_capacity(nz + 1);
    let mut p_row = Vec::new();
    let mut p_val = Vec::new();
    p_colptr.push(0);
    for j in 0..nb {
        for i in 0..=j {
            p_row.push(i);
            p_val.push(h[i * nb + j]);
        }
        p_colptr.push(p_row.len());
    }
    for (si, soft) in spec.soft.iter().enumerate() {
        for b in 0..nb {
            p_row.push(nb * (1 + si) + b);
            p_val.push(2.0 * soft.rho_2);
            p_colptr.push(p_row.len());
        }
    }
    // A and b.
    let m = 4 * nb + 3 * nb * ns;
    let base = |si: usize| 4 * nb + 3 * nb * si;
    let mut a_colptr = Vec::with_capacity(nz + 1);
    let mut a_row = Vec::new();
    let mut a_val = Vec::new();
    a_colptr.push(0);
    // The gamma entries of column j, at the block ends.
    let at_ends = |j: usize| ends.iter().skip(j).map(move |&k| &gamma[k][j]);
    for j in 0..nb {
        a_row.extend([j, nb + j]);
        a_val.extend([1.0, -1.0]);
        for (row_block, sign) in [(2, 1.0), (3, -1.0)] {
            for (b, g) in (j..nb).zip(at_ends(j)) {
                a_row.push(row_block * nb + b);
                a_val.push(sign * g[DELTA]);
            }
        }
        for (si, soft) in spec.soft.iter().enumerate() {
            for (offset, sign) in [(0, 1.0), (nb, -1.0)] {
                for (b, g) in (j..nb).zip(at_ends(j)) {
                    a_row.push(base(si) + offset + b);
                    a_val.push(sign * soft.w[b].dot(g));
                }
            }
        }
        a_colptr.push(a_row.len());
    }
    for si in 0..ns {
        for b in 0..nb {
            let r0 = base(si) + b;
            a_row.extend([r0, r0 + nb, r0 + 2 * nb]);
            a_val.extend([-1.0, -1.0, -1.0]);
            a_colptr.push(a_row.len());
        }
    }
    let mut rhs = vec![0.0; m];
    for (b, &k) in ends.iter().enumerate() {
        rhs[b] = spec.u_max;
        rhs[nb + b] = spec.u_max;
        let dm = spec.delta_max.get(b).copied().unwrap_or(f64::INFINITY);
        rhs[2 * nb + b] = dm - c[k][DELTA];
        rhs[3 * nb + b] = dm + c[k][DELTA];
        for (si, soft) in spec.soft.iter().enumerate() {
            let bound = soft.bound[b].max(0.0);
            let free = soft.w[b].dot(&c[k]);
            rhs[base(si) + b] = bound - free;
            rhs[base(si) + nb + b] = bound + free;
        }
    }
    let solver = ws.solver_for(
        Shape {
            n,
            nb,
            block,
            ns,
            max_iter: spec.max_iterations,
        },
        (p_colptr, p_row, p_val),
        lin,
        (a_colptr, a_row, a_val),
        rhs,
    )?;
    solver.solve();
    let sol = &solver.solution;
    if sol.status != SolverStatus::Solved {
        return Err(QpFailure::Status(sol.status));
    }
    if sol.x.iter().any(|v| !v.is_finite()) {
        return Err(QpFailure::NotFinite);
    }
    Ok(QpSolution {
        u: (0..n).map(|k| sol.x[(k / block).min(nb - 1)]).collect(),
        max_slack: sol.x[nb..(2 * nb).min(nz)]
            .iter()
            .copied()
            .fold(0.0, f64::max),
        iterations: sol.iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::driver::mpc_model::E;

    /// A QP of `n` steps in blocks of `block`, its free response and map
    /// drawn from `seed` (a small linear congruential sequence), with
    /// `ns` soft bounds on the offset, tight enough to be active.
    fn problem(
        seed: u64,
        n: usize,
        block: usize,
        ns: usize,
    ) -> (Vec<State>, Vec<Vec<State>>, QpSpec) {
        let mut x = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let mut next = || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let nb = n.div_ceil(block);
        // The free response drifts away from the line; its wheel angle stays
        // inside the lock, so the hard rows are feasible.
        let c: Vec<State> = (0..n)
            .map(|k| {
                State::from_fn(|i, _| {
                    let scale = if i == DELTA {
                        0.1
                    } else {
                        0.3 * (i + 1) as f64
                    };
                    next() * scale * (1.0 + k as f64 * 0.1)
                })
            })
            .collect();
        let gamma: Vec<Vec<State>> = (0..n)
            .map(|k| {
                (0..nb)
                    .map(|b| {
                        if b * block <= k {
                            State::from_fn(|_, _| 0.02 * (k + 1 - b * block) as f64 + 0.01 * next())
                        } else {
                            State::zeros()
                        }
                    })
                    .collect()
            })
            .collect();
        let soft = (0..ns)
            .map(|_| SoftBound {
                w: vec![State::from_fn(|i, _| if i == E { 1.0 } else { 0.0 }); nb],
                bound: vec![0.2; nb],
                rho_1: 100.0,
                rho_2: 1000.0,
            })
            .collect();
        let spec = QpSpec {
            q: [1.0, 2.0, 0.1, 0.1, 0.0],
            terminal_factor: 5.0,
            r_u: 0.01,
            u_max: 1.0,
            delta_max: vec![0.5; nb],
            soft,
            block,
            max_iterations: 50,
        };
        (c, gamma, spec)
    }

    fn bits(s: &QpSolution) -> Vec<u64> {
        s.u.iter()
            .chain([&s.max_slack])
            .map(|v| v.to_bits())
            .collect()
    }

    #[test]
    fn a_kept_solver_gives_the_bits_of_a_new_one() {
        let mut kept = QpWorkspace::default();
        // Shapes change on the way (another soft constraint count, another
        // horizon), so the workspace rebuilds as well as reuses.
        for (seed, n, ns) in [
            (1, 20, 3),
            (2, 20, 3),
            (3, 20, 3),
            (4, 20, 1),
            (5, 20, 1),
            (6, 30, 3),
            (7, 20, 3),
        ] {
            let (c, gamma, spec) = problem(seed, n, 2, ns);
            let fresh = solve(&c, &gamma, &spec, &mut QpWorkspace::default()).expect("fresh solve");
            let again = solve(&c, &gamma, &spec, &mut kept).expect("kept solve");
            assert_eq!(bits(&fresh), bits(&again), "problem {seed}");
            assert_eq!(fresh.iterations, again.iterations, "problem {seed}");
            assert!(
                fresh.max_slack > 0.0,
                "problem {seed}: the soft bound is not active"
            );
        }
        let (c, gamma, spec) = problem(1, 20, 2, 3);
        let cloned = kept.clone();
        assert!(cloned.solver.is_none(), "a clone starts empty");
        let mut cloned = cloned;
        let from_clone = solve(&c, &gamma, &spec, &mut cloned).expect("solve on a clone");
        let from_kept = solve(&c, &gamma, &spec, &mut kept).expect("solve on the kept one");
        assert_eq!(bits(&from_clone), bits(&from_kept));
    }

    #[test]
    fn the_plan_respects_the_hard_bounds() {
        let (c, gamma, spec) = problem(9, 20, 2, 3);
        let sol = solve(&c, &gamma, &spec, &mut QpWorkspace::default()).expect("solve");
        assert_eq!(sol.u.len(), 20);
        for u in &sol.u {
            assert!(
                u.abs() <= spec.u_max + 1e-6,
                "rate {u} beyond {}",
                spec.u_max
            );
        }
    }
}
