//! The stiff creep method (docs/model.md §5, "Stiff relaxation"): once the branches have
//! relaxed, the explicit pair is held to steps of a few relaxation times by its stability,
//! not its accuracy, so a history to t ≫ τ costs ~t/τ steps. The stepper then switches to
//! the extrapolated linearly implicit Euler method (Deuflhard's LIMEX and Hairer & Wanner's
//! SEULEX, Solving ODEs II §IV.9): from (t, ξ) the sequences of n_j sub-steps of h/n_j,
//! j = 1 … K (n_j of Bulirsch's sequence, [`SUBSTEPS`]),
//!
//!   ξ_{i+1} = ξ_i + (I − (h/n_j) J̃)⁻¹ (h/n_j) ξ̇(t_i, ξ_i),
//!
//! combined by Aitken–Neville extrapolation into T_KK, of order K, with T_KK − T_K,K−1 as
//! the error estimate. Every sub-step is linearly implicit Euler, so T_KK damps a stiff
//! component to nothing (R(∞) = 0) and the steps grow with the solution's own time scale
//! once the branches have relaxed.
//!
//! - When the stepper switches (Hairer's stiffness test of the Dormand–Prince pair, and a
//!   trial of this method where a fast branch holds the pair by its accuracy) is `switch`'s.
//!   A scene that never tests stiff runs exactly as before.
//! - K follows the tolerance ([`sequences_for`]): up to 8, as far as the precision of a step
//!   allows.
//! - Linearly implicit Euler has an expansion in powers of h for any matrix J̃ in place of
//!   the Jacobian ∂ξ̇/∂ξ (a W-method), so T_KK keeps its order with an approximate, reused
//!   J̃; only the damping of stiff components needs J̃ to hold the stiff part.
//!   [`LinearModel`] holds J̃ = D + E S: D and E the local derivatives of the rate law at
//!   each node with respect to ξ and to the stretches (cheap, by central differences), S the
//!   response of the equilibrium stretches at every node to ξ at one node. The equilibrium
//!   sees ξ at a node only through the forces (W_λ1, W_λ2, W_φ) there, so S is probed along
//!   the (at most three) directions of ξ that change those forces: exact for one branch,
//!   the projection onto them for more, whatever the number of branches.
//! - (I − hJ̃/n_j) is block-diagonal plus rank P (P probes), solved by the Woodbury formula.
//! - A Rosenbrock–W method (ROS34PW2, order 3) was measured first: with 20 branches spread
//!   over six decades of τ its order-2 error estimate held it to h ≈ 0.01 t, 300 steps where
//!   K = 6 takes a few dozen.

use hmem_physics::{MagnetTerm, Membrane, Stretch};

use super::control::MAX_GROWTH;
use super::{Adaptive, Stage, Taken};
use crate::dense::{Lu, orthonormal_span};
use crate::error::SolverError;
use crate::history::HistoryStats;
use crate::radial::{Nodes, nodal_to_local, rate_to_nodal};
use crate::small_strain::SHOT_PRECISION;

/// The number of sequences K, and so the order of T_KK, at most. A fast branch that
/// follows a moving state (a pressure ramp, a slower branch creeping to the fold) sits
/// between the stiff and the non-stiff limit (|hλ| ≈ 2 … 40 over the sub-steps), where the
/// error of T_KK falls off much more slowly than h^K: at K = 6 (n_j = j) the steps shrank
/// 3–4 times per decade of the tolerance, unchanged by a fresh linear model every step or by
/// equilibria 100 times tighter; more sequences, reaching finer sub-steps, pay there.
/// Equilibria per history, n_j = j at K = 6 against Bulirsch's sequence at K = 8
/// (docs/model.md §5, "Stiff relaxation"): a branch of τ = 3.4e-5 under a ramp to the fold
/// at tolerance 5.6e-11, 36054 and 9248; two branches of τ = 1e-3 and 1 to the fold at
/// 1e-10, 15096 and 7615; the same branch under a ramp to t = 1.94 at 5.6e-11, 15677 and
/// 5998; 20 branches over six decades at 1e-8, 2614 and 2740; one branch relaxed to
/// t = 1e9, which pays for the longer steps, 645 and 1051 (518 taking fewer where they let
/// the steps grow as fast, [`free_growth`]).
const MOST_SEQUENCES: usize = 8;

/// The number of sequences below which a step is never taken: the order the method had at
/// every tolerance before the higher ones (and its precision floor below 8.2e-12).
const FEWEST_SEQUENCES: usize = 6;

/// The number of sequences K for the tolerance `tol`: the most, up to [`MOST_SEQUENCES`],
/// whose precision ([`noise_gain`] times [`SHOT_PRECISION`]) is within the tolerance, so
/// that a higher order never costs accuracy (K = 8 from 1.4e-11, 7 from 1.0e-11, else 6).
pub(super) fn sequences_for(tol: f64) -> usize {
    (FEWEST_SEQUENCES..=MOST_SEQUENCES)
        .rev()
        .find(|&k| noise_gain(k) * SHOT_PRECISION <= tol)
        .unwrap_or(FEWEST_SEQUENCES)
}

/// The fewest sequences a step takes where more would not let it grow faster
/// ([`free_growth`]): T_33 of 1, 2, 3 sub-steps, four equilibria.
const LEAST_SEQUENCES: usize = 3;

/// Whether a step whose estimate for order `order` is `err` (relative to the tolerance)
/// lets the next one grow by the controller's largest factor at that order: then the
/// history's steps are held by that factor, not by the accuracy, and that order is enough.
/// A branch relaxed to t = 1e9 takes its 14 stiff steps at the largest factor, each of eight
/// sequences (45 equilibria) where three suffice.
fn free_growth(err: f64, order: usize) -> bool {
    0.9 * err.powf(-1.0 / order as f64) >= MAX_GROWTH
}

