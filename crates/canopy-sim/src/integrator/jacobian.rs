//! The Rosenbrock-W method's matrix `W = I / (h γ) - J` over the live components, factored
//! once per step and solved four times.
//!
//! Most of a multibody state is kinematic: a body's position moves at its velocity, and its
//! attitude quaternion turns at its rates, whatever the forces. Those rows of `W` are
//! eliminated before the dense factorisation ([`KinematicBlock`]): with `K` the kinematic rows
//! and `Q` the rest, `x_K = W_KK⁻¹ (b_K - W_KD x_D)` (each block's `W_KK` is at most 4 x 4, `D`
//! its driver in `Q`), and the Schur complement `S = W_QQ - W_QK W_KK⁻¹ W_KD` is factored in
//! its place. A body of 13 components leaves 6 (velocity and rates), so the factorisation of
//! `n` bodies costs `(6n)³/3` instead of `(13n)³/3`, 10 times fewer operations. The result is
//! the solution of the full system, not an approximation of it, when the blocks are what they
//! claim; where a block's rows did depend on other components, the `W` actually solved is
//! another approximation of `I / (h γ) - J`, which a W-method's order does not depend on.

use std::ops::Range;

/// Components whose derivative depends only on themselves and on `driver`: a body's position
/// (driven by its velocity) or attitude quaternion (driven by its rates). The Rosenbrock-W
/// solve eliminates them (`jacobian`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KinematicBlock {
    /// The kinematic components.
    pub rows: Range<usize>,
    /// The components their derivative depends on besides themselves.
    pub driver: Range<usize>,
}

/// Accepted steps a Jacobian is kept for while steps keep passing: the line stiffness changes
/// as canopies inflate and lines go slack, and a stale `W` shows first as rejected steps.
const JACOBIAN_MAX_AGE: usize = 20;

/// Largest block eliminated, and largest driver (a quaternion's 4 rows, a body's 3 rates); a
/// larger one stays in the dense system.
const MAX_BLOCK: usize = 4;

/// One eliminated block, in fixed arrays: at most [`MAX_BLOCK`] rows and driver components.
#[derive(Clone, Copy, Debug, Default)]
struct Block {
    /// Rows (m) and driver components (c).
    m: usize,
    c: usize,
    /// Its rows, as local indices (into `index`, the Jacobian's order).
    rows: [usize; MAX_BLOCK],
    /// Its rows, as indices into the full state (the solve's order).
    rows_full: [usize; MAX_BLOCK],
    /// Where its driver starts in `reduced`: a driver is a run of consecutive live components
    /// none of which is eliminated, so its positions there are consecutive too.
    driver: usize,
    /// Where its rows start among all blocks' rows (the columns of `coupling`).
    first: usize,
    /// `W_KK⁻¹`, m x m row-major.
    inverse: [f64; MAX_BLOCK * MAX_BLOCK],
    /// `W_KK⁻¹ J_KD`, m x c row-major: `x_K = W_KK⁻¹ b_K + gain x_D`.
    gain: [f64; MAX_BLOCK * MAX_BLOCK],
}

