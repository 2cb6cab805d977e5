"""LMI synthesis of the MRAFC rule gains with cvxpy + Clarabel (eq. 42-43, Algorithm 1, MODEL.md 5.3).

(a) ``paper_lmi``: the paper's formulation (common X, M_1..M_4; the four vertex LMIs and the cross
    terms {1,2}, {3,4}). It is strictly infeasible: B has no entry in the position rows, so the
    position-row quadratic form of the four vertex LMIs sums to zero for every X, M
    (``paper_infeasibility_witness``). Reported with the solver's status and our numpy check.
(b) ``vehicle_parallel_lmi``: the paper's own VP coordinates (section III): A(psi) = T A(0) T^-1
    and T^-1 B = B with T = blockdiag(J(psi), I6), so one LTI synthesis at psi = 0 serves every
    yaw: X >= I, A X + X A^T - B M - M^T B^T + 2 alpha X <= 0 and [[k I, M], [M^T, X]] >= 0
    (||K|| <= sqrt(k)), minimising k or with k fixed. K_j* = K_vp T(psi_j)^-1, P = X^-1 (VP
    frame). The blended loop is then verified per adjacent-rule sector {1,2}, {2,3}, {3,4}, {4,1}
    (the only pairs whose memberships overlap) with an analysis LMI per sector, maximising its
    decay rate by bisection. Every number is re-verified with numpy (certificate.py).
Results are cached on disk keyed by a hash of the inputs (the cache only saves solver time: the
certificate is recomputed from the cached matrices on every load).
"""
from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from auv_control.certificate import CertificateReport, LyapunovBlock, check_certificate
from auv_control.design_models import DesignModels
from auv_control.gain_set import GainSet

SOLVER = "CLARABEL"
ADJACENT_SECTORS: tuple[tuple[int, int], ...] = ((0, 1), (1, 2), (2, 3), (3, 0))
PAPER_CROSS_PAIRS: tuple[tuple[int, int], ...] = ((0, 1), (2, 3))
_CACHE_VERSION = "vp-lmi-1"


@dataclass
class LmiResult:
    """Outcome of one formulation: solver status(es), timing, gains (if any) and numpy certificate."""

    formulation: str
    status: str
    solve_time: float
    gains: GainSet | None
    certificate: CertificateReport | None
    details: dict[str, object] = field(default_factory=dict)


def _sym(n: int):
    import cvxpy as cp

    return cp.Variable((n, n), symmetric=True)


def _le0(expr, margin: float):
    """Symmetric LMI expr <= -margin I (expr symmetrised explicitly for cvxpy)."""
    n = expr.shape[0]
    return 0.5 * (expr + expr.T) << -margin * np.eye(n)


def paper_infeasibility_witness(models: DesignModels) -> dict[str, float]:
    """Dual witness of the paper LMI's infeasibility: for v = e_x (x-position row) the vertex forms
    v^T (A_i X + X A_i^T - B M_i - M_i^T B^T) v = 2 A_i[0, :] X v sum over i to 2 (sum_i A_i[0, :]) X v
    with no M term (B[0, :] = 0), and sum_i A_i[0, :] = 0; a sum of four negative numbers cannot
    be 0, so no X, M_i exist. Returns the two norms that must be zero for the argument to hold."""
    return {"norm_sum_Ai_row_x": float(np.linalg.norm(models.A[:, 0, :].sum(axis=0))),
            "norm_B_row_x": float(np.linalg.norm(models.B[0, :])),
            "norm_sum_Ai_row_y": float(np.linalg.norm(models.A[:, 1, :].sum(axis=0))),
            "norm_B_row_y": float(np.linalg.norm(models.B[1, :]))}


def paper_lmi(models: DesignModels, margin: float = 1e-3) -> LmiResult:
    """Algorithm 1 / eq. 42-43 as the paper states it (strict inequalities as X >= I, LMI <= -margin I)."""
    import cvxpy as cp

    A, B = models.A, models.B
    n_rules = A.shape[0]
    X = _sym(12)
    Ms = [cp.Variable((6, 12)) for _ in range(n_rules)]
    cons = [X >> np.eye(12)]
    for i in range(n_rules):
        cons.append(_le0(A[i] @ X + X @ A[i].T - B @ Ms[i] - Ms[i].T @ B.T, margin))
    for i, j in PAPER_CROSS_PAIRS:
        Aij = A[i] + A[j]
        Mij = Ms[i] + Ms[j]
        cons.append(_le0(Aij @ X + X @ Aij.T - B @ Mij - Mij.T @ B.T, margin))
    prob = cp.Problem(cp.Minimize(0), cons)
    t0 = time.perf_counter()
    try:
        prob.solve(solver=SOLVER)
        status = str(prob.status)
    except cp.error.SolverError as exc:
        status = f"solver_error: {exc}"
    dt = time.perf_counter() - t0
    details: dict[str, object] = {"witness": paper_infeasibility_witness(models)}
    gains = cert = None
    if X.value is not None and all(M.value is not None for M in Ms):
        Xv = 0.5 * (X.value + X.value.T)
        P = np.linalg.inv(Xv)
        K = np.stack([M.value @ P for M in Ms])
        gains = GainSet(K=K, P=P, source="paper-lmi")
        cert = check_certificate("paper LMI (solver output)", A, B, K,
                                 [LyapunovBlock("common P", P, tuple(range(n_rules)))])
    return LmiResult("paper (eq. 42-43)", status, dt, gains, cert, details)