/// The sub-steps n_j of the sequences, j = 1 … K: Bulirsch's sequence, whose nodes 1/n_j
/// spread further than the harmonic n_j = j, so that T_KK weighs the sequences' errors by
/// far less (82, 101 and 135 for K = 6, 7, 8, against 302, 1007 and 3392) for about as
/// many equilibria per order reached (45 at K = 8, against 29 for n_j = j at K = 8 and 16 at
/// K = 6). With n_j = j, 8 sequences were out of reach below tolerances of 3.4e-10.
pub(super) const SUBSTEPS: [usize; MOST_SEQUENCES] = [1, 2, 3, 4, 6, 8, 12, 16];

/// Aitken–Neville extrapolation of the sequences' results `t[j]` ([`SUBSTEPS`]`[j]`
/// sub-steps) in place: afterwards `t[j]` is T_jj, the result of the first j + 1 sequences;
/// returns T_j,j−1 for every j (T_11 for j = 0), so that T_jj − T_j,j−1 estimates the error
/// of every order.
fn extrapolate_sequences(t: &mut [Vec<f64>]) -> Vec<Vec<f64>> {
    let k = t.len();
    let mut below = vec![t[0].clone()];
    // Column by column: T_{j,c+1} = T_{j,c} + (T_{j,c} − T_{j−1,c}) / (n_j / n_{j−c} − 1);
    // row c takes its last column at c, so it holds T_{c,c−1} just before.
    for c in 1..k {
        below.push(t[c].clone());
        for j in (c..k).rev() {
            let ratio = SUBSTEPS[j] as f64 / SUBSTEPS[j - c] as f64 - 1.0;
            let (lo, hi) = t.split_at_mut(j);
            let prev = &lo[j - 1];
            hi[0]
                .iter_mut()
                .zip(prev)
                .for_each(|(a, b)| *a += (*a - b) / ratio);
        }
    }
    below
}

/// How much T_KK of `k` sequences amplifies independent errors δ of their results:
/// Σ_j |∂T_KK/∂T_j1| (82 for K = 6, 101 for 7, 135 for 8). The last sub-step of every
/// sequence lands a relaxed branch on its quasi-static ξ, which follows the stretches of
/// that stage's equilibrium, so δ is the precision of those stretches, and the result of a
/// step carries ~135 δ (K = 8) whatever h.
pub(super) fn noise_gain(k: usize) -> f64 {
    let mut t: Vec<Vec<f64>> = (0..k)
        .map(|j| (0..k).map(|i| f64::from(u8::from(i == j))).collect())
        .collect();
    extrapolate_sequences(&mut t);
    t[k - 1].iter().map(|w| w.abs()).sum()
}

/// How many accepted steps the stiff method's linear model serves before it is renewed.
/// Extrapolation keeps its order with any J̃ only while h‖J̃ − J‖ is small on the modes it
/// does not damp; where J changes fast along the history (a membrane deflecting towards
/// the loss of tension, whose slow rates are the small difference of D and E S, each of
/// order 1/τ), a model one step old leaves an error estimate 20–50 times that of a fresh
/// one at the same step, whatever h. A rejection that a renewed model cures says how long
/// models serve: that many steps from then on; models that serve their whole life eight
/// times in a row serve twice as long, up to the longest.
#[derive(Clone, Copy, Debug)]
pub(super) struct ModelLife {
    /// Accepted steps a model serves.
    steps: usize,
    longest: usize,
    /// The age of the model whose step was rejected (and which was renewed), until a step
    /// with its successor is accepted.
    stale_at: Option<usize>,
    /// Models in a row that served their whole life.
    served: usize,
}

impl ModelLife {
    const GROW_AFTER: usize = 8;

    pub fn new(longest: usize) -> Self {
        Self {
            steps: longest,
            longest,
            stale_at: None,
            served: 0,
        }
    }

    /// Whether a model of `age` accepted steps is to be renewed.
    pub fn expired(&self, age: usize) -> bool {
        age >= self.steps
    }

    /// A step with a model of `age` accepted steps was rejected, and the model renewed.
    pub fn rejected(&mut self, age: usize) {
        self.stale_at = Some(age);
        self.served = 0;
    }

    /// A step with a freshly renewed model was accepted: if the renewal followed a
    /// rejection, models serve at most the age at which the old one failed.
    pub fn accepted_fresh(&mut self) {
        if let Some(age) = self.stale_at.take() {
            self.steps = age.clamp(1, self.longest);
        }
    }

    /// A model served its whole life without a rejection.
    pub fn served(&mut self) {
        self.served += 1;
        if self.served >= Self::GROW_AFTER {
            self.steps = (2 * self.steps).min(self.longest);
            self.served = 0;
        }
    }
}

/// J̃ ≈ ∂ξ̇/∂ξ at one state: D (one w × w block per node) plus E Σ_p r_p v_pᵀ, with E the
/// w × 3 blocks of ∂ξ̇/∂(λ1, λ2, φ) at each node, r_p the response of the stretches at every
/// node to probe p, and v_p its unit direction among the w internal variables of one node.
pub(super) struct LinearModel {
    width: usize,
    nodes: usize,
    /// D: row-major w × w blocks, node after node.
    local: Vec<f64>,
    /// E: row-major w × 3 blocks, node after node.
    by_stretch: Vec<f64>,
    /// r_p: (∂λ1, ∂λ2, ∂φ) at each node, node after node.
    response: Vec<Vec<f64>>,
    /// (node, v_p).
    v: Vec<(usize, Vec<f64>)>,
    /// The pole stretch of the state the responses were probed at.
    pub pole_stretch: f64,
}

