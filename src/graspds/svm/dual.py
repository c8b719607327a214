"""The dual quadratic program of the gradient-constrained SVM, in one uniform layout.

Thesis Eqs. (3.14)-(3.17) and (4.6)-(4.7) write the dual with the Hessian

    Q = [[K, G, ...], [G^T, H, ...], ...]

whose blocks are inner products of feature-space vectors: phi(z_i) for a value
constraint, J(x_i) d_i for a gradient-inequality constraint and J(x_i) e_j
(j = 1..N) for a gradient-equality constraint (Proposition 1: Q = V V^T). Here
each such feature vector is a **basis**: a point p_b with a direction u_b
(``is_value`` marks phi(p_b), else J(p_b) u_b). The Gram matrix of the bases,
``gram(problem, kernel)``, holds every distinct block of Q exactly once::

    K_bb' = k(p, p')                  value-value     (Eq. 3.16 K)
            u'^T dk(p, p')/dp'        value-gradient  (Eq. 3.16 G, A.2)
            u^T d2k/dp dp' u'         gradient-gradient (Eq. 3.16 H, A.3)

Every scalar dual variable ("row") r sits on one basis b_r with a sign s_r; the
two-sided constraints (value/gradient equality with an epsilon tube) use two
non-negative rows on the same basis with opposite signs, as libsvm does for SVR,
so the alpha/alpha* and beta/beta* halves of Eqs. (4.6)/(4.19) never duplicate a
dense block. With ``lambda`` the rows, the weight vector is
``w = sum_r s_r lambda_r v_{b_r}`` and the dual (minimised) is

    f(lambda) = 1/2 a^T K a - c^T lambda,   a_b = sum_{r on b} s_r lambda_r,
    0 <= lambda_r <= U_r (U_r = C, or inf for a hard constraint),
    sum_{r in g} y_r lambda_r = rhs_g for each equality group g.

Group 0 (``fit_bias=True``) is the bias equality, Eq. (3.9) / the last line of
Eq. (4.6): sum over value rows of s_r lambda_r = 0. The nu-parameterisation
(Eq. 4.19) adds one sum group per set (per axis for a gradient-equality set); see
:func:`build_dual`.

Memory: the Gram is dense, n_b^2 float64 with n_b = (#value points) +
(#gradient-inequality points) + N (#gradient-equality points): 4,000 bases take
128 MB. The SMO solver never forms it (it computes columns into a bounded cache);
the QP backend does.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .constraints import (
    ConstraintSet,
    GradientEquality,
    GradientInequality,
    ValueEquality,
    ValueInequality,
)
from .kernels import Kernel

BIAS_GROUP = 0
"""Kind code of the bias-equality group (sum of s_r lambda_r over value rows = 0)."""
NU_GROUP = 1
"""Kind code of a nu group (sum of lambda_r over the group = C nu)."""


@dataclass(frozen=True)
class DualProblem:
    """The dual in the basis/row layout described in the module docstring.

    Attributes
    ----------
    points, dirs : arrays (n_b, d)
        Basis points and directions (zero rows for value bases).
    is_value : bool array (n_b,)
        phi(p) basis (True) or J(p) u basis (False).
    base, sign, lin, upper : arrays (n_r,)
        Basis index, sign s_r, linear coefficient c_r, upper bound U_r (inf = hard).
    group, gcoef : arrays (n_r,)
        Equality group of each row (-1: none) and its coefficient y_r in it.
    group_rhs, group_kind : arrays (n_g,)
        Right-hand side and kind (BIAS_GROUP / NU_GROUP) of each group.
    row_set, row_item, row_comp : int arrays (n_r,)
        Constraint set, point index within the set, and axis (gradient equality).
    block, block_row0, block_base0 : int arrays
        Gradient-equality blocks updated jointly by SMO (Eq. 4.18): ``block[r]``
        (-1: none); block k owns rows block_row0[k] + [0, 2N) (N '+' rows, then N
        '-' rows) and bases block_base0[k] + [0, N).
    fit_bias : bool
    bias : float
        Fixed bias used when ``fit_bias`` is False (already folded into ``lin``).
    """

    points: np.ndarray
    dirs: np.ndarray
    is_value: np.ndarray
    base: np.ndarray
    sign: np.ndarray
    lin: np.ndarray
    upper: np.ndarray
    group: np.ndarray
    gcoef: np.ndarray
    group_rhs: np.ndarray
    group_kind: np.ndarray
    row_set: np.ndarray
    row_item: np.ndarray
    row_comp: np.ndarray
    block: np.ndarray
    block_row0: np.ndarray
    block_base0: np.ndarray
    fit_bias: bool
    bias: float

    @property
    def n_rows(self) -> int:
        return int(self.base.size)

    @property
    def n_bases(self) -> int:
        return int(self.is_value.size)

    @property
    def dim(self) -> int:
        return int(self.points.shape[1])

    @property
    def value_row(self) -> np.ndarray:
        """Rows that constrain the function value (they see the bias)."""
        return self.is_value[self.base]


class _Builder:
    def __init__(self, dim: int) -> None:
        self.dim = dim
        self.points: list[np.ndarray] = []
        self.dirs: list[np.ndarray] = []
        self.is_value: list[np.ndarray] = []
        self.rows: dict[str, list[np.ndarray]] = {
            k: [] for k in ("base", "sign", "lin", "upper", "group", "gcoef", "set", "item", "comp", "block")
        }
        self.n_b = 0
        self.n_r = 0
        self.group_rhs: list[float] = []
        self.group_kind: list[int] = []
        self.block_row0: list[int] = []
        self.block_base0: list[int] = []

    def bases(self, P: np.ndarray, U: np.ndarray | None) -> np.ndarray:
        n = P.shape[0]
        self.points.append(P)
        self.dirs.append(np.zeros_like(P) if U is None else U)
        self.is_value.append(np.full(n, U is None))
        idx = np.arange(self.n_b, self.n_b + n)
        self.n_b += n
        return idx

    def new_group(self, rhs: float, kind: int) -> int:
        self.group_rhs.append(rhs)
        self.group_kind.append(kind)
        return len(self.group_rhs) - 1

    def add(self, base, sign, lin, upper, group, gcoef, set_index, item, comp=0, block=-1) -> None:
        n = np.asarray(base).size
        vals = {
            "base": base, "sign": sign, "lin": lin, "upper": upper, "group": group,
            "gcoef": gcoef, "set": set_index, "item": item, "comp": comp, "block": block,
        }
        for key, v in vals.items():
            self.rows[key].append(np.broadcast_to(np.asarray(v), (n,)).copy())
        self.n_r += n


def _nu_value(nu, k: int, kind: str, dim: int, allow_vector: bool) -> np.ndarray | None:
    if nu is None:
        return None
    arr = np.array(nu, dtype=float)
    if arr.ndim == 0:
        arr = np.full(dim if allow_vector else 1, float(arr))
    elif not (allow_vector and arr.shape == (dim,)):
        raise ParameterError(
            f"nu for constraint set {k} ({kind}) must be a scalar"
            + (f" or an array of shape ({dim},)" if allow_vector else "")
            + f", got shape {arr.shape}"
        )
    if np.any(~np.isfinite(arr)) or np.any(arr <= 0.0) or np.any(arr > 1.0):
        raise ParameterError(f"nu for constraint set {k} ({kind}) must lie in (0, 1], got {nu!r}")
    return arr


def _check_nu_feasible(rhs: float, capacity: float, k: int, kind: str, what: str) -> None:
    if rhs > capacity * (1.0 + 1e-12):
        raise ParameterError(
            f"constraint set {k} ({kind}): nu is infeasible ({what}: C*nu = {rhs:g} exceeds the "
            f"{capacity:g} the multipliers can carry); lower nu"
        )


def build_dual(
    sets: Sequence[ConstraintSet],
    nus: Sequence[object],
    fit_bias: bool,
    bias: float,
) -> DualProblem:
    """Lay out the dual of Eqs. (3.17)/(4.6) (and Eq. 4.19 for nu sets) for ``sets``.

    Parameters
    ----------
    sets : sequence of constraint sets (already validated, same dimension)
    nus : sequence, one per set
        ``None`` (C/epsilon form) or nu in (0, 1] (an (N,) array allowed for a
        gradient-equality set). A nu set uses bounds C/m and a sum group
        ``sum(lambda) = C nu`` instead of epsilon, as libsvm's nu-SVC/nu-SVR do;
        the thesis writes the sum constraint of Eq. (4.19) as an inequality, which
        is tight at the optimum whenever the learned margin/tube is positive, and
        Proposition 2's bounds (#SV >= nu * #rows) follow from the equality.
        With ``fit_bias`` a nu value set splits into its '+' and '-' rows, each
        summing to C nu / 2 (the two equalities of nu-SVC/nu-SVR combined).
    fit_bias : bool
        Learn b (bias equality group) or keep ``bias`` fixed.
    bias : float
        The fixed bias (ignored with ``fit_bias``).
    """
    dim = sets[0].dim
    B = _Builder(dim)
    nu_value_sets = [k for k, (s, nu) in enumerate(zip(sets, nus))
                     if nu is not None and isinstance(s, (ValueInequality, ValueEquality))]
    n_value_sets = sum(isinstance(s, (ValueInequality, ValueEquality)) for s in sets)
    if fit_bias and nu_value_sets and n_value_sets > 1:
        raise ParameterError(
            f"with fit_bias=True a nu-parameterised value set must be the only value set "
            f"(set {nu_value_sets[0]} uses nu, and there are {n_value_sets} value sets); "
            "merge the value sets or give them nu=None"
        )
    b0 = 0.0 if fit_bias else float(bias)
    bias_group = -1
    if fit_bias and n_value_sets and not nu_value_sets:
        bias_group = B.new_group(0.0, BIAS_GROUP)

    for k, (s, nu_raw) in enumerate(zip(sets, nus)):
        kind = type(s).__name__
        nu = _nu_value(nu_raw, k, kind, dim, allow_vector=isinstance(s, GradientEquality))
        if nu is not None and s.C is None:
            raise ParameterError(f"constraint set {k} ({kind}): nu needs a finite C (C=None given)")
        m = len(s)
        if isinstance(s, (ValueInequality, ValueEquality)):
            idx = B.bases(s.Z, None)
            items = np.arange(m)
            if isinstance(s, ValueInequality):
                signs = [s.y]
                lins = [(1.0 if nu is None else 0.0) - s.y * b0]
                idxs, its = [idx], [items]
            else:
                e = s.epsilon if nu is None else 0.0
                signs = [np.ones(m), -np.ones(m)]
                lins = [s.y - e - b0, -s.y - e + b0]
                idxs, its = [idx, idx], [items, items]
            sign = np.concatenate(signs)
            lin = np.concatenate(lins)
            base = np.concatenate(idxs)
            item = np.concatenate(its)
            if nu is None:
                upper = np.inf if s.C is None else s.C
                group = bias_group
                gcoef = sign if bias_group >= 0 else 1.0
                B.add(base, sign, lin, upper, group, gcoef, k, item)
            else:
                ub = s.C / m
                total = s.C * float(nu[0])
                if fit_bias:
                    for sg in (1.0, -1.0):
                        sel = sign == sg
                        half = 0.5 * total
                        _check_nu_feasible(half, ub * sel.sum(), k, kind, f"rows with sign {sg:+g}")
                        g = B.new_group(half, NU_GROUP)
                        B.add(base[sel], sign[sel], lin[sel], ub, g, 1.0, k, item[sel])
                else:
                    _check_nu_feasible(total, ub * sign.size, k, kind, "all rows")
                    g = B.new_group(total, NU_GROUP)
                    B.add(base, sign, lin, ub, g, 1.0, k, item)
        elif isinstance(s, GradientInequality):
            kept = s.kept
            idx = B.bases(s.X[kept], s.directions[kept])
            if nu is None:
                upper = np.inf if s.C is None else s.C
                B.add(idx, 1.0, float(s.margin), upper, -1, 1.0, k, kept)
            else:
                ub = s.C / kept.size
                total = s.C * float(nu[0])
                _check_nu_feasible(total, ub * kept.size, k, kind, "all rows")
                g = B.new_group(total, NU_GROUP)
                B.add(idx, 1.0, float(s.margin), ub, g, 1.0, k, kept)
        elif isinstance(s, GradientEquality):
            eye = np.eye(dim)
            for i in range(m):
                idx = B.bases(np.repeat(s.X[i : i + 1], dim, axis=0), eye)
                if nu is None:
                    upper = np.inf if s.C is None else s.C
                    blk = len(B.block_row0)
                    B.block_row0.append(B.n_r)
                    B.block_base0.append(int(idx[0]))
                    comps = np.arange(dim)
                    B.add(idx, 1.0, s.D[i] - s.epsilon, upper, -1, 1.0, k, i, comps, blk)
                    B.add(idx, -1.0, -s.D[i] - s.epsilon, upper, -1, 1.0, k, i, comps, blk)
            if nu is not None:
                ub = s.C / m
                for j in range(dim):
                    total = s.C * float(nu[j])
                    _check_nu_feasible(total, 2 * ub * m, k, kind, f"axis {j}")
                    g = B.new_group(total, NU_GROUP)
                    idx = np.arange(B.n_b - m * dim + j, B.n_b, dim)
                    items = np.arange(m)
                    B.add(idx, 1.0, s.D[:, j], ub, g, 1.0, k, items, j)
                    B.add(idx, -1.0, -s.D[:, j], ub, g, 1.0, k, items, j)
        else:
            raise ParameterError(f"constraint set {k} has unsupported type {kind}")

    cat = {key: np.concatenate(v) for key, v in B.rows.items()}
    return DualProblem(
        points=np.ascontiguousarray(np.concatenate(B.points)),
        dirs=np.ascontiguousarray(np.concatenate(B.dirs)),
        is_value=np.concatenate(B.is_value),
        base=cat["base"].astype(np.int64),
        sign=cat["sign"].astype(float),
        lin=cat["lin"].astype(float),
        upper=cat["upper"].astype(float),
        group=cat["group"].astype(np.int64),
        gcoef=cat["gcoef"].astype(float),
        group_rhs=np.array(B.group_rhs, dtype=float),
        group_kind=np.array(B.group_kind, dtype=np.int64),
        row_set=cat["set"].astype(np.int64),
        row_item=cat["item"].astype(np.int64),
        row_comp=cat["comp"].astype(np.int64),
        block=cat["block"].astype(np.int64),
        block_row0=np.array(B.block_row0, dtype=np.int64),
        block_base0=np.array(B.block_base0, dtype=np.int64),
        fit_bias=bool(fit_bias),
        bias=float(bias),
    )


def cross_gram(kernel: Kernel, Pa, Ua, va, Pb, Ub, vb) -> np.ndarray:
    """Inner products of bases a (n_a) with bases b (n_b), shape (n_a, n_b) (Eqs. 3.16, 4.4)."""
    K = np.empty((Pa.shape[0], Pb.shape[0]))
    ia_v, ia_d = np.flatnonzero(va), np.flatnonzero(~va)
    ib_v, ib_d = np.flatnonzero(vb), np.flatnonzero(~vb)
    if ia_v.size and ib_v.size:
        K[np.ix_(ia_v, ib_v)] = kernel(Pa[ia_v], Pb[ib_v])
    if ia_d.size and ib_d.size:
        K[np.ix_(ia_d, ib_d)] = kernel.cross_dir(Pa[ia_d], Ua[ia_d], Pb[ib_d], Ub[ib_d])
    if ia_v.size and ib_d.size:
        K[np.ix_(ia_v, ib_d)] = kernel.grad_z_dir(Pa[ia_v], Pb[ib_d], Ub[ib_d])
    if ia_d.size and ib_v.size:
        K[np.ix_(ia_d, ib_v)] = kernel.grad_z_dir(Pb[ib_v], Pa[ia_d], Ua[ia_d]).T
    return K


def gram(problem: DualProblem, kernel: Kernel) -> np.ndarray:
    """Dense Gram matrix of the bases, (n_b, n_b) (blocks of Eq. 3.16 / 4.7, each once)."""
    P, U, v = problem.points, problem.dirs, problem.is_value
    return cross_gram(kernel, P, U, v, P, U, v)


def basis_coefficients(problem: DualProblem, lam: np.ndarray) -> np.ndarray:
    """a_b = sum over rows on basis b of s_r lambda_r (so that w = sum_b a_b v_b), (n_b,)."""
    return np.bincount(problem.base, weights=problem.sign * lam, minlength=problem.n_bases)


def row_gradient(problem: DualProblem, lam: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Dual gradient per row, G_r = s_r F_{b_r} - c_r with F = K a, (n_r,)."""
    return problem.sign * F[problem.base] - problem.lin