/// The finite-difference Jacobian over the live components and the factors of `W`.
#[derive(Clone, Debug, Default)]
pub(super) struct Jacobian {
    /// Live component indices, in increasing order (the matrix's row and column order).
    pub(super) index: Vec<usize>,
    /// `∂f_r/∂y_c`, row-major over `index`.
    pub(super) matrix: Vec<f64>,
    /// Local indices of the components not eliminated, in order: the rows and columns of `S`.
    reduced: Vec<usize>,
    /// The same components as indices into the full state.
    reduced_full: Vec<usize>,
    blocks: Vec<Block>,
    /// Every block's rows, in block order (local indices).
    block_rows: Vec<usize>,
    /// `J_QQ` (reduced x reduced) and `J_QK` (reduced x block rows), row-major, gathered from
    /// `matrix` once per Jacobian (`gathered` says whether they are of the current one).
    j_qq: Vec<f64>,
    coupling: Vec<f64>,
    gathered: bool,
    /// The step and `γ` that `lu` holds the factors of `W` for, if they are of the current
    /// Jacobian.
    factored_for: Option<(f64, f64)>,
    /// LU factors of `S` (unit lower triangle below the diagonal), row-major.
    lu: Vec<f64>,
    /// Row exchanged with at each elimination step.
    pivots: Vec<usize>,
    /// Accepted steps since `matrix` was computed; `None` when it is out of date.
    age: Option<usize>,
    /// Whether `matrix` was computed for the step being tried.
    pub(super) fresh: bool,
    /// A state component whose perturbation gave a non-finite derivative, if the last
    /// Jacobian met one: no smaller step can help that.
    pub(super) non_finite: Option<usize>,
    /// Work vectors for the solves: each block row's `W_KK⁻¹ b_K`, and the reduced system's
    /// right-hand side and solution.
    block_start: Vec<f64>,
    reduced_x: Vec<f64>,
}

impl Jacobian {
    /// Marks the Jacobian out of date (a discrete change, or a new live set).
    pub(super) fn invalidate(&mut self) {
        self.age = None;
    }

    /// Drops the elimination structure, to be rebuilt for new kinematic blocks.
    pub(super) fn forget_structure(&mut self) {
        self.index.clear();
        self.age = None;
    }

    /// Whether a new Jacobian is due before the next step.
    pub(super) fn due(&self) -> bool {
        self.age.is_none()
    }

    /// Notes a Jacobian just computed into `matrix`.
    pub(super) fn computed(&mut self) {
        self.age = Some(0);
        self.fresh = true;
        self.gathered = false;
        self.factored_for = None;
    }

    /// Notes one accepted step.
    pub(super) fn accepted(&mut self) {
        self.age = self.age.map(|a| a + 1).filter(|&a| a < JACOBIAN_MAX_AGE);
        self.fresh = false;
    }

    /// Whether a rejected step should be retried with a new Jacobian.
    pub(super) fn retry_with_new(&mut self) -> bool {
        if self.fresh {
            false
        } else {
            self.age = None;
            true
        }
    }

    /// Sets the live components (`runs` of consecutive indices) and which of them to eliminate:
    /// a block is eliminated when its rows and driver (not empty, each at most [`MAX_BLOCK`])
    /// are all live, and no row of it is another block's or a driver (so `S` keeps at least
    /// the drivers). Keeps the arrays when the live set is the one they were
    /// built for ([`Jacobian::forget_structure`] after new `kinematics`).
    pub(super) fn set_structure(&mut self, runs: &[(usize, usize)], kinematics: &[KinematicBlock]) {
        let live = runs.iter().flat_map(|&(a, b)| a..b);
        if self.index.iter().copied().eq(live.clone()) && !self.index.is_empty() {
            return;
        }
        self.index.clear();
        self.index.extend(live);
        self.gathered = false;
        let n = self.index.len();
        let local = |i: usize| self.index.binary_search(&i).ok();
        let all_live = |r: &Range<usize>| r.clone().all(|i| local(i).is_some());
        let overlaps = |a: &Range<usize>, b: &Range<usize>| a.start < b.end && b.start < a.end;
        let chosen: Vec<&KinematicBlock> = kinematics
            .iter()
            .filter(|k| !k.driver.is_empty() && k.rows.len() <= MAX_BLOCK)
            .filter(|k| k.driver.len() <= MAX_BLOCK)
            .filter(|k| all_live(&k.rows) && all_live(&k.driver) && !overlaps(&k.rows, &k.driver))
            .filter(|k| {
                kinematics.iter().all(|o| {
                    std::ptr::eq(*k, o)
                        || (!overlaps(&k.rows, &o.rows) && !overlaps(&k.rows, &o.driver))
                })
            })
            .collect();
        let mut eliminated = vec![false; n];
        for k in &chosen {
            for i in k.rows.clone() {
                eliminated[local(i).expect("live")] = true;
            }
        }
        self.reduced.clear();
        self.reduced.extend((0..n).filter(|&l| !eliminated[l]));
        self.reduced_full.clear();
        self.reduced_full
            .extend(self.reduced.iter().map(|&l| self.index[l]));
        let mut position = vec![usize::MAX; n];
        for (p, &l) in self.reduced.iter().enumerate() {
            position[l] = p;
        }
        self.blocks.clear();
        self.block_rows.clear();
        for k in chosen {
            let mut b = Block {
                m: k.rows.len(),
                c: k.driver.len(),
                first: self.block_rows.len(),
                ..Block::default()
            };
            for (r, i) in k.rows.clone().enumerate() {
                b.rows[r] = local(i).expect("live");
                b.rows_full[r] = i;
            }
            b.driver = position[local(k.driver.start).expect("live")];
            debug_assert!(
                k.driver
                    .clone()
                    .enumerate()
                    .all(|(c, i)| position[local(i).expect("live")] == b.driver + c),
                "a driver's components are consecutive in the reduced system"
            );
            self.block_rows.extend_from_slice(&b.rows[..b.m]);
            self.blocks.push(b);
        }
        self.block_start.resize(self.block_rows.len(), 0.0);
    }