/// (I − h J̃) factorised for one step size h.
pub(super) struct Factored<'m> {
    model: &'m LinearModel,
    h: f64,
    blocks: Vec<Lu>,
    /// A⁻¹ E r_p, A = I − h D.
    z: Vec<Vec<f64>>,
    capacitance: Option<Lu>,
}

impl LinearModel {
    /// E r at node `j`, into `out` (length w).
    #[cfg(test)]
    fn stretch_rate(&self, j: usize, r: &[f64], out: &mut [f64]) {
        let w = self.width;
        for (row, o) in out.iter_mut().enumerate() {
            let e = &self.by_stretch[(j * w + row) * 3..(j * w + row) * 3 + 3];
            *o = e[0] * r[3 * j] + e[1] * r[3 * j + 1] + e[2] * r[3 * j + 2];
        }
    }

    /// J̃ x.
    #[cfg(test)]
    pub fn apply(&self, x: &[f64]) -> Vec<f64> {
        let w = self.width;
        let mut out = vec![0.0; x.len()];
        for j in 0..self.nodes {
            let block = &self.local[j * w * w..(j + 1) * w * w];
            for r in 0..w {
                out[j * w + r] = (0..w).map(|c| block[r * w + c] * x[j * w + c]).sum();
            }
        }
        let mut er = vec![0.0; w];
        for (r, (node, v)) in self.response.iter().zip(&self.v) {
            let s: f64 = v
                .iter()
                .zip(&x[node * w..(node + 1) * w])
                .map(|(a, b)| a * b)
                .sum();
            for j in 0..self.nodes {
                self.stretch_rate(j, r, &mut er);
                for (o, e) in out[j * w..(j + 1) * w].iter_mut().zip(&er) {
                    *o += s * e;
                }
            }
        }
        out
    }

    /// Factorises I − h J̃; `None` if it is singular.
    pub fn factor(&self, h: f64) -> Option<Factored<'_>> {
        let w = self.width;
        let mut blocks = Vec::with_capacity(self.nodes);
        // A⁻¹ E at each node (w × 3, column-major): three solves per node, whatever the
        // number of probes.
        let mut ae = vec![0.0; self.nodes * w * 3];
        for j in 0..self.nodes {
            let block = &self.local[j * w * w..(j + 1) * w * w];
            let a: Vec<f64> = (0..w * w)
                .map(|i| f64::from(u8::from(i / w == i % w)) - h * block[i])
                .collect();
            let lu = Lu::new(a, w)?;
            for c in 0..3 {
                let col = &mut ae[(j * 3 + c) * w..(j * 3 + c + 1) * w];
                for (row, x) in col.iter_mut().enumerate() {
                    *x = self.by_stretch[(j * w + row) * 3 + c];
                }
                lu.solve(col);
            }
            blocks.push(lu);
        }
        let z: Vec<Vec<f64>> = self
            .response
            .iter()
            .map(|r| {
                let mut x = vec![0.0; self.nodes * w];
                for j in 0..self.nodes {
                    for c in 0..3 {
                        let f = r[3 * j + c];
                        if f != 0.0 {
                            let col = &ae[(j * 3 + c) * w..(j * 3 + c + 1) * w];
                            x[j * w..(j + 1) * w]
                                .iter_mut()
                                .zip(col)
                                .for_each(|(a, b)| *a += f * b);
                        }
                    }
                }
                x
            })
            .collect();
        let p = self.v.len();
        let capacitance = if p == 0 {
            None
        } else {
            let mut c = vec![0.0; p * p];
            for (r, (node, v)) in self.v.iter().enumerate() {
                for (q, zq) in z.iter().enumerate() {
                    let d: f64 = v
                        .iter()
                        .zip(&zq[node * w..(node + 1) * w])
                        .map(|(a, b)| a * b)
                        .sum();
                    c[r * p + q] = f64::from(u8::from(r == q)) - h * d;
                }
            }
            Some(Lu::new(c, p)?)
        };
        Some(Factored {
            model: self,
            h,
            blocks,
            z,
            capacitance,
        })
    }
}

impl Factored<'_> {
    /// Solves (I − h J̃) x = b in place (Woodbury: A⁻¹b + h Z C⁻¹ Vᵀ A⁻¹ b with
    /// C = I − h Vᵀ Z, Z = A⁻¹ E R).
    pub fn solve(&self, b: &mut [f64]) {
        let w = self.model.width;
        for (j, lu) in self.blocks.iter().enumerate() {
            lu.solve(&mut b[j * w..(j + 1) * w]);
        }
        let Some(cap) = &self.capacitance else {
            return;
        };
        let mut s: Vec<f64> = self
            .model
            .v
            .iter()
            .map(|(node, v)| {
                v.iter()
                    .zip(&b[node * w..(node + 1) * w])
                    .map(|(a, c)| a * c)
                    .sum()
            })
            .collect();
        cap.solve(&mut s);
        for (zq, sq) in self.z.iter().zip(&s) {
            let f = self.h * sq;
            b.iter_mut().zip(zq).for_each(|(x, z)| *x += f * z);
        }
    }
}