def objective(problem: DualProblem, lam: np.ndarray, F: np.ndarray) -> float:
    """Dual objective f = 1/2 a^T K a - c^T lambda (minimised), from F = K a."""
    a = basis_coefficients(problem, lam)
    return float(0.5 * a @ F - problem.lin @ lam)


def initial_multipliers(problem: DualProblem) -> np.ndarray:
    """A feasible start: zeros, with each nu group filled in row order up to its sum."""
    lam = np.zeros(problem.n_rows)
    for g in np.flatnonzero(problem.group_kind == NU_GROUP):
        rows = np.flatnonzero(problem.group == g)
        remaining = problem.group_rhs[g]
        for r in rows:
            take = min(problem.upper[r], remaining)
            lam[r] = take
            remaining -= take
            if remaining <= 0.0:
                break
    return lam


def kkt_violations(problem: DualProblem, lam: np.ndarray, G: np.ndarray) -> tuple[float, int]:
    """Largest KKT violation and the row where it occurs (-1 when there is none).

    Free rows: the projected gradient (G > 0 at lambda > 0, G < 0 at lambda < U).
    Group rows: the maximal violating pair gap m_g - M_g of Keerthi et al. / libsvm
    over the group, with I_up / I_low defined by the coefficients y_r.
    """
    worst, where = 0.0, -1
    up_room = lam < problem.upper
    down_room = lam > 0.0
    free = problem.group < 0
    v = np.where(free & down_room & (G > 0), G, 0.0)
    v = np.maximum(v, np.where(free & up_room & (G < 0), -G, 0.0))
    if v.size and v.max() > worst:
        worst, where = float(v.max()), int(np.argmax(v))
    y = problem.gcoef
    score = -y * G
    for g in range(problem.group_rhs.size):
        in_g = problem.group == g
        i_up = in_g & (((y > 0) & up_room) | ((y < 0) & down_room))
        i_low = in_g & (((y > 0) & down_room) | ((y < 0) & up_room))
        if not i_up.any() or not i_low.any():
            continue
        gap = score[i_up].max() - score[i_low].min()
        if gap > worst:
            worst = float(gap)
            where = int(np.flatnonzero(i_up)[np.argmax(score[i_up])])
    return worst, where