    /// Gathers `J_QQ` and `J_QK` from `matrix` (once per Jacobian).
    fn gather(&mut self) {
        let n = self.index.len();
        let j = &self.matrix;
        self.j_qq.clear();
        self.coupling.clear();
        for &qi in &self.reduced {
            let row = &j[qi * n..(qi + 1) * n];
            self.j_qq.extend(self.reduced.iter().map(|&qj| row[qj]));
            self.coupling
                .extend(self.block_rows.iter().map(|&k| row[k]));
        }
        self.gathered = true;
    }

    /// Factors `W = I / (h γ) - J` (`gamma` the method's diagonal): each block's `W_KK` is
    /// inverted and the Schur complement LU-factored with partial pivoting. False if singular.
    pub(super) fn factor(&mut self, h: f64, gamma: f64) -> bool {
        if self.factored_for == Some((h, gamma)) {
            return true;
        }
        self.factored_for = None;
        if !self.gathered {
            self.gather();
        }
        let n = self.index.len();
        let nq = self.reduced.len();
        let nk = self.block_rows.len();
        let diag = 1.0 / (h * gamma);
        let j = &self.matrix;
        let lu = &mut self.lu;
        lu.clear();
        lu.extend(self.j_qq.iter().map(|v| -v));
        for i in 0..nq {
            lu[i * nq + i] += diag;
        }
        for b in &mut self.blocks {
            let block = BlockFactor {
                j,
                n,
                reduced: &self.reduced,
                coupling: &self.coupling,
                nk,
                diag,
            };
            let ok = match (b.m, b.c) {
                // the simulator's two shapes, as constants: the kernel's loops unroll
                (3, 3) => block.factor(b, 3, 3, lu),
                (4, 3) => block.factor(b, 4, 3, lu),
                (m, c) => block.factor(b, m, c, lu),
            };
            if !ok {
                return false;
            }
        }
        let ok = lu_factor(lu, nq, &mut self.pivots);
        if ok {
            self.factored_for = Some((h, gamma));
        }
        ok
    }