/// The rates at one node from its nodal values (as the stage computes them).
fn node_rate<M: MagnetTerm>(m: &Membrane<M>, st: &Stretch, y: &[f64], radius: f64) -> Vec<f64> {
    let per_branch = Membrane::<M>::per_branch();
    let mut local = vec![0.0; y.len()];
    nodal_to_local(y, radius, per_branch, &mut local);
    let mut out = vec![0.0; y.len()];
    m.internal_rate(st, &local, &mut out);
    rate_to_nodal(&mut out, radius, per_branch);
    out
}

/// The forces (W_λ1, W_λ2, W_φ) at one node.
fn node_forces<M: MagnetTerm>(m: &Membrane<M>, st: &Stretch, y: &[f64], radius: f64) -> [f64; 3] {
    let mut local = vec![0.0; y.len()];
    nodal_to_local(y, radius, Membrane::<M>::per_branch(), &mut local);
    let e = m.energy(st, &local);
    [e.d1, e.d2, e.dphi]
}

/// The stretch with component `c` (λ1, λ2, φ) moved by `d`.
fn moved(st: &Stretch, c: usize, d: f64) -> Stretch {
    let mut s = *st;
    match c {
        0 => s.l1 += d,
        1 => s.l2 += d,
        _ => s.phi += d,
    }
    s
}

/// The central-difference step for a value of size `x`.
fn step_for(x: f64) -> f64 {
    1e-6 * x.abs().max(1.0)
}