def paper_gains_certificate(models: DesignModels, gains: GainSet) -> CertificateReport:
    """The paper's own conditions (common P, vertices 1-4, cross 1-2 and 3-4) on a given gain set."""
    n = models.A.shape[0]
    blocks = [LyapunovBlock("common P", gains.P, tuple(range(n)))]
    cert = check_certificate(f"{gains.source} gains, paper conditions", models.A, models.B, gains.K, blocks)
    return cert


def _vp_synthesis(A0: np.ndarray, B: np.ndarray, alpha: float,
                  gain_bound: float | None) -> tuple[str, np.ndarray | None, np.ndarray | None, float]:
    import cvxpy as cp

    X = _sym(12)
    M = cp.Variable((6, 12))
    k = cp.Variable() if gain_bound is None else float(gain_bound) ** 2
    lyap = A0 @ X + X @ A0.T - B @ M - M.T @ B.T + 2.0 * alpha * X
    cons = [X >> np.eye(12), _le0(lyap, 0.0),
            cp.bmat([[k * np.eye(6), M], [M.T, X]]) >> 0]
    prob = cp.Problem(cp.Minimize(k if gain_bound is None else cp.trace(X)), cons)
    try:
        prob.solve(solver=SOLVER)
    except cp.error.SolverError as exc:
        return f"solver_error: {exc}", None, None, float("nan")
    if prob.status not in ("optimal", "optimal_inaccurate") or X.value is None or M.value is None:
        return str(prob.status), None, None, float("nan")
    Xv = 0.5 * (X.value + X.value.T)
    kv = float(k.value) if gain_bound is None else float(k)
    return str(prob.status), Xv, M.value, kv


def _sector_analysis(A: np.ndarray, B: np.ndarray, K: np.ndarray, pair: tuple[int, int], alpha_max: float,
                     iterations: int = 8) -> tuple[str, np.ndarray | None, float]:
    """Largest decay beta in [0, alpha_max] (bisection) with a P >= I certifying the pair's vertex
    and cross terms; returns (status of the last feasible solve, P, beta)."""
    import cvxpy as cp

    i, j = pair
    Gii, Gjj = A[i] - B @ K[i], A[j] - B @ K[j]
    Hij = 0.5 * ((A[i] - B @ K[j]) + (A[j] - B @ K[i]))
    P = _sym(12)
    beta = cp.Parameter(nonneg=True)
    cons = [P >> np.eye(12)]
    for H in (Gii, Gjj, Hij):
        cons.append(_le0(H.T @ P + P @ H + 2.0 * beta * P, 0.0))
    prob = cp.Problem(cp.Minimize(cp.trace(P)), cons)
    lo, hi = 0.0, alpha_max
    best: tuple[str, np.ndarray | None, float] = ("infeasible", None, float("nan"))
    for trial in [0.0] + [None] * iterations:
        b = trial if trial is not None else 0.5 * (lo + hi)
        beta.value = b
        try:
            prob.solve(solver=SOLVER)
            ok = prob.status == "optimal" and P.value is not None
        except cp.error.SolverError:
            ok = False
        if ok:
            best = (str(prob.status), 0.5 * (P.value + P.value.T), b)
            lo = b
        elif trial is not None:
            break  # not even beta = 0: the sector has no quadratic certificate
        else:
            hi = b
    return best