    /// Solves `W x = b` for the live components, `b` read from `full` and `x` written back
    /// into it (the other components are left as they are).
    pub(super) fn solve(&mut self, full: &mut [f64]) {
        let nk = self.block_rows.len();
        // each block's part with its driver at rest: W_KK⁻¹ b_K
        for b in &self.blocks {
            let start = &mut self.block_start[b.first..b.first + b.m];
            match b.m {
                3 => block_start(b, 3, full, start),
                4 => block_start(b, 4, full, start),
                m => block_start(b, m, full, start),
            }
        }
        // the reduced right-hand side b_Q - W_QK W_KK⁻¹ b_K = b_Q + J_QK W_KK⁻¹ b_K
        let xq = &mut self.reduced_x;
        xq.clear();
        xq.extend(self.reduced_full.iter().map(|&i| full[i]));
        if nk > 0 {
            for (v, j_qk) in xq.iter_mut().zip(self.coupling.chunks_exact(nk)) {
                *v += j_qk
                    .iter()
                    .zip(&self.block_start)
                    .map(|(a, s)| a * s)
                    .sum::<f64>();
            }
        }
        lu_solve(&self.lu, &self.pivots, xq);
        for (&i, &v) in self.reduced_full.iter().zip(xq.iter()) {
            full[i] = v;
        }
        for b in &self.blocks {
            let start = &self.block_start[b.first..b.first + b.m];
            match (b.m, b.c) {
                (3, 3) => block_back(b, 3, 3, start, xq, full),
                (4, 3) => block_back(b, 4, 3, start, xq, full),
                (m, c) => block_back(b, m, c, start, xq, full),
            }
        }
    }
}

/// What a block's part of the factorisation reads: the Jacobian (`n` x `n`), the reduced
/// components, `J_QK` (`nk` columns) and `1 / (h γ)`.
struct BlockFactor<'a> {
    j: &'a [f64],
    n: usize,
    reduced: &'a [usize],
    coupling: &'a [f64],
    nk: usize,
    diag: f64,
}

impl BlockFactor<'_> {
    /// Inverts the block's `W_KK` (m x m), forms its gain `W_KK⁻¹ J_KD` (m x c) and takes
    /// `J_QK gain` off the Schur complement `s` (W_QK = -J_QK, W_KD = -J_KD); false if
    /// `W_KK` is singular. Inlined with constant sizes where it is called.
    #[inline(always)]
    fn factor(&self, b: &mut Block, m: usize, c: usize, s: &mut [f64]) -> bool {
        let (j, n) = (self.j, self.n);
        let mut w = [0.0; MAX_BLOCK * MAX_BLOCK];
        for r in 0..m {
            let row = &j[b.rows[r] * n..(b.rows[r] + 1) * n];
            for k in 0..m {
                w[r * m + k] = -row[b.rows[k]];
            }
            w[r * m + r] += self.diag;
        }
        if !invert(&mut w, m, &mut b.inverse) {
            return false;
        }
        let mut j_kd = [0.0; MAX_BLOCK * MAX_BLOCK];
        for k in 0..m {
            let row = &j[b.rows[k] * n..(b.rows[k] + 1) * n];
            for col in 0..c {
                j_kd[k * c + col] = row[self.reduced[b.driver + col]];
            }
        }
        for r in 0..m {
            for col in 0..c {
                let mut sum = 0.0;
                for k in 0..m {
                    sum += b.inverse[r * m + k] * j_kd[k * c + col];
                }
                b.gain[r * c + col] = sum;
            }
        }
        let nq = self.reduced.len();
        for (s_row, j_qk) in s
            .chunks_exact_mut(nq)
            .zip(self.coupling.chunks_exact(self.nk))
        {
            let j_qk = &j_qk[b.first..b.first + m];
            let s_driver = &mut s_row[b.driver..b.driver + c];
            for (col, s) in s_driver.iter_mut().enumerate() {
                let mut sum = 0.0;
                for (r, v) in j_qk.iter().enumerate() {
                    sum += v * b.gain[r * c + col];
                }
                *s -= sum;
            }
        }
        true
    }
}

/// `start = W_KK⁻¹ b_K` for block `b` (`m` rows), `b` read from the full vector.
#[inline(always)]
fn block_start(b: &Block, m: usize, full: &[f64], start: &mut [f64]) {
    let mut b_k = [0.0; MAX_BLOCK];
    for (slot, &i) in b_k.iter_mut().zip(&b.rows_full[..m]) {
        *slot = full[i];
    }
    for (r, out) in start.iter_mut().enumerate().take(m) {
        let mut sum = 0.0;
        for (k, v) in b_k.iter().enumerate().take(m) {
            sum += b.inverse[r * m + k] * v;
        }
        *out = sum;
    }
}