impl<M: MagnetTerm> Adaptive<'_, M> {
    /// The local derivatives at every node of (t, ξ), whose equilibrium is `stage`: D and E
    /// of [`LinearModel`] (by central differences of the rate law at fixed stretch and at
    /// fixed ξ) and the rows of ∂(W_λ1, W_λ2, W_φ)/∂ξ, which say where to probe.
    #[allow(clippy::type_complexity)]
    fn local_derivatives(
        &self,
        t: f64,
        nodes: &Nodes,
        xi: &[f64],
        stage: &Stage,
    ) -> (Vec<f64>, Vec<f64>, Vec<Vec<Vec<f64>>>) {
        let w = self.problem.width();
        let nn = nodes.len();
        let m = self.problem.membrane(t);
        let mut local = vec![0.0; nn * w * w];
        // E_j: ∂ξ̇/∂(λ1, λ2, φ) at node j, w × 3 row-major.
        let mut by_stretch = vec![0.0; nn * w * 3];
        let mut force_rows: Vec<Vec<Vec<f64>>> = Vec::with_capacity(nn);
        for j in 0..nn {
            let (st, r) = (&stage.stretch[j], nodes.radius[j]);
            let y = &xi[j * w..(j + 1) * w];
            let mut rows = vec![vec![0.0; w]; 3];
            for c in 0..w {
                let h = step_for(y[c]);
                let (mut a, mut b) = (y.to_vec(), y.to_vec());
                a[c] += h;
                b[c] -= h;
                let (ra, rb) = (node_rate(&m, st, &a, r), node_rate(&m, st, &b, r));
                for row in 0..w {
                    local[j * w * w + row * w + c] = (ra[row] - rb[row]) / (2.0 * h);
                }
                let (fa, fb) = (node_forces(&m, st, &a, r), node_forces(&m, st, &b, r));
                for (f, row) in rows.iter_mut().enumerate() {
                    row[c] = (fa[f] - fb[f]) / (2.0 * h);
                }
            }
            for c in 0..3 {
                let x = [st.l1, st.l2, st.phi][c];
                let h = step_for(x);
                let ra = node_rate(&m, &moved(st, c, h), y, r);
                let rb = node_rate(&m, &moved(st, c, -h), y, r);
                for row in 0..w {
                    by_stretch[(j * w + row) * 3 + c] = (ra[row] - rb[row]) / (2.0 * h);
                }
            }
            force_rows.push(rows);
        }
        (local, by_stretch, force_rows)
    }

    /// Renews the local part (D, E) of `model` at (t, ξ), keeping its probed responses: the
    /// stiffness of a relaxed branch is local and follows the state from step to step,
    /// while the equilibrium's response changes slowly (and costs an equilibrium per probe).
    pub(super) fn refresh_local(
        &self,
        model: &mut LinearModel,
        t: f64,
        nodes: &Nodes,
        xi: &[f64],
        stage: &Stage,
    ) {
        let (local, by_stretch, _) = self.local_derivatives(t, nodes, xi, stage);
        (model.local, model.by_stretch) = (local, by_stretch);
    }

    /// The linear model J̃ at (t, ξ), whose equilibrium is `stage`. Costs one equilibrium
    /// per probe (at most three per node); a probe that finds no equilibrium (the fold is
    /// near) leaves the model with its local part only.
    pub(super) fn linear_model(
        &self,
        t: f64,
        nodes: &Nodes,
        xi: &[f64],
        stage: &Stage,
        stats: &mut HistoryStats,
    ) -> LinearModel {
        let w = self.problem.width();
        let nn = nodes.len();
        let (local, by_stretch, force_rows) = self.local_derivatives(t, nodes, xi, stage);
        let mut model = LinearModel {
            width: w,
            nodes: nn,
            local,
            by_stretch,
            response: Vec::new(),
            v: Vec::new(),
            pole_stretch: stage.pole_stretch,
        };
        // The equilibrium's response: probes from the same starting point as the base.
        let hint = Some(stage.pole_stretch);
        let Ok(base) = self.stage(t, nodes, xi, hint, stats) else {
            return model;
        };
        let eps = (super::EQUILIBRIUM_TOL * self.tol).sqrt().max(1e-7);
        for (j, rows) in force_rows.iter().enumerate() {
            for dir in orthonormal_span(rows, 1e-8) {
                let probe_at = |step: f64, stats: &mut HistoryStats| {
                    let mut y = xi.to_vec();
                    for (c, d) in dir.iter().enumerate() {
                        y[j * w + c] += step * d;
                    }
                    self.stage(t, nodes, &y, hint, stats)
                        .ok()
                        .map(|p| (p, step))
                };
                // A membrane within ~1e-11 of flat (a pre-stretched one under P ~ 1e-6) has
                // an inflated equilibrium on one side of ξ only: the other side asks for a
                // pole stretch below k. The difference from that side is as good, and
                // without it the model lost E S (30 % of J) and the extrapolation its order:
                // an error estimate of first order in h held such a history to constant
                // steps (where 0.9 err^(-1/K) = 1).
                let Some((probe, step)) = probe_at(eps, stats).or_else(|| probe_at(-eps, stats))
                else {
                    model.response.clear();
                    model.v.clear();
                    return model;
                };
                let response = probe
                    .stretch
                    .iter()
                    .zip(&base.stretch)
                    .flat_map(|(a, b)| {
                        [
                            (a.l1 - b.l1) / step,
                            (a.l2 - b.l2) / step,
                            (a.phi - b.phi) / step,
                        ]
                    })
                    .collect();
                model.response.push(response);
                model.v.push((j, dir));
            }
        }
        model
    }

    /// One extrapolation step of size `h` from (t, ξ) with the linear model `model`: the new
    /// ξ (T_KK), its error estimate relative to the tolerance or to the noise floor of the
    /// equilibria where that is higher ([`Self::noise_floor`]), the stage at the new point,
    /// and the noise floor.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn extrapolation_step(
        &self,
        t: f64,
        h: f64,
        nodes: &Nodes,
        xi: &[f64],
        first: &Stage,
        model: &LinearModel,
        order: usize,
        stats: &mut HistoryStats,
    ) -> Result<Taken, SolverError> {
        let singular = || SolverError::NoConvergence {
            what: "the stiff creep step (I - h J singular)",
            evaluations: 0,
        };
        // A loading program that moves over the step makes ξ̇ depend on t: each sub-step
        // then also takes (h/n_j)² ∂ξ̇/∂t (the linearly implicit Euler method of a
        // non-autonomous problem), ∂ξ̇/∂t the difference of the rates at t + h and t under
        // the same ξ (one more equilibrium per step). Without it a relaxed branch lags its
        // moving equilibrium by a sub-step, which held a pressure ramp with τ = 1e-6 to
        // 6189 equilibria (tolerance 1e-8) and to ever shorter steps at 1e-10; with it
        // 1065 and 1841.
        let spec = self.problem.spec;
        let moves = spec.pressure.value(t) != spec.pressure.value(t + h)
            || spec
                .coupling
                .as_ref()
                .is_some_and(|c| c.value(t) != c.value(t + h));
        let drift: Option<Vec<f64>> = if moves {
            let later = self.stage(t + h, nodes, xi, Some(first.pole_stretch), stats)?;
            Some(
                later
                    .rate
                    .iter()
                    .zip(&first.rate)
                    .map(|(b, a)| (b - a) / h)
                    .collect(),
            )
        } else {
            None
        };
        // λ0 at the times solved so far in this step, to start each stage's Newton.
        let mut known: Vec<(f64, f64)> = vec![(0.0, first.pole_stretch)];
        let mut results: Vec<Vec<f64>> = Vec::with_capacity(order);
        for &n in &SUBSTEPS[..order] {
            let hj = h / n as f64;
            let factored = model.factor(hj).ok_or_else(singular)?;
            let mut y = xi.to_vec();
            for i in 0..n {
                let rate = if i == 0 {
                    first.rate.clone()
                } else {
                    let c = i as f64 * hj;
                    let hint = Some(nearest_extrapolation(&known, c));
                    let st = self.stage(t + c, nodes, &y, hint, stats)?;
                    known.push((c, st.pole_stretch));
                    st.rate
                };
                let mut dy: Vec<f64> = match &drift {
                    Some(d) => rate
                        .iter()
                        .zip(d)
                        .map(|(r, d)| hj * r + hj * hj * d)
                        .collect(),
                    None => rate.iter().map(|r| hj * r).collect(),
                };
                factored.solve(&mut dy);
                if dy.iter().any(|x| !x.is_finite()) {
                    return Err(singular());
                }
                y.iter_mut().zip(&dy).for_each(|(a, b)| *a += b);
            }
            results.push(y);
        }
        let below = extrapolate_sequences(&mut results);
        // The error estimate of every order j, relative to the tolerance or to the noise
        // floor of that order where it is higher.
        let estimate = |j: usize| {
            let (row, under) = (&results[j - 1], &below[j - 1]);
            let mut err: f64 = 0.0;
            for i in 0..xi.len() {
                let sc = self.tol * (1.0 + xi[i].abs().max(row[i].abs()));
                err = err.max(((row[i] - under[i]) / sc).abs());
            }
            err / self.noise_floor(j).max(1.0)
        };
        let estimates: Vec<f64> = (1..=order).map(estimate).collect();
        let free = (LEAST_SEQUENCES..=order).find(|&j| free_growth(estimates[j - 1], j));
        let ynew = results.swap_remove(order - 1);
        let hint = Some(nearest_extrapolation(&known, h));
        let st = self.stage(t + h, nodes, &ynew, hint, stats)?;
        Ok(Taken {
            xi: ynew,
            err: estimates[order - 1],
            stage: st,
            h_lambda: self.noise_floor(order),
            free_order: free,
        })
    }

    /// The precision of a step's result relative to the tolerance: [`noise_gain`] times the
    /// absolute precision of the stretches of a shot ([`SHOT_PRECISION`]; ξ of a relaxed
    /// branch follows them). Above 1 the tolerance is out of reach of the stiff method: an
    /// error estimate below this level is noise (it stays as h shrinks), and a controller
    /// that took it for the error held a zhao2019 history at tolerance 2e-12 to steps of
    /// 1e-5 where its time scale is 1, so the step is judged against this floor instead.
    fn noise_floor(&self, order: usize) -> f64 {
        noise_gain(order) * SHOT_PRECISION / self.tol
    }
}