def _cache_dir(cache_dir: str | None) -> Path:
    if cache_dir:
        return Path(cache_dir)
    env = os.environ.get("AUV_MRAFC_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "auv_mrafc"


def _cache_key(models: DesignModels, alpha: float, gain_bound: float | None) -> str:
    h = hashlib.sha256()
    h.update(_CACHE_VERSION.encode())
    for a in (models.A, models.B):
        h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
    h.update(json.dumps([list(models.psi), alpha, gain_bound]).encode())
    return h.hexdigest()[:24]


def _vp_gains(models: DesignModels, K_vp: np.ndarray, P_vp: np.ndarray) -> GainSet:
    K = np.stack([K_vp @ np.linalg.inv(models.vehicle_parallel_transform(p)) for p in models.psi])
    return GainSet(K=K, P=P_vp, source="lmi", P_frame="vehicle_parallel", rule_yaws=models.psi)


def vp_certificate(models: DesignModels, gains: GainSet, alpha: float, gain_bound: float | None,
                   sector_P: dict[tuple[int, int], np.ndarray], sector_margin: float = 0.0) -> CertificateReport:
    """Numpy certificate of the VP design: each frozen-yaw rule loop with P_j = T_j^-T P T_j^-1 and
    decay > alpha * (1 - 1e-6), and each adjacent sector's blended loop with its analysis P."""
    blocks = []
    for j, psi in enumerate(models.psi):
        Ti = np.linalg.inv(models.vehicle_parallel_transform(psi))
        blocks.append(LyapunovBlock(f"rule {j + 1} (VP P)", Ti.T @ gains.P @ Ti, (j,), alpha * (1 - 1e-6)))
    for pair, P in sector_P.items():
        blocks.append(LyapunovBlock(f"sector {pair[0] + 1}-{pair[1] + 1}", P, pair, sector_margin))
    bound = None if gain_bound is None else gain_bound
    return check_certificate("vehicle-parallel LMI", models.A, models.B, gains.K, blocks, gain_bound=bound)


def vehicle_parallel_lmi(models: DesignModels, decay_rate: float = 0.5, gain_bound: float | None = None,
                         cache_dir: str | None = None, use_cache: bool = True) -> LmiResult:
    """Well-posed synthesis (b): VP-frame LMI with decay rate and gain bound, then sector analysis."""
    key = _cache_key(models, decay_rate, gain_bound)
    path = _cache_dir(cache_dir) / f"lmi_{key}.npz"
    t0 = time.perf_counter()
    details: dict[str, object] = {"cache_file": str(path)}
    if use_cache and path.exists():
        with np.load(path, allow_pickle=False) as z:
            X, M, k = z["X"], z["M"], float(z["k"])
            status = str(z["status"])
            sector_P = {pair: z[f"P_sector_{pair[0]}{pair[1]}"] for pair in ADJACENT_SECTORS
                        if f"P_sector_{pair[0]}{pair[1]}" in z.files}
            sector_beta = {pair: float(z[f"beta_{pair[0]}{pair[1]}"]) for pair in sector_P}
        details["cache"] = "hit"
    else:
        A0 = models.state_matrix(0.0)
        # a small design margin so the verified decay is strictly above the requested one
        status, X, M, k = _vp_synthesis(A0, models.B, decay_rate * 1.001 + 1e-4, gain_bound)
        details["cache"] = "miss"
        if X is None:
            return LmiResult("vehicle-parallel", status, time.perf_counter() - t0, None, None, details)
        gains0 = _vp_gains(models, M @ np.linalg.inv(X), np.linalg.inv(X))
        # The four adjacent sectors are VP rotations of each other (A(psi + d) = S A(psi) S^-1,
        # K_vp T(psi + d)^-1 = K_vp T(psi)^-1 S^-1 with S = T(d)): solve sector 1-2, rotate its P.
        # numpy re-verifies every sector below.
        sector_P, sector_beta = {}, {}
        st, P12, beta = _sector_analysis(models.A, models.B, gains0.K, ADJACENT_SECTORS[0], decay_rate)
        details["sector_status_12"] = st
        if P12 is not None:
            for pair in ADJACENT_SECTORS:
                Si = np.linalg.inv(models.vehicle_parallel_transform(models.psi[pair[0]] - models.psi[0]))
                sector_P[pair], sector_beta[pair] = Si.T @ P12 @ Si, beta
        if use_cache:
            path.parent.mkdir(parents=True, exist_ok=True)
            arrays = {"X": X, "M": M, "k": np.array(k), "status": np.array(status)}
            for pair, P in sector_P.items():
                arrays[f"P_sector_{pair[0]}{pair[1]}"] = P
                arrays[f"beta_{pair[0]}{pair[1]}"] = np.array(sector_beta[pair])
            tmp = path.with_suffix(".tmp.npz")
            np.savez(tmp, **arrays)
            os.replace(tmp, path)
    P_vp = np.linalg.inv(X)
    gains = _vp_gains(models, M @ P_vp, P_vp)
    details["gain_bound_sq"] = k
    details["sector_decay_bisection"] = {f"{a + 1}-{b + 1}": v for (a, b), v in sector_beta.items()}
    details["sectors_without_certificate"] = [f"{a + 1}-{b + 1}" for (a, b) in ADJACENT_SECTORS
                                              if (a, b) not in sector_P]
    bound = float(np.sqrt(k)) if gain_bound is None else gain_bound
    cert = vp_certificate(models, gains, decay_rate, bound, sector_P)
    if details["sectors_without_certificate"]:
        cert = _with_failure(cert, "no quadratic certificate for sectors "
                             + ", ".join(details["sectors_without_certificate"]))
    return LmiResult("vehicle-parallel", status, time.perf_counter() - t0, gains, cert, details)


def _with_failure(cert: CertificateReport, failure: str) -> CertificateReport:
    from dataclasses import replace

    return replace(cert, failures=cert.failures + (failure,))