/// `x_K = start + gain x_D` for block `b` (`m` rows, `c` driver components), `x_D` read from
/// the reduced solution `xq`, `x_K` written into the full vector.
#[inline(always)]
fn block_back(b: &Block, m: usize, c: usize, start: &[f64], xq: &[f64], full: &mut [f64]) {
    let x_d = &xq[b.driver..b.driver + c];
    for r in 0..m {
        let mut moved = 0.0;
        for (col, v) in x_d.iter().enumerate() {
            moved += b.gain[r * c + col] * v;
        }
        full[b.rows_full[r]] = start[r] + moved;
    }
}

/// `inverse = a⁻¹` for the `m x m` row-major `a` (overwritten), by Gauss-Jordan elimination
/// with partial pivoting; false if `a` is singular.
#[inline(always)]
fn invert(a: &mut [f64], m: usize, inverse: &mut [f64]) -> bool {
    for r in 0..m {
        for c in 0..m {
            inverse[r * m + c] = if r == c { 1.0 } else { 0.0 };
        }
    }
    for k in 0..m {
        let p = (k..m)
            .max_by(|&r, &s| a[r * m + k].abs().total_cmp(&a[s * m + k].abs()))
            .unwrap_or(k);
        let pivot = a[p * m + k];
        if pivot == 0.0 || !pivot.is_finite() {
            return false;
        }
        for c in 0..m {
            a.swap(k * m + c, p * m + c);
            inverse.swap(k * m + c, p * m + c);
        }
        for c in 0..m {
            a[k * m + c] /= pivot;
            inverse[k * m + c] /= pivot;
        }
        for r in (0..m).filter(|&r| r != k) {
            let l = a[r * m + k];
            if l != 0.0 {
                for c in 0..m {
                    a[r * m + c] -= l * a[k * m + c];
                    inverse[r * m + c] -= l * inverse[k * m + c];
                }
            }
        }
    }
    true
}

/// LU-factors the `n x n` row-major `lu` in place with partial pivoting (unit lower triangle
/// below the diagonal); false if it is singular.
fn lu_factor(lu: &mut [f64], n: usize, pivots: &mut Vec<usize>) -> bool {
    pivots.clear();
    for k in 0..n {
        let mut p = k;
        for r in k + 1..n {
            if lu[r * n + k].abs() > lu[p * n + k].abs() {
                p = r;
            }
        }
        pivots.push(p);
        let pivot = lu[p * n + k];
        if pivot == 0.0 || !pivot.is_finite() {
            return false;
        }
        if p != k {
            for c in 0..n {
                lu.swap(k * n + c, p * n + c);
            }
        }
        let (top, below) = lu.split_at_mut((k + 1) * n);
        let row_k = &top[k * n + k + 1..(k + 1) * n];
        for row in below.chunks_exact_mut(n) {
            let l = row[k] / pivot;
            row[k] = l;
            if l != 0.0 {
                for (v, u) in row[k + 1..].iter_mut().zip(row_k) {
                    *v -= l * u;
                }
            }
        }
    }
    true
}