/// The value at `x` of the polynomial through the (up to) three points of `points` nearest
/// to `x` with distinct abscissae (a start for Newton: the sequences visit the times of a
/// step in no monotone order).
fn nearest_extrapolation(points: &[(f64, f64)], x: f64) -> f64 {
    let mut near: Vec<(f64, f64)> = Vec::with_capacity(3);
    let mut sorted = points.to_vec();
    sorted.sort_by(|a, b| (a.0 - x).abs().total_cmp(&(b.0 - x).abs()));
    for p in sorted {
        if near.len() == 3 {
            break;
        }
        if near.iter().all(|q| q.0 != p.0) {
            near.push(p);
        }
    }
    super::extrapolate(&near, x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::creep::Integrator;
    use crate::history::{History, HistorySpec};
    use crate::internal::unrelaxed_at;
    use crate::method::Method;
    use crate::program::Program;
    use crate::shooting::uniform_grid;
    use crate::stepper::HistoryProblem;
    use hmem_physics::{Material, MaxwellBranch, NoField, Wrinkling};

    fn material(tau: f64) -> Material {
        Material::with_branches(vec![MaxwellBranch {
            fraction: 0.5,
            relaxation_time: tau,
        }])
        .unwrap()
    }

    fn spec(p: f64, end: f64) -> HistorySpec {
        HistorySpec {
            end,
            outputs: vec![],
            pressure: Program::constant(p),
            coupling: None,
            method: Method::Adaptive,
        }
    }

    fn problem<'a>(m: &'a Material, sp: &'a HistorySpec) -> HistoryProblem<'a, NoField> {
        HistoryProblem {
            prestretch: 1.0,
            material: m,
            magnet: NoField,
            wrinkling: Wrinkling::Flagged,
            spec: sp,
        }
    }

    fn history_with(integrator: Integrator, tau: f64, p: f64, end: f64, tol: f64) -> History {
        let (m, sp, grid) = (material(tau), spec(p, end), uniform_grid(21));
        Adaptive::new(problem(&m, &sp), tol, &grid)
            .with_integrator(integrator)
            .run(&mut |_| std::ops::ControlFlow::Continue(()))
            .unwrap()
    }

    /// The pole stretch after `n` fixed extrapolation steps to `end` from the unrelaxed
    /// membrane, with the linear model of t = 0 throughout (a W-method needs no other).
    fn fixed_steps(tau: f64, p: f64, end: f64, n: usize) -> f64 {
        let tol = 1e-12;
        let (m, sp, grid) = (material(tau), spec(p, end), uniform_grid(2));
        let method = Adaptive::new(problem(&m, &sp), tol, &grid);
        let mut stats = HistoryStats::default();
        let nodes = Nodes::new(12);
        let mut xi = unrelaxed_at(&method.problem.membrane(0.0), nodes.len());
        let mut stage = method.stage(0.0, &nodes, &xi, None, &mut stats).unwrap();
        let model = method.linear_model(0.0, &nodes, &xi, &stage, &mut stats);
        let h = end / n as f64;
        for i in 0..n {
            let t = i as f64 * h;
            let step = method
                .extrapolation_step(
                    t,
                    h,
                    &nodes,
                    &xi,
                    &stage,
                    &model,
                    method.sequences,
                    &mut stats,
                )
                .unwrap();
            (xi, stage) = (step.xi, step.stage);
        }
        stage.pole_stretch
    }

    /// The stiff method in a creep history converges with its order K under step
    /// refinement (the membrane, not a model problem): the orders measured from successive
    /// pairs of step counts rise toward K (the error at 8 steps, 7e-12, is still above the
    /// 1e-13 of the equilibria, which bounds how far the refinement can be followed).
    #[test]
    fn membrane_history_converges_with_the_order_of_the_extrapolation() {
        let reference = fixed_steps(1.0, 0.6, 2.0, 24);
        let steps = [2, 3, 4, 6, 8];
        let errors: Vec<f64> = steps
            .iter()
            .map(|&n| (fixed_steps(1.0, 0.6, 2.0, n) - reference).abs())
            .collect();
        let orders: Vec<f64> = (1..steps.len())
            .map(|i| {
                (errors[i - 1] / errors[i]).ln() / (steps[i] as f64 / steps[i - 1] as f64).ln()
            })
            .collect();
        assert!(
            orders.windows(2).all(|w| w[1] > w[0]),
            "{orders:?} {errors:?}"
        );
        let last = orders[orders.len() - 1];
        assert!(
            (last - sequences_for(1e-12) as f64).abs() < 0.5,
            "{orders:?} {errors:?}"
        );
    }

    /// On a moderately stiff scene (τ = 0.05 to t = 3, stiff for the explicit pair from
    /// t ≈ 1) the stiff method, the explicit pair and the automatic choice agree to the
    /// tolerance; the automatic choice switches, and takes fewer steps than the explicit
    /// pair.
    #[test]
    fn stiff_and_explicit_methods_agree_on_a_moderately_stiff_scene() {
        let tol = 1e-9;
        let run = |i| history_with(i, 0.01, 0.6, 3.0, tol);
        let (explicit, implicit, automatic) = (
            run(Integrator::Explicit),
            run(Integrator::Implicit),
            run(Integrator::Automatic),
        );
        let last = |h: &History| h.final_point().unwrap().clone();
        let e = last(&explicit);
        for other in [&implicit, &automatic] {
            let o = last(other);
            assert_eq!(o.time, 3.0);
            for (a, b) in [
                (o.pole_height, e.pole_height),
                (o.pole_stretch, e.pole_stretch),
                (o.volume, e.volume),
            ] {
                assert!((a - b).abs() < 10.0 * tol * b.abs(), "{a} vs {b}");
            }
        }
        assert_eq!(explicit.stats.implicit_steps, 0);
        assert!(automatic.stats.implicit_steps > 0, "{:?}", automatic.stats);
        assert!(
            automatic.stats.steps < explicit.stats.steps,
            "{:?} vs {:?}",
            automatic.stats,
            explicit.stats
        );
    }

    /// One extrapolation step for y' = f(t, y) (scalar) with the approximation `j` of ∂f/∂y
    /// and `k` sequences: (T_KK, T_K,K−1).
    fn step_k(k: usize, f: &dyn Fn(f64, f64) -> f64, j: f64, t: f64, y: f64, h: f64) -> (f64, f64) {
        let mut results: Vec<Vec<f64>> = SUBSTEPS[..k]
            .iter()
            .map(|&n| {
                let hn = h / n as f64;
                let mut v = y;
                for i in 0..n {
                    v += hn * f(t + i as f64 * hn, v) / (1.0 - hn * j);
                }
                vec![v]
            })
            .collect();
        let below = extrapolate_sequences(&mut results);
        (results[k - 1][0], below[k - 1][0])
    }

    /// [`step_k`] with the fewest sequences.
    fn step(f: &dyn Fn(f64, f64) -> f64, j: f64, t: f64, y: f64, h: f64) -> (f64, f64) {
        step_k(FEWEST_SEQUENCES, f, j, t, y, h)
    }

    fn global_error(
        k: usize,
        f: &dyn Fn(f64, f64) -> f64,
        j: &dyn Fn(f64, f64) -> f64,
        exact: f64,
        n: usize,
    ) -> f64 {
        let (mut t, mut y) = (0.0, 1.0);
        let h = 2.0 / n as f64;
        for _ in 0..n {
            y = step_k(k, f, j(t, y), t, y, h).0;
            t += h;
        }
        (y - exact).abs()
    }

    /// Order K (at least) for a non-autonomous, non-linear problem, with the exact Jacobian
    /// and with a wrong one (a W-method keeps its order with any matrix), for every K in use.
    #[test]
    fn extrapolation_converges_with_order_k_for_any_jacobian() {
        // y' = −y² + cos t, y(0) = 1, to t = 2; the reference with many short steps. Four
        // and eight steps keep the errors of K = 8 (2e-10 at eight) above the reference's.
        let f = |t: f64, y: f64| -y * y + t.cos();
        let exact_jacobian = |_: f64, y: f64| -2.0 * y;
        let wrong_jacobian = |_: f64, y: f64| -0.3 * y + 0.7;
        let exact = {
            let (mut t, mut y) = (0.0, 1.0);
            let n = 400;
            for _ in 0..n {
                y = step_k(
                    MOST_SEQUENCES,
                    &f,
                    exact_jacobian(t, y),
                    t,
                    y,
                    2.0 / n as f64,
                )
                .0;
                t += 2.0 / n as f64;
            }
            y
        };
        for k in FEWEST_SEQUENCES..=MOST_SEQUENCES {
            for j in [&exact_jacobian as &dyn Fn(f64, f64) -> f64, &wrong_jacobian] {
                let (e1, e2) = (
                    global_error(k, &f, j, exact, 4),
                    global_error(k, &f, j, exact, 8),
                );
                let order = (e1 / e2).log2();
                assert!(
                    order > k as f64 - 0.3,
                    "K = {k}: order {order} ({e1:e}, {e2:e})"
                );
            }
        }
    }

    /// Stable on the whole negative real axis, and R(∞) = 0: the stability function R(z)
    /// (one step of y' = λy with the exact Jacobian, z = hλ) stays within the unit disc and
    /// decays like 1/z (the one-sub-step sequence, the only one that does not decay
    /// faster, has weight ±1 in T_KK).
    #[test]
    fn extrapolation_damps_stiff_components() {
        let r = |z: f64| {
            let g = move |_: f64, y: f64| z * y;
            step(&g, z, 0.0, 1.0, 1.0).0
        };
        for e in 0..=40 {
            let z = -(10f64.powf(-2.0 + 0.35 * e as f64));
            assert!(r(z).abs() <= 1.0, "R({z}) = {}", r(z));
        }
        let ratio = r(-1e12) / r(-1e6);
        assert!((ratio - 1e-6).abs() < 1e-9, "R(-1e12)/R(-1e6) = {ratio}");
    }

    /// Every order's estimate T_jj − T_j,j−1 is the local error of an order j − 1 result,
    /// at least O(h^j): halving the step divides it by at least about 2^j (measured 2^3,
    /// 2^3, 2^4.9, 2^4.7 for j = 2 … 5 here); and a step may shrink its order exactly where
    /// the controller's largest factor would hold it anyway.
    #[test]
    fn every_order_has_its_own_estimate() {
        let f = |t: f64, y: f64| -y * y + t.cos();
        let estimates = |h: f64| {
            let mut results: Vec<Vec<f64>> = SUBSTEPS
                .iter()
                .map(|&n| {
                    let hn = h / n as f64;
                    let mut v = 1.0;
                    for i in 0..n {
                        v += hn * f(i as f64 * hn, v) / (1.0 + 2.0 * hn * v);
                    }
                    vec![v]
                })
                .collect();
            let below = extrapolate_sequences(&mut results);
            (0..SUBSTEPS.len())
                .map(|j| (results[j][0] - below[j][0]).abs())
                .collect::<Vec<f64>>()
        };
        let (coarse, fine) = (estimates(0.05), estimates(0.025));
        for j in 2..=5 {
            let order = (coarse[j - 1] / fine[j - 1]).log2();
            assert!(order > j as f64 - 0.5, "order {j}: {order} ({coarse:?})");
        }
        for k in [3, 8] {
            let bound = (0.9 / MAX_GROWTH).powi(k as i32);
            assert!(free_growth(0.99 * bound, k) && !free_growth(1.01 * bound, k));
        }
    }

    /// The noise gain of T_KK is the sum of the magnitudes of the Lagrange weights at 0 of
    /// the nodes 1/n_j (the extrapolation is that polynomial's value at h = 0).
    #[test]
    fn noise_gain_is_the_sum_of_the_extrapolation_weights() {
        let k = FEWEST_SEQUENCES;
        let x: Vec<f64> = SUBSTEPS[..k].iter().map(|&n| 1.0 / n as f64).collect();
        let sum: f64 = (0..k)
            .map(|a| {
                (0..k)
                    .filter(|&b| b != a)
                    .map(|b| x[b] / (x[b] - x[a]))
                    .product::<f64>()
                    .abs()
            })
            .sum();
        assert!(
            (noise_gain(k) - sum).abs() < 1e-9 * sum,
            "{} vs {sum}",
            noise_gain(k)
        );
        // 8611/105 for n_j = 1, 2, 3, 4, 6, 8 (exact rational arithmetic).
        assert!((sum - 8611.0 / 105.0).abs() < 1e-9, "{sum}");
    }

    /// The order follows the tolerance: the most sequences whose precision is within it.
    #[test]
    fn the_number_of_sequences_keeps_the_step_within_the_tolerance() {
        for (tol, k) in [
            (1e-6, 8),
            (1.36e-11, 8),
            (1.35e-11, 7),
            (1.01e-11, 7),
            (1e-11, 6),
        ] {
            assert_eq!(sequences_for(tol), k, "tolerance {tol}");
        }
        assert_eq!(sequences_for(1e-12), FEWEST_SEQUENCES);
    }

    /// A model that fails at age a (its rejection cured by a renewed one) sets the life to
    /// a; eight lives served in a row double it, up to the longest; a rejection that a
    /// renewal does not cure (the retry rejected too, then accepted) still sets it.
    #[test]
    fn model_life_follows_the_age_at_which_models_go_stale() {
        let mut life = ModelLife::new(20);
        assert!(!life.expired(19) && life.expired(20));
        life.rejected(1);
        assert!(
            !life.expired(5),
            "unchanged until the renewed model's step is accepted"
        );
        life.accepted_fresh();
        assert!(life.expired(1) && !life.expired(0));
        for _ in 0..7 {
            life.served();
        }
        assert!(life.expired(1));
        life.served();
        assert!(!life.expired(1) && life.expired(2));
        life.rejected(1);
        life.accepted_fresh();
        assert!(life.expired(1));
        for _ in 0..8 * 6 {
            life.served();
        }
        assert!(!life.expired(19) && life.expired(20), "at most the longest");
        life.accepted_fresh();
        assert!(
            life.expired(20),
            "an acceptance without a rejection changes nothing"
        );
    }

    /// The Woodbury solve equals the dense solve of (I − h J̃) x = b.
    #[test]
    fn low_rank_solve_matches_the_dense_matrix() {
        let (w, nn) = (3, 4);
        let n = w * nn;
        let local: Vec<f64> = (0..nn * w * w)
            .map(|i| ((i * 7 % 11) as f64 - 5.0) * 0.3)
            .collect();
        let by_stretch: Vec<f64> = (0..nn * w * 3).map(|i| (i as f64 * 0.61).cos()).collect();
        let response: Vec<Vec<f64>> = (0..3)
            .map(|p| {
                (0..3 * nn)
                    .map(|i| ((i + 3 * p) as f64 * 0.37).sin())
                    .collect()
            })
            .collect();
        let v = vec![
            (0, vec![1.0, 0.0, 0.0]),
            (2, vec![0.6, 0.8, 0.0]),
            (3, vec![0.0, 0.0, 1.0]),
        ];
        let model = LinearModel {
            width: w,
            nodes: nn,
            local,
            by_stretch,
            response,
            v,
            pole_stretch: 1.0,
        };
        let hg = 0.7;
        // Dense I − hg J̃, column by column from apply().
        let mut dense = vec![0.0; n * n];
        for c in 0..n {
            let mut e = vec![0.0; n];
            e[c] = 1.0;
            let col = model.apply(&e);
            for r in 0..n {
                dense[r * n + c] = f64::from(u8::from(r == c)) - hg * col[r];
            }
        }
        let b: Vec<f64> = (0..n).map(|i| (i as f64).cos()).collect();
        let mut x = b.clone();
        model.factor(hg).unwrap().solve(&mut x);
        let mut y = b.clone();
        Lu::new(dense, n).unwrap().solve(&mut y);
        for (a, c) in x.iter().zip(&y) {
            assert!((a - c).abs() < 1e-12, "{x:?} vs {y:?}");
        }
    }
}