def _group_offset(problem: DualProblem, lam: np.ndarray, G: np.ndarray, g: int) -> float:
    """libsvm's rho for group g: mean of y_r G_r over free rows, else the bracket midpoint."""
    rows = problem.group == g
    y, Gg, lg, ug = problem.gcoef[rows], G[rows], lam[rows], problem.upper[rows]
    yG = y * Gg
    at_upper = lg >= ug
    at_lower = lg <= 0.0
    free = ~(at_upper | at_lower)
    if free.any():
        return float(yG[free].mean())
    ub_sel = (at_upper & (y < 0)) | (at_lower & (y > 0))
    lb_sel = (at_upper & (y > 0)) | (at_lower & (y < 0))
    ub = yG[ub_sel].min() if ub_sel.any() else np.inf
    lb = yG[lb_sel].max() if lb_sel.any() else -np.inf
    if np.isfinite(ub) and np.isfinite(lb):
        return float(0.5 * (ub + lb))
    return float(ub if np.isfinite(ub) else (lb if np.isfinite(lb) else 0.0))


def intercept(problem: DualProblem, lam: np.ndarray, G: np.ndarray) -> float:
    """The bias b: the multiplier of the bias equality (libsvm's -rho), or the fixed bias.

    With a nu value set the '+' and '-' groups give offsets r_+ and r_-, and
    b = -(r_+ - r_-) / 2 (libsvm's nu-SVR/nu-SVC rule).
    """
    if not problem.fit_bias:
        return problem.bias
    bias_groups = np.flatnonzero(problem.group_kind == BIAS_GROUP)
    if bias_groups.size:
        return -_group_offset(problem, lam, G, int(bias_groups[0]))
    value_rows = problem.value_row
    nu_value_groups = [g for g in np.flatnonzero(problem.group_kind == NU_GROUP)
                       if value_rows[problem.group == g].all()]
    if len(nu_value_groups) == 2:
        signs = [problem.sign[problem.group == g][0] for g in nu_value_groups]
        r = {s: _group_offset(problem, lam, G, int(g)) for s, g in zip(signs, nu_value_groups)}
        return -(r[1.0] - r[-1.0]) / 2.0
    return problem.bias
