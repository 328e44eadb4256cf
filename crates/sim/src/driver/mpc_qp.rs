//! The MPC's quadratic program, condensed so that only the inputs and the
//! edge slacks are variables, and its solution by clarabel.
//!
//! The horizon has `N` steps; the input (wheel-angle rate, rad/s) is
//! blocked: `B` moves, each held over `N / B` consecutive steps, and the
//! constraints are checked at the end of each block. Variables
//! `z = [u_0..u_{B-1}, sigma_0..sigma_{B-1}]`: the moves and the slack of
//! the track-edge constraint at each block end (m). Cost, with `x_k` the
//! predicted states (`x_{k+1} = c_k + sum_b Gamma[k][b] u_b`):
//!
//! ```text
//! sum_k x_k' Q_k x_k + r_u sum_b u_b^2 + rho_1 sum_b sigma_b + rho_2 sum_b sigma_b^2
//! ```
//!
//! (`Q_N = terminal_factor * Q`). Constraints, all `A z <= b` (one
//! nonnegative cone of 7B rows), with `k_b` the last step of block b:
//!
//! ```text
//! rows 0B..2B  |u_b| <= u_max                        (hard: steering rate)
//! rows 2B..4B  |delta_{k_b}| <= delta_max_b          (hard: steering lock)
//! rows 4B..6B  |e_{k_b}| - sigma_b <= half_width     (soft: track edges)
//! rows 6B..7B  -sigma_b <= 0
//! ```
//!
//! `delta_max_b` is the lock, or during a takeover's braking the wheel
//! angle the front tyres can use after the deceleration, but never below
//! `|delta_0| - u_max t_b` (what full rate towards straight reaches by the
//! block's end), so the hard rows are always feasible (`u` at full rate
//! towards straight) and the slacks make the rest feasible, so a failure means numerical
//! trouble, which the caller handles by falling back. Every entry of the
//! lower-triangular blocks is stored, zero or not, so the sparsity pattern
//! depends only on `N` and `B`.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};

use super::mpc_model::{DELTA, E, NX, State};

/// Weights and bounds of one QP.
#[derive(Debug, Clone)]
pub(crate) struct QpSpec {
    /// Diagonal state weights `Q` (per unit of each state squared).
    pub q: [f64; NX],
    /// Factor on `Q` at the last step.
    pub terminal_factor: f64,
    /// Weight on the input, per (rad/s)^2.
    pub r_u: f64,
    /// Linear slack weight, per m.
    pub rho_1: f64,
    /// Quadratic slack weight, per m^2.
    pub rho_2: f64,
    /// Largest wheel-angle rate, rad/s.
    pub u_max: f64,
    /// Largest wheel angle at the end of each block, rad.
    pub delta_max: Vec<f64>,
    /// Allowed |lateral offset|, m.
    pub half_width: f64,
    /// Steps per input block.
    pub block: usize,
    /// Interior-point iteration limit.
    pub max_iterations: u32,
}

/// What a solve gives back.
#[derive(Debug, Clone)]
pub(crate) struct QpSolution {
    /// The planned wheel-angle rate of each step, rad/s (`N` values).
    pub u: Vec<f64>,
    /// The largest edge slack used, m.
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

/// Builds and solves the QP for the free response `c` with the blocked map
/// `gamma` (`[N][B]`, see `mpc_model::blocked_gamma`).
pub(crate) fn solve(
    c: &[State],
    gamma: &[Vec<State>],
    spec: &QpSpec,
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
    let mut lin = vec![0.0; 2 * nb];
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
    for l in lin.iter_mut().skip(nb) {
        *l = spec.rho_1;
    }
    // P: upper triangle, column by column.
    let mut p_colptr = Vec::with_capacity(2 * nb + 1);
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
    for b in 0..nb {
        p_row.push(nb + b);
        p_val.push(2.0 * spec.rho_2);
        p_colptr.push(p_row.len());
    }
    let p = CscMatrix::new(2 * nb, 2 * nb, p_colptr, p_row, p_val);
    // A and b.
    let m = 7 * nb;
    let mut a_colptr = Vec::with_capacity(2 * nb + 1);
    let mut a_row = Vec::new();
    let mut a_val = Vec::new();
    a_colptr.push(0);
    // The gamma entries of column j, at the block ends.
    let at_ends = |j: usize, state: usize| ends.iter().skip(j).map(move |&k| gamma[k][j][state]);
    for j in 0..nb {
        a_row.extend([j, nb + j]);
        a_val.extend([1.0, -1.0]);
        for (row_block, sign, state) in
            [(2, 1.0, DELTA), (3, -1.0, DELTA), (4, 1.0, E), (5, -1.0, E)]
        {
            for (b, v) in (j..nb).zip(at_ends(j, state)) {
                a_row.push(row_block * nb + b);
                a_val.push(sign * v);
            }
        }
        a_colptr.push(a_row.len());
    }
    for b in 0..nb {
        a_row.extend([4 * nb + b, 5 * nb + b, 6 * nb + b]);
        a_val.extend([-1.0, -1.0, -1.0]);
        a_colptr.push(a_row.len());
    }
    let a = CscMatrix::new(m, 2 * nb, a_colptr, a_row, a_val);
    let mut rhs = vec![0.0; m];
    let hw = spec.half_width.max(0.0);
    for (b, &k) in ends.iter().enumerate() {
        rhs[b] = spec.u_max;
        rhs[nb + b] = spec.u_max;
        let dm = spec.delta_max.get(b).copied().unwrap_or(f64::INFINITY);
        rhs[2 * nb + b] = dm - c[k][DELTA];
        rhs[3 * nb + b] = dm + c[k][DELTA];
        rhs[4 * nb + b] = hw - c[k][E];
        rhs[5 * nb + b] = hw + c[k][E];
    }
    let settings = DefaultSettings {
        verbose: false,
        max_iter: spec.max_iterations,
        presolve_enable: false,
        input_sparse_dropzeros: false,
        ..DefaultSettings::default()
    };
    let cones = [NonnegativeConeT(m)];
    let mut solver = DefaultSolver::new(&p, &lin, &a, &rhs, &cones, settings)
        .map_err(|e| QpFailure::Setup(e.to_string()))?;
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
        max_slack: sol.x[nb..].iter().copied().fold(0.0, f64::max),
        iterations: sol.iterations,
    })
}