/// Solves `LU x = P b` in place, with the factors of [`lu_factor`].
fn lu_solve(lu: &[f64], pivots: &[usize], x: &mut [f64]) {
    let n = x.len();
    for (k, &p) in pivots.iter().enumerate() {
        x.swap(k, p);
    }
    for r in 1..n {
        let row = &lu[r * n..r * n + r];
        let s: f64 = row.iter().zip(&x[..r]).map(|(l, v)| l * v).sum();
        x[r] -= s;
    }
    for r in (0..n).rev() {
        let row = &lu[r * n + r + 1..(r + 1) * n];
        let s: f64 = row.iter().zip(&x[r + 1..]).map(|(u, v)| u * v).sum();
        x[r] = (x[r] - s) / lu[r * n + r];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two "bodies" of the simulator's layout (position 3, velocity 3, quaternion 4, rates 3;
    /// written out here, since the integrator does not import the simulator) with a few
    /// components not live: a Jacobian with the kinematic structure (positions
    /// driven by velocities, quaternions by themselves and rates) and dense elsewhere.
    fn structured(live: &[(usize, usize)]) -> (Jacobian, Vec<KinematicBlock>) {
        let blocks: Vec<KinematicBlock> = [0, 13]
            .iter()
            .flat_map(|&o| {
                [
                    KinematicBlock {
                        rows: o..o + 3,
                        driver: o + 3..o + 6,
                    },
                    KinematicBlock {
                        rows: o + 6..o + 10,
                        driver: o + 10..o + 13,
                    },
                ]
            })
            .collect();
        let mut jac = Jacobian::default();
        jac.set_structure(live, &[]);
        let n = jac.index.len();
        // a fixed pseudo-random fill, stiff in the dense rows
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        jac.matrix = vec![0.0; n * n];
        for (r, &i) in jac.index.iter().enumerate() {
            for (c, &k) in jac.index.iter().enumerate() {
                let (body_i, slot_i) = (i / 13, i % 13);
                let (body_k, slot_k) = (k / 13, k % 13);
                let allowed = match slot_i {
                    0..3 => body_k == body_i && slot_k == slot_i + 3,
                    6..10 => body_k == body_i && (6..13).contains(&slot_k),
                    _ => true,
                };
                if allowed {
                    jac.matrix[r * n + c] = if slot_i < 3 { 1.0 } else { 3000.0 * next() };
                }
            }
        }
        (jac, blocks)
    }

    #[test]
    fn eliminating_the_kinematic_blocks_solves_the_full_system() {
        let live = [(0, 13), (13, 26)];
        let (mut dense, blocks) = structured(&live);
        let mut reduced = dense.clone();
        reduced.forget_structure();
        reduced.set_structure(&live, &blocks);
        assert_eq!(reduced.reduced.len(), 12, "velocities and rates are left");
        let b: Vec<f64> = (0..26).map(|i| ((i * 7 % 11) as f64 - 5.0) * 0.3).collect();
        for h in [1e-3, 0.05, 0.5] {
            assert!(dense.factor(h, 0.4) && reduced.factor(h, 0.4));
            let (mut x_dense, mut x_reduced) = (b.clone(), b.clone());
            dense.solve(&mut x_dense);
            reduced.solve(&mut x_reduced);
            // W x = b holds for the reduced solution, as for the dense one
            let n = 26;
            for r in 0..n {
                let w_x: f64 = (0..n)
                    .map(|c| {
                        let w =
                            if r == c { 1.0 / (h * 0.4) } else { 0.0 } - dense.matrix[r * n + c];
                        w * x_reduced[c]
                    })
                    .sum();
                assert!(
                    (w_x - b[r]).abs() < 1e-9 * (1.0 + b[r].abs()),
                    "row {r}: {w_x} vs {}",
                    b[r]
                );
                assert!(
                    (x_dense[r] - x_reduced[r]).abs() < 1e-11 * (1.0 + x_dense[r].abs()),
                    "h {h} component {r}: {} vs {}",
                    x_dense[r],
                    x_reduced[r]
                );
            }
        }
    }

    #[test]
    fn a_block_with_a_driver_not_live_stays_in_the_dense_system() {
        // the second body's rates are not live: its quaternion block cannot be eliminated
        let live = [(0, 23)];
        let (_, blocks) = structured(&[(0, 26)]);
        let mut jac = Jacobian::default();
        jac.set_structure(&live, &blocks);
        // body 0: 6 left; body 1: velocity 3 and its quaternion 4 (rates 0-2 of it not live)
        assert_eq!(jac.reduced.len(), 6 + 3 + 4);
        assert_eq!(jac.blocks.len(), 3);
    }
}
