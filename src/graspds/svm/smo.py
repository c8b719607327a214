"""SMO-type solver for the dual of :mod:`graspds.svm.dual` (thesis Sec. 4.3.3), compiled with numba.

Each iteration scans the rows once, computing the dual gradient
G_r = s_r F_{b_r} - c_r from F = K a (kept up to date), and picks the working set
with the **maximal KKT violation** among

* a *pair* of rows in one equality group (the bias equality or a nu sum): Platt's
  pairwise update [Platt 1998] with the second-order pair choice of Fan, Chen & Lin
  (2005, "WSS2", as in libsvm): i = argmax over I_up of -y_r G_r, j maximising the
  guaranteed decrease b_ij^2 / a_ij. This is how the value multipliers move under
  the equality constraint of Eq. (4.6);
* a single free row (gradient inequality, or a value row when the bias is fixed):
  the clipped Newton step of Eq. (4.13), beta_l <- clip(beta_l - G_l / H_ll, 0, C);
* a gradient-equality block (one point, N axes, rows beta+ and beta-): the vector
  step of Eq. (4.18), beta_l <- beta_l - H_ll^{-1} (grad h(x_l) - d_l), taken
  exactly (Cholesky) for a hard, tube-less block and, with an epsilon tube and/or a
  box, as the exact minimiser of the block sub-problem
  1/2 b^T H_ll b + g^T b + eps |b|_1, |b| <= C, by coordinate descent on the net
  multiplier b = beta+ - beta- (one sweep is exact for the RBF kernel, whose
  H_ll = 2 gamma I).

Every step exactly minimises the dual over its working set, so the objective never
increases (the thesis' argument for Eqs. (4.13)/(4.18)). Stopping: the largest KKT
violation (see :func:`graspds.svm.dual.kkt_violations`) falls to ``tol``.

Code map: one iteration of :func:`_solve` is working-set selection
(:func:`_select_working_set`, :func:`_second_row`), the stopping test
(:func:`_stopping_test`), one analytic sub-problem update (:func:`_pair_update`,
:func:`_single_update` for Eq. (4.13), :func:`_block_update` for Eq. (4.18)) and
the gradient update of F through the Gram-column cache (:func:`_add_column`); the
kernel, the cache, the rows and the settings travel as small NamedTuples
(:class:`Kernel`, :class:`GramCache`, :class:`Rows`, :class:`Settings`).

Three additions the thesis does not describe, all keeping the objective
non-increasing:

* *shrinking* (libsvm's heuristic): rows on a bound that cannot take part in a
  violating step are skipped by the scans; they are brought back, and checked,
  before the solver stops;
* a *subspace Newton step* (:func:`_subspace_step`) on the free rows when SMO
  zig-zags, i.e. when over a window of ``NEWTON_EVERY`` iterations fewer than one
  distinct row per 8 iterations was updated. Gradient constraints at nearby points
  with similar (or opposite) directions make the dual very ill-conditioned (the
  Gram of their J(x) d features is nearly singular), and coordinate steps then
  crawl;
* an *exact polish* (:func:`_polish`): the iterates run in chunks of
  max(POLISH_CHUNK, 20 n_r) updates; when a chunk did not shrink the KKT gap
  tenfold and at most ``POLISH_MAX_ROWS`` rows are active (not shrunk), the dual
  over the active rows (the others fixed) is solved by the Clarabel backend and the
  iterates continue from there (kept only if the dual decreased). This ends the
  slow tail where rows keep swapping between free and C.

Known limit: when labels and directions are close to random at the kernel's scale
(e.g. position noise as large as the trajectories themselves), the active set is
large and changes slowly, and the iterates may reach ``max_iter`` first (a
:class:`~graspds.errors.ConvergenceWarning`); the QP backend is the better tool
there (the noisy family of ``graspds bench gsvm`` measures both).

Warm start: with ``warm_start`` the value rows are solved first with the gradient
multipliers held at zero, i.e. the plain SVM solution (the thesis initialises its
QP with the standard SVM solution, Sec. 3.4.1), then all rows are released.

Kernel cache: Gram columns are computed on demand and kept in an LRU cache of
``cache_size`` MB (columns of n_b float64 each); memory is
min(n_b, cache columns) * n_b * 8 bytes, and time per iteration is O(active rows)
plus O(n_b) for the update of F and one or two column computations (O(n_b d) each)
on a cache miss. A Newton step costs O(n_free^3) and is skipped above
``NEWTON_MAX_FREE`` free rows.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from .dual import DualProblem, cross_gram, initial_multipliers
from .jit_kernels import RBF, basis_pair, fill_column
from .kernels import make_kernel
from .qp import solve_qp

TAU = 1e-12
"""Curvature floor for degenerate pairs/rows (libsvm's TAU)."""

NEWTON_EVERY = 200
"""Window (SMO iterations) of the zig-zag test: when fewer than 1/8 as many distinct rows
as iterations were updated in it, a subspace Newton step (:func:`_subspace_step`) is taken."""
NEWTON_MAX_FREE = 1500
"""Skip the Newton step when more rows than this are free (its cost grows as n_free^3)."""

NEWTON_REPEATS = 3
"""Newton steps taken back to back when zig-zag is detected (the free set changes between them)."""

POLISH_CHUNK = 20_000
"""SMO iterations between two stall checks (at least 20 per row)."""
POLISH_MAX_ROWS = 1500
"""Largest active set handed to the exact sub-problem solve (:func:`_polish`)."""
POLISH_MAX = 10
"""Most exact sub-problem solves per run."""

CONVERGED = 0
MAX_ITER = 1
DIVERGED = 2
GO = -1
"""Stopping-test outcome: iterate on (:func:`_stopping_test`)."""
UNSHRINK = -2
"""Stopping-test outcome: bring the shrunk rows back and test again."""


@dataclass(frozen=True)
class SMOResult:
    """Outcome of :func:`solve_smo`: multipliers, F = K a, iterations, status code, gap."""

    lam: np.ndarray
    F: np.ndarray
    n_iter: int
    status: int
    worst_row: int
    gap: float


class Kernel(NamedTuple):
    """The kernel and the bases of a dual problem (ids of :mod:`graspds.svm.jit_kernels`)."""

    points: np.ndarray
    dirs: np.ndarray
    isv: np.ndarray
    kid: int
    gamma: float
    coef0: float
    degree: int


class GramCache(NamedTuple):
    """LRU cache of Gram columns: ``cols`` (cap, n_b), the slot of each basis
    (``slot_of``, -1: not cached), the basis of each slot, the last use of each slot
    and ``meta = [clock, slots in use]``."""

    cols: np.ndarray
    slot_of: np.ndarray
    base_of: np.ndarray
    stamp: np.ndarray
    meta: np.ndarray


class Rows(NamedTuple):
    """The dual's rows (:class:`graspds.svm.dual.DualProblem` fields): basis, sign,
    linear term c_r, upper bound, equality group (-1: none) with its coefficient,
    and the gradient-equality blocks (block id per row, first row and basis per block)."""

    base: np.ndarray
    sign: np.ndarray
    lin: np.ndarray
    upper: np.ndarray
    group: np.ndarray
    gcoef: np.ndarray
    n_groups: int
    block: np.ndarray
    block_row0: np.ndarray
    block_base0: np.ndarray


class Settings(NamedTuple):
    """Stopping and safeguard settings of one :func:`_solve` call."""

    tol: float
    max_iter: int
    diverge_limit: float
    newton_every: int
    newton_max_free: int


@njit(cache=True)
def _column(b, gram, kernel):
    """Slot of the cache holding Gram column b (computed on a miss; LRU eviction)."""
    meta = gram.meta
    meta[0] += 1
    s = gram.slot_of[b]
    if s >= 0:
        gram.stamp[s] = meta[0]
        return s
    if meta[1] < gram.cols.shape[0]:
        s = meta[1]
        meta[1] += 1
    else:
        s = np.argmin(gram.stamp)
        gram.slot_of[gram.base_of[s]] = -1
    gram.base_of[s] = b
    gram.slot_of[b] = s
    gram.stamp[s] = meta[0]
    fill_column(gram.cols[s], b, kernel.points, kernel.dirs, kernel.isv, kernel.kid, kernel.gamma,
                kernel.coef0, kernel.degree)
    return s


@njit(cache=True)
def _add_column(F, alpha, b, gram, kernel):
    """The gradient update F += alpha * K[:, b] after basis b's net multiplier moved by alpha."""
    col = gram.cols[_column(b, gram, kernel)]
    for c in range(F.shape[0]):
        F[c] += alpha * col[c]


@njit(cache=True)
def _block_step(beta, g, H, eps, U):
    """Minimiser of 1/2 d^T H d + g^T d + eps |beta + d|_1 over |beta + d| <= U; returns new beta."""
    N = beta.shape[0]
    new = beta.copy()
    if eps == 0.0 and not np.isfinite(U):
        L = np.zeros((N, N))
        ok = True
        for i in range(N):
            for j in range(i + 1):
                s = H[i, j]
                for k in range(j):
                    s -= L[i, k] * L[j, k]
                if i == j:
                    if s <= TAU:
                        ok = False
                        break
                    L[i, i] = np.sqrt(s)
                else:
                    L[i, j] = s / L[j, j]
            if not ok:
                break
        if ok:
            z = np.empty(N)
            for i in range(N):
                s = -g[i]
                for k in range(i):
                    s -= L[i, k] * z[k]
                z[i] = s / L[i, i]
            for i in range(N - 1, -1, -1):
                s = z[i]
                for k in range(i + 1, N):
                    s -= L[k, i] * z[k]
                z[i] = s / L[i, i]
            for i in range(N):
                new[i] = beta[i] + z[i]
            return new
    grad = g.copy()
    for _ in range(100):
        change = 0.0
        for j in range(N):
            h = H[j, j] if H[j, j] > TAU else TAU
            z = new[j] - grad[j] / h
            mag = abs(z) - eps / h
            v = 0.0
            if mag > 0.0:
                v = mag if z > 0.0 else -mag
            if v > U:
                v = U
            elif v < -U:
                v = -U
            dv = v - new[j]
            if dv != 0.0:
                for k in range(N):
                    grad[k] += H[k, j] * dv
                new[j] = v
                change = max(change, abs(dv))
        if change <= 1e-15 * (1.0 + np.max(np.abs(new))):
            break
    return new


@njit(cache=True)
def _cholesky_solve(L, B):
    """Solve (L L^T) X = B by forward and back substitution, L lower triangular."""
    n, k = B.shape
    X = B.copy()
    for c in range(k):
        for i in range(n):
            acc = X[i, c]
            for m in range(i):
                acc -= L[i, m] * X[m, c]
            X[i, c] = acc / L[i, i]
        for i in range(n - 1, -1, -1):
            acc = X[i, c]
            for m in range(i + 1, n):
                acc -= L[m, i] * X[m, c]
            X[i, c] = acc / L[i, i]
    return X


@njit(cache=True)
def _newton_direction(S, n_s, rows, F, Q, g, gram, kernel):
    """Newton direction d on rows S[:n_s]: min 1/2 d^T Q d + g^T d s.t. the group sums of d are 0.

    Fills Q (n_s, n_s) and g; Cholesky of Q + tau I with the equalities eliminated by
    their Schur complement.
    """
    base, sign, lin, group, gcoef = rows.base, rows.sign, rows.lin, rows.group, rows.gcoef
    dmax = 0.0
    for a in range(n_s):
        ra = S[a]
        col = gram.cols[_column(base[ra], gram, kernel)]
        for b in range(n_s):
            Q[a, b] = sign[ra] * sign[S[b]] * col[base[S[b]]]
        g[a] = sign[ra] * F[base[ra]] - lin[ra]
        dmax = max(dmax, Q[a, a])
    A = Q[:n_s, :n_s].copy()
    tau = 1e-10 * dmax + 1e-300
    for a in range(n_s):
        A[a, a] += tau
    L = np.linalg.cholesky(A)
    used = np.zeros(rows.n_groups, dtype=np.bool_)
    for a in range(n_s):
        if group[S[a]] >= 0:
            used[group[S[a]]] = True
    groups = np.flatnonzero(used)
    n_e = groups.shape[0]
    rhs = np.zeros((n_s, 1 + n_e))
    for a in range(n_s):
        rhs[a, 0] = -g[a]
        for e in range(n_e):
            if group[S[a]] == groups[e]:
                rhs[a, 1 + e] = gcoef[S[a]]
    X = _cholesky_solve(L, rhs)
    d = X[:, 0].copy()
    if n_e > 0:
        Et = np.ascontiguousarray(rhs[:, 1:])
        Xe = np.ascontiguousarray(X[:, 1:])
        Sc = Et.T @ Xe
        for e in range(n_e):
            Sc[e, e] += 1e-14 * (1.0 + abs(Sc[e, e]))
        mu = np.linalg.solve(Sc, Et.T @ d)
        d -= Xe @ mu
    return d


@njit(cache=True)
def _subspace_step(lam, rows, eligible, F, max_free, gram, kernel):
    """Projected Newton step on the free rows (0 < lambda < U), the others held fixed.

    Rows in an equality group keep inside their box by a ratio test (which keeps the
    group sums); the other rows are projected back onto their box, so a row reaching
    C or 0 does not stop the step. The step length is halved (up to 8 times) until
    the exact change of the dual, g^T D + 1/2 D^T Q D, is negative; failing that, the
    step goes along d up to the first bound (the active-set step). Either way the dual
    never increases. Returns the number of free rows (0: no step taken).
    """
    upper, group, sign = rows.upper, rows.group, rows.sign
    n_r = lam.shape[0]
    n_s = 0
    for r in range(n_r):
        if eligible[r] and lam[r] > 0.0 and lam[r] < upper[r]:
            n_s += 1
    if n_s < 2 or n_s > max_free:
        return 0
    S = np.empty(n_s, dtype=np.int64)
    k = 0
    for r in range(n_r):
        if eligible[r] and lam[r] > 0.0 and lam[r] < upper[r]:
            S[k] = r
            k += 1
    Q = np.empty((n_s, n_s))
    g = np.empty(n_s)
    d = _newton_direction(S, n_s, rows, F, Q, g, gram, kernel)
    slope = 0.0
    for a in range(n_s):
        slope += g[a] * d[a]
    if not slope < 0.0:
        return 0
    theta = 1.0
    for a in range(n_s):
        r = S[a]
        if group[r] >= 0:
            if d[a] < 0.0 and -lam[r] / d[a] < theta:
                theta = -lam[r] / d[a]
            elif d[a] > 0.0 and (upper[r] - lam[r]) / d[a] < theta:
                theta = (upper[r] - lam[r]) / d[a]
    D = np.zeros(n_s)
    accepted = False
    for _ in range(8):
        for a in range(n_s):
            r = S[a]
            D[a] = min(max(lam[r] + theta * d[a], 0.0), upper[r]) - lam[r]
        change = 0.0
        for a in range(n_s):
            acc = 0.0
            for b in range(n_s):
                acc += Q[a, b] * D[b]
            change += D[a] * (g[a] + 0.5 * acc)
        if change < 0.0:
            accepted = True
            break
        theta *= 0.5
    if not accepted:
        # active-set step: along d up to the first bound (a descent for any theta <= 1,
        # since d minimises the regularised quadratic); puts at least one row on its bound
        theta = 1.0
        for a in range(n_s):
            r = S[a]
            if d[a] < 0.0 and -lam[r] / d[a] < theta:
                theta = -lam[r] / d[a]
            elif d[a] > 0.0 and (upper[r] - lam[r]) / d[a] < theta:
                theta = (upper[r] - lam[r]) / d[a]
        if not theta > 0.0:
            return 0
        for a in range(n_s):
            D[a] = theta * d[a]
    for a in range(n_s):
        r = S[a]
        if D[a] == 0.0:
            continue
        old = lam[r]
        new = min(max(old + D[a], 0.0), upper[r])
        if group[r] >= 0 and np.isfinite(upper[r]) and upper[r] - new <= 1e-13 * (1.0 + upper[r]):
            new = upper[r]
        if group[r] >= 0 and new <= 1e-13 * (1.0 + old):
            new = 0.0
        lam[r] = new
        _add_column(F, sign[r] * (new - old), rows.base[r], gram, kernel)
    return n_s


@njit(cache=True)
def _unbounded_ray(lam, snap, rows, F, kdiag, gram, kernel):
    """True when the growth of the hard (U = inf) rows since ``snap`` certifies an unbounded dual.

    The direction D = (lam - snap) restricted to hard rows is a feasible ray when it is
    non-negative and keeps every group sum; along it f(lam + t D) = f + t G^T D +
    t^2/2 D^T Q D, which decreases without bound when the curvature D^T Q D is zero
    (relative 1e-10) and the slope G^T D is negative.
    """
    base, sign, lin, upper, group, gcoef = rows.base, rows.sign, rows.lin, rows.upper, rows.group, rows.gcoef
    n_b = kernel.points.shape[0]
    total = 0.0
    gsum = np.zeros(rows.n_groups)
    a = np.zeros(n_b)
    slope = 0.0
    for r in range(lam.shape[0]):
        if np.isfinite(upper[r]):
            continue
        d = lam[r] - snap[r]
        if d < -1e-12 * (1.0 + lam[r]):
            return False
        if d <= 0.0:
            continue
        total += d
        if group[r] >= 0:
            gsum[group[r]] += gcoef[r] * d
        a[base[r]] += sign[r] * d
        slope += (sign[r] * F[base[r]] - lin[r]) * d
    if total <= 0.0 or slope >= -1e-8 * total:
        return False
    for g in range(rows.n_groups):
        if abs(gsum[g]) > 1e-10 * total:
            return False
    kmax = 0.0
    for b in range(n_b):
        kmax = max(kmax, kdiag[b])
    curv = 0.0
    for b in range(n_b):
        if a[b] != 0.0:
            col = gram.cols[_column(b, gram, kernel)]
            acc = 0.0
            for c in range(n_b):
                acc += col[c] * a[c]
            curv += a[b] * acc
    return curv <= 1e-10 * kmax * total * total


@njit(cache=True)
def _activate_all(act, eligible):
    """Fill ``act`` with every eligible row; returns their number."""
    n = 0
    for r in range(eligible.shape[0]):
        if eligible[r]:
            act[n] = r
            n += 1
    return n


@njit(cache=True)
def _shrink(act, n_act, lam, rows, F, gmax, gmin):
    """Drop from the active rows those on a bound that cannot be part of a violating step now.

    libsvm's shrinking heuristic: a group row that can only move up (down) is dropped
    when its score -y G lies below the group's smallest I_low score (above its
    largest I_up score); a row without a group is dropped when it sits on a bound
    with its gradient pushing it there. F stays exact for every row, so bringing the
    rows back (before stopping) costs nothing.
    """
    base, sign, lin, upper, group, gcoef = rows.base, rows.sign, rows.lin, rows.upper, rows.group, rows.gcoef
    keep = 0
    for q in range(n_act):
        r = act[q]
        G = sign[r] * F[base[r]] - lin[r]
        at_low = lam[r] <= 0.0
        at_up = lam[r] >= upper[r]
        drop = False
        if group[r] < 0:
            drop = (at_low and G > 0.0) or (at_up and G < 0.0)
        elif at_low or at_up:
            y = gcoef[r]
            g = group[r]
            sc = -y * G
            only_up = (y > 0) == at_low
            drop = sc < gmin[g] if only_up else sc > gmax[g]
        if not drop:
            act[keep] = r
            keep += 1
    return keep


@njit(cache=True)
def _select_working_set(rows, lam, F, act, n_act, gmax, gmin, gmax_r):
    """Scan the active rows once for the maximal KKT violation (working-set selection).

    For each equality group, the largest I_up score ``gmax`` (its row ``gmax_r``) and
    the smallest I_low score ``gmin`` of ``-y_r G_r``; for the rows without a group,
    the largest single-row violation. Returns ``(best_free, best_free_r, best_gap,
    best_g)``: the single-row violation and row, the largest group gap
    ``gmax - gmin`` and its group (-1: none).
    """
    base, sign, lin, upper, group, gcoef = rows.base, rows.sign, rows.lin, rows.upper, rows.group, rows.gcoef
    best_free = 0.0
    best_free_r = -1
    for g in range(rows.n_groups):
        gmax[g] = -np.inf
        gmin[g] = np.inf
        gmax_r[g] = -1
    for q in range(n_act):
        r = act[q]
        G = sign[r] * F[base[r]] - lin[r]
        g = group[r]
        if g < 0:
            if lam[r] > 0.0 and G > best_free:
                best_free = G
                best_free_r = r
            if lam[r] < upper[r] and -G > best_free:
                best_free = -G
                best_free_r = r
        else:
            y = gcoef[r]
            sc = -y * G
            can_up = lam[r] < upper[r] if y > 0 else lam[r] > 0.0
            can_down = lam[r] > 0.0 if y > 0 else lam[r] < upper[r]
            if can_up and sc > gmax[g]:
                gmax[g] = sc
                gmax_r[g] = r
            if can_down and sc < gmin[g]:
                gmin[g] = sc
    best_gap = 0.0
    best_g = -1
    for g in range(rows.n_groups):
        if gmax_r[g] >= 0 and gmin[g] < np.inf and gmax[g] - gmin[g] > best_gap:
            best_gap = gmax[g] - gmin[g]
            best_g = g
    return best_free, best_free_r, best_gap, best_g


@njit(cache=True)
def _second_row(rows, lam, F, kdiag, act, n_act, i, g, gram, kernel):
    """WSS2 choice of the pair's second row j in group g for first row i: the largest
    guaranteed decrease b_ij^2 / a_ij among the rows that can move down. Returns
    ``(j, slot of Gram column i)``; j = -1 when no row qualifies."""
    base, sign, lin, upper, group, gcoef = rows.base, rows.sign, rows.lin, rows.upper, rows.group, rows.gcoef
    bi = base[i]
    si = sign[i]
    yi = gcoef[i]
    sci = -yi * (si * F[bi] - lin[i])
    ci = _column(bi, gram, kernel)
    Qii = kdiag[bi]
    j = -1
    best = -np.inf
    for q in range(n_act):
        t = act[q]
        if group[t] != g:
            continue
        yt = gcoef[t]
        can_down = lam[t] > 0.0 if yt > 0 else lam[t] < upper[t]
        if not can_down:
            continue
        Gt = sign[t] * F[base[t]] - lin[t]
        sct = -yt * Gt
        if sct < sci:
            bq = sci - sct
            Qit = si * sign[t] * gram.cols[ci, base[t]]
            aq = Qii + kdiag[base[t]] - 2.0 * yi * yt * Qit
            if aq <= 0.0:
                aq = TAU
            val = bq * bq / aq
            if val > best:
                best = val
                j = t
    return j, ci


@njit(cache=True)
def _pair_update(rows, lam, F, kdiag, i, j, ci, gram, kernel):
    """Platt's analytic update of the pair (i, j) in one equality group, clipped to
    both boxes, then the gradient update of F."""
    base, sign, lin, upper, gcoef = rows.base, rows.sign, rows.lin, rows.upper, rows.gcoef
    bi = base[i]
    si = sign[i]
    yi = gcoef[i]
    sci = -yi * (si * F[bi] - lin[i])
    bj = base[j]
    sj = sign[j]
    yj = gcoef[j]
    Gj = sj * F[bj] - lin[j]
    Qij = si * sj * gram.cols[ci, bj]
    a = kdiag[bi] + kdiag[bj] - 2.0 * yi * yj * Qij
    if a <= 0.0:
        a = TAU
    delta = (sci - (-yj * Gj)) / a
    lim_i = upper[i] - lam[i] if yi > 0 else lam[i]
    lim_j = lam[j] if yj > 0 else upper[j] - lam[j]
    clip = 0
    if delta >= lim_i:
        delta = lim_i
        clip = 1
    if delta >= lim_j:
        delta = lim_j
        clip = 2
    old_i = lam[i]
    old_j = lam[j]
    lam[i] = old_i + yi * delta
    lam[j] = old_j - yj * delta
    if clip == 1:
        lam[i] = upper[i] if yi > 0 else 0.0
    elif clip == 2:
        lam[j] = 0.0 if yj > 0 else upper[j]
    di = si * (lam[i] - old_i)
    dj = sj * (lam[j] - old_j)
    if bi == bj:
        _add_column(F, di + dj, bi, gram, kernel)
    else:
        _add_column(F, di, bi, gram, kernel)
        _add_column(F, dj, bj, gram, kernel)


@njit(cache=True)
def _single_update(rows, lam, F, kdiag, r, gram, kernel):
    """Clipped Newton step of Eq. (4.13) on row r, beta_r <- clip(beta_r - G_r / H_rr, 0, C),
    then the gradient update of F; returns the new multiplier."""
    br = rows.base[r]
    G = rows.sign[r] * F[br] - rows.lin[r]
    q = kdiag[br] if kdiag[br] > TAU else TAU
    new = lam[r] - G / q
    if new < 0.0:
        new = 0.0
    elif new > rows.upper[r]:
        new = rows.upper[r]
    dl = rows.sign[r] * (new - lam[r])
    lam[r] = new
    _add_column(F, dl, br, gram, kernel)
    return new


@njit(cache=True)
def _block_update(rows, lam, F, k, diverge_limit, H, g_blk, beta, gram, kernel):
    """Vector step of Eq. (4.18) on gradient-equality block k (rows beta+ and beta-
    of one point, N axes; :func:`_block_step`), then the gradient update of F.
    ``H``, ``g_blk``, ``beta`` are scratch. Returns the last row whose multiplier
    exceeds ``diverge_limit`` (-1: none)."""
    points, dirs, isv = kernel.points, kernel.dirs, kernel.isv
    lin = rows.lin
    N = points.shape[1]
    r0 = rows.block_row0[k]
    b0 = rows.block_base0[k]
    for m in range(N):
        beta[m] = lam[r0 + m] - lam[r0 + N + m]
        target = 0.5 * (lin[r0 + m] - lin[r0 + N + m])
        g_blk[m] = F[b0 + m] - target
        for n in range(N):
            H[m, n] = basis_pair(kernel.kid, kernel.gamma, kernel.coef0, kernel.degree, points[b0 + m],
                                 dirs[b0 + m], isv[b0 + m], points[b0 + n], dirs[b0 + n], isv[b0 + n])
    eps = -0.5 * (lin[r0] + lin[r0 + N])
    new_beta = _block_step(beta, g_blk, H, eps, rows.upper[r0])
    worst = -1
    for m in range(N):
        db = new_beta[m] - beta[m]
        lam[r0 + m] = max(new_beta[m], 0.0)
        lam[r0 + N + m] = max(-new_beta[m], 0.0)
        if db != 0.0:
            _add_column(F, db, b0 + m, gram, kernel)
        if abs(new_beta[m]) > diverge_limit:
            worst = r0 + m
    return worst


@njit(cache=True)
def _stopping_test(gap, tol, it, max_iter, n_act, n_elig, unshrunk):
    """What the iterates do next given the largest KKT violation ``gap`` on the active
    rows: ``UNSHRINK`` (bring the shrunk rows back and verify on every row: when
    ``gap <= tol``, and once when ``gap <= 10 tol``; libsvm's rule), ``CONVERGED``,
    ``MAX_ITER`` or ``GO`` on."""
    if n_act < n_elig and (gap <= tol or (not unshrunk and gap <= 10.0 * tol)):
        return UNSHRINK
    if gap <= tol:
        return CONVERGED
    if it >= max_iter:
        return MAX_ITER
    return GO


@njit(cache=True)
def _touch(touched, r, it, window_start):
    """Zig-zag bookkeeping: mark row r updated at iteration it; 1 if it is new in the window."""
    new = 1 if touched[r] < window_start else 0
    touched[r] = it
    return new


@njit(cache=True)
def _solve(kernel, gram, rows, settings, lam, F, kdiag, eligible, act, state, n_iter0):
    """SMO iterates on the ``eligible`` rows from iteration ``n_iter0`` until the KKT
    gap reaches ``settings.tol``, ``settings.max_iter`` or divergence.

    Each iteration: zig-zag test (subspace Newton step), unboundedness test, working-set
    selection (:func:`_select_working_set`), stopping test (:func:`_stopping_test`),
    shrinking, then one analytic sub-problem update with its gradient update: a pair
    (:func:`_second_row`, :func:`_pair_update`), a single row (Eq. (4.13),
    :func:`_single_update`) or a gradient-equality block (Eq. (4.18),
    :func:`_block_update`). ``act`` (active rows) and ``state`` (``[n_act, unshrunk,
    since_shrink]``) carry the shrinking state between calls. Returns
    ``(iterations, status, worst_row, gap)``.
    """
    n_r = rows.base.shape[0]
    N = kernel.points.shape[1]
    tol, diverge_limit, newton_every = settings.tol, settings.diverge_limit, settings.newton_every
    gmax = np.empty(rows.n_groups)
    gmin = np.empty(rows.n_groups)
    gmax_r = np.empty(rows.n_groups, dtype=np.int64)
    it = n_iter0
    status = CONVERGED
    worst_row = -1
    gap = 0.0
    H = np.empty((N, N))
    g_blk = np.empty(N)
    beta = np.empty(N)
    window = max(1000, 2 * n_r)
    snap = lam.copy()
    has_hard = False
    for r in range(n_r):
        if not np.isfinite(rows.upper[r]):
            has_hard = True
    n_elig = 0
    for r in range(n_r):
        if eligible[r]:
            n_elig += 1
    n_act = state[0]
    unshrunk = state[1] != 0
    shrink_every = min(n_r, 1000)
    since_shrink = state[2]
    touched = np.full(n_r, -1, dtype=np.int64)
    window_start = it
    distinct = 0
    while True:
        if newton_every > 0 and it - window_start >= newton_every:
            # zig-zag test: few distinct rows updated over the window -> Newton on the free rows
            if distinct * 8 <= it - window_start:
                for _ in range(NEWTON_REPEATS):
                    if _subspace_step(lam, rows, eligible, F, settings.newton_max_free, gram, kernel) == 0:
                        break
            window_start = it
            distinct = 0
        if has_hard and it > n_iter0 and (it - n_iter0) % window == 0:
            if _unbounded_ray(lam, snap, rows, F, kdiag, gram, kernel):
                worst_row = np.argmax(lam - snap)
                status = DIVERGED
                break
            snap[:] = lam
        best_free, best_free_r, best_gap, best_g = _select_working_set(rows, lam, F, act, n_act, gmax, gmin,
                                                                       gmax_r)
        if best_gap >= best_free:
            gap = best_gap
            worst_row = gmax_r[best_g] if best_g >= 0 else -1
        else:
            gap = best_free
            worst_row = best_free_r
        action = _stopping_test(gap, tol, it, settings.max_iter, n_act, n_elig, unshrunk)
        if action == UNSHRINK:
            n_act = _activate_all(act, eligible)
            unshrunk = True
            continue
        if action != GO:
            status = action
            break
        it += 1
        since_shrink += 1
        if since_shrink >= shrink_every:
            since_shrink = 0
            n_act = _shrink(act, n_act, lam, rows, F, gmax, gmin)
        if best_gap >= best_free:
            i = gmax_r[best_g]
            j, ci = _second_row(rows, lam, F, kdiag, act, n_act, i, best_g, gram, kernel)
            if j < 0:
                break
            _pair_update(rows, lam, F, kdiag, i, j, ci, gram, kernel)
            distinct += _touch(touched, i, it, window_start)
            distinct += _touch(touched, j, it, window_start)
            if lam[i] > diverge_limit or lam[j] > diverge_limit:
                worst_row = i if lam[i] > diverge_limit else j
                status = DIVERGED
                break
        else:
            r = best_free_r
            k = rows.block[r]
            distinct += _touch(touched, r, it, window_start)
            if k < 0:
                if _single_update(rows, lam, F, kdiag, r, gram, kernel) > diverge_limit:
                    worst_row = r
                    status = DIVERGED
                    break
            else:
                worst = _block_update(rows, lam, F, k, diverge_limit, H, g_blk, beta, gram, kernel)
                if worst >= 0:
                    worst_row = worst
                    status = DIVERGED
                    break
    state[0] = n_act
    state[1] = 1 if unshrunk else 0
    state[2] = since_shrink
    return it, status, worst_row, gap


@njit(cache=True)
def _start(kernel, rows, lam, gram):
    """Gram diagonal and F = K a for the starting multipliers."""
    points, dirs, isv = kernel.points, kernel.dirs, kernel.isv
    n_b = points.shape[0]
    kdiag = np.empty(n_b)
    for b in range(n_b):
        kdiag[b] = basis_pair(kernel.kid, kernel.gamma, kernel.coef0, kernel.degree, points[b], dirs[b], isv[b],
                              points[b], dirs[b], isv[b])
    a = np.zeros(n_b)
    for r in range(rows.base.shape[0]):
        a[rows.base[r]] += rows.sign[r] * lam[r]
    F = np.zeros(n_b)
    for b in range(n_b):
        if a[b] != 0.0:
            _add_column(F, a[b], b, gram, kernel)
    return kdiag, F


def solve_smo(
    problem: DualProblem,
    kernel_id: int,
    gamma: float,
    coef0: float,
    degree: int,
    tol: float,
    max_iter: int,
    cache_size: float,
    warm_start: bool,
    diverge_limit: float,
) -> SMOResult:
    """Run the SMO iterates on ``problem``.

    Parameters
    ----------
    problem : DualProblem
    kernel_id, gamma, coef0, degree
        Kernel (ids of :mod:`graspds.svm.jit_kernels`).
    tol : float
        Stop when the largest KKT violation is <= tol.
    max_iter : int
        Total iteration limit (status ``MAX_ITER`` when reached).
    cache_size : float
        Gram-column cache in MB (at least two columns are always kept).
    warm_start : bool
        Solve the value rows first (plain SVM), then all rows.
    diverge_limit : float
        A multiplier above this stops the solver with status ``DIVERGED``
        (a hard-margin set whose constraints cannot all be met). Every
        max(1000, 2 n_r) iterations the growth of the hard rows is also tested as a
        certificate of an unbounded dual (:func:`_unbounded_ray`), which catches the
        linear growth a non-separable hard-margin problem shows.
    """
    n_b = problem.n_bases
    cap = int(max(2, min(n_b, cache_size * 2**20 // (8 * max(n_b, 1)))))
    gram = GramCache(cols=np.empty((cap, n_b)), slot_of=np.full(n_b, -1, dtype=np.int64),
                     base_of=np.full(cap, -1, dtype=np.int64), stamp=np.zeros(cap, dtype=np.int64),
                     meta=np.zeros(2, dtype=np.int64))
    kernel = Kernel(problem.points, problem.dirs, problem.is_value, int(kernel_id), float(gamma), float(coef0),
                    int(degree))
    rows = Rows(problem.base, problem.sign, problem.lin, problem.upper, problem.group, problem.gcoef,
                int(problem.group_rhs.size), problem.block, problem.block_row0, problem.block_base0)
    lam = initial_multipliers(problem)
    kdiag, F = _start(kernel, rows, lam, gram)
    value_rows = problem.value_row
    phases = [np.ones(problem.n_rows, dtype=bool)]
    if warm_start and value_rows.any() and not value_rows.all():
        phases.insert(0, value_rows.copy())
    kern = make_kernel("rbf" if kernel_id == RBF else "poly", gamma, degree, coef0)
    n_iter = 0
    status, worst, gap = CONVERGED, -1, 0.0
    chunk = max(POLISH_CHUNK, 20 * problem.n_rows)
    for eligible in phases:
        act = np.flatnonzero(eligible).astype(np.int64)
        act = np.concatenate([act, np.zeros(problem.n_rows - act.size, dtype=np.int64)])
        state = np.array([np.count_nonzero(eligible), 0, 0], dtype=np.int64)
        polishes = 0
        gap_before = np.inf
        while True:
            stop = min(int(max_iter), n_iter + chunk)
            settings = Settings(float(tol), stop, float(diverge_limit), NEWTON_EVERY, NEWTON_MAX_FREE)
            n_iter, status, worst, gap = _solve(kernel, gram, rows, settings, lam, F, kdiag, eligible, act, state,
                                                n_iter)
            if status != MAX_ITER or n_iter >= max_iter:
                break
            n_act = int(state[0])
            if polishes < POLISH_MAX and gap > 0.1 * gap_before and n_act <= POLISH_MAX_ROWS:
                polishes += 1
                _polish(problem, kern, lam, F, act[:n_act].copy())
            gap_before = gap
        if status != CONVERGED:
            break
    return SMOResult(lam=lam, F=F, n_iter=int(n_iter), status=int(status), worst_row=int(worst), gap=float(gap))


def _polish(problem: DualProblem, kernel, lam: np.ndarray, F: np.ndarray, rows: np.ndarray) -> bool:
    """Solve the dual over ``rows`` exactly (Clarabel), all other rows fixed; update lam and F.

    The sub-problem keeps every group sum; its linear term carries the fixed rows'
    contribution, c'_r = c_r - s_r (K a_fixed)_{b_r}. The result is kept only if it
    does not increase the dual. Returns True when lam changed.
    """
    bases, inv = np.unique(problem.base[rows], return_inverse=True)
    P, U, v = problem.points[bases], problem.dirs[bases], problem.is_value[bases]
    K = cross_gram(kernel, P, U, v, P, U, v)
    sign = problem.sign[rows]
    old = lam[rows].copy()
    a_old = np.bincount(inv, weights=sign * old, minlength=bases.size)
    own = K @ a_old
    lin = problem.lin[rows] - sign * (F[bases] - own)[inv]
    groups, gnew = np.unique(problem.group[rows], return_inverse=True)
    in_group = groups >= 0
    remap = np.where(in_group, np.cumsum(in_group) - 1, -1)[gnew]
    gcoef = problem.gcoef[rows]
    n_g = int(in_group.sum())
    rhs = np.zeros(n_g)
    np.add.at(rhs, remap[remap >= 0], (gcoef * old)[remap >= 0])
    n = rows.size
    sub = DualProblem(
        points=P, dirs=U, is_value=v, base=inv.astype(np.int64), sign=sign, lin=lin,
        upper=problem.upper[rows], group=remap.astype(np.int64), gcoef=gcoef, group_rhs=rhs,
        group_kind=problem.group_kind[groups[in_group]], row_set=np.zeros(n, dtype=np.int64),
        row_item=np.zeros(n, dtype=np.int64), row_comp=np.zeros(n, dtype=np.int64),
        block=np.full(n, -1, dtype=np.int64), block_row0=np.zeros(0, dtype=np.int64),
        block_base0=np.zeros(0, dtype=np.int64), fit_bias=problem.fit_bias, bias=problem.bias,
    )
    res = solve_qp(sub, K)
    if res.status not in ("Solved", "AlmostSolved"):
        return False
    new = res.lam
    a_new = np.bincount(inv, weights=sign * new, minlength=bases.size)
    f_old = 0.5 * a_old @ own - lin @ old
    f_new = 0.5 * a_new @ (K @ a_new) - lin @ new
    if not f_new < f_old:
        return False
    lam[rows] = new
    F += cross_gram(kernel, problem.points, problem.dirs, problem.is_value, P, U, v) @ (a_new - a_old)
    return True
