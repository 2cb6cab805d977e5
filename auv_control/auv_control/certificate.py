"""Numpy verification of T-S stability certificates; never trust a solver's status (MODEL.md 5.3).

For each Lyapunov block (a matrix P and the rules it must cover) we check P > 0 and, for the vertex
loops G_ii = A_i - B K_i and the symmetric cross terms H_ij = (G_ij + G_ji)/2 of every pair in the
block, the decay rate alpha(H) = -lambda_max(P^-1/2 (H^T P + P H) P^-1/2) / 2, i.e. the largest
alpha with H^T P + P H + 2 alpha P <= 0 (eq. 41-43 with a decay margin; > 0 means strict). Also
reported: the closed-loop eigenvalues of every A_i - B K_j and the gain norms.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Sequence

import numpy as np


class CertificateError(RuntimeError):
    """A gain set failed its numpy certificate check and must not be used."""


@dataclass(frozen=True)
class LyapunovBlock:
    """One Lyapunov matrix and the rules (0-based) whose vertex and cross terms it must certify."""

    label: str
    P: np.ndarray
    rules: tuple[int, ...]
    required_decay: float = 0.0  # each condition must have decay rate > this (0: strict inequality)


@dataclass(frozen=True)
class ConditionResult:
    label: str  # "block: vertex 1" or "block: cross 1-2" (1-based rules)
    max_eig: float  # lambda_max(H^T P + P H), raw
    decay_rate: float  # largest alpha with H^T P + P H + 2 alpha P <= 0 (nan if P is not > 0)


@dataclass(frozen=True)
class CertificateReport:
    """Everything the check measured, plus pass/fail against the required decay and gain bound."""

    name: str
    gain_bound: float | None
    p_eig_range: tuple[tuple[float, float], ...]  # (min, max) eigenvalue of each block's P
    conditions: tuple[ConditionResult, ...]
    closed_loop_max_real: np.ndarray  # [i, j] = max Re eig(A_i - B K_j)
    gain_norms: tuple[float, ...]  # spectral norm of each K_j
    failures: tuple[str, ...]

    @property
    def passed(self) -> bool:
        return not self.failures

    @property
    def decay_rate(self) -> float:
        """Worst verified decay rate over all conditions (the certificate's alpha)."""
        return min(c.decay_rate for c in self.conditions)

    def require_passed(self) -> None:
        if self.failures:
            raise CertificateError(f"certificate '{self.name}' failed: " + "; ".join(self.failures))

    def summary(self) -> str:
        lines = [f"certificate {self.name}: {'PASSED' if self.passed else 'FAILED'}; worst decay rate "
                 f"{self.decay_rate:.6g}; gain norms "
                 + ", ".join(f"{g:.4g}" for g in self.gain_norms)]
        for rng, label in zip(self.p_eig_range, _block_labels(self.conditions)):
            lines.append(f"  block {label}: eig(P) in [{rng[0]:.4g}, {rng[1]:.4g}]")
        for c in self.conditions:
            lines.append(f"  {c.label}: max eig(H^T P + P H) = {c.max_eig:.4g}, decay rate {c.decay_rate:.4g}")
        diag = np.diagonal(self.closed_loop_max_real)
        lines.append("  max Re eig(A_i - B K_i): " + ", ".join(f"{v:.4g}" for v in diag))
        lines.append(f"  max Re eig(A_i - B K_j) over all i, j: {self.closed_loop_max_real.max():.4g}")
        lines += [f"  FAIL: {f}" for f in self.failures]
        return "\n".join(lines)


def _block_labels(conditions: Sequence[ConditionResult]) -> list[str]:
    seen: list[str] = []
    for c in conditions:
        b = c.label.split(":")[0]
        if b not in seen:
            seen.append(b)
    return seen


def decay_rate(H: np.ndarray, P: np.ndarray) -> tuple[float, float]:
    """(lambda_max(H^T P + P H), largest alpha with H^T P + P H + 2 alpha P <= 0) for P > 0."""
    Lyap = H.T @ P + P @ H
    Lyap = 0.5 * (Lyap + Lyap.T)
    max_eig = float(np.linalg.eigvalsh(Lyap)[-1])
    try:
        C = np.linalg.cholesky(0.5 * (P + P.T))
    except np.linalg.LinAlgError:
        return max_eig, float("nan")
    Ci = np.linalg.inv(C)
    scaled = Ci @ Lyap @ Ci.T
    return max_eig, float(-np.linalg.eigvalsh(0.5 * (scaled + scaled.T))[-1] / 2.0)


def check_certificate(name: str, A: np.ndarray, B: np.ndarray, K: np.ndarray,
                      blocks: Sequence[LyapunovBlock], gain_bound: float | None = None, p_rel_tol: float = 1e-12) -> CertificateReport:
    """Verify ``blocks`` for vertex models ``A`` (l,12,12), ``B`` and rule gains ``K`` (l,6,12).

    Passing needs: every block's P symmetric positive definite (min eig > p_rel_tol * max eig), every
    vertex and cross condition with decay rate > the block's required_decay (strict), each
    vertex loop A_i - B K_i Hurwitz, and each ||K_j||_2 <= gain_bound (when given, 1e-6 relative slack).
    """
    l = A.shape[0]
    failures: list[str] = []
    G = np.array([[A[i] - B @ K[j] for j in range(l)] for i in range(l)])
    cl = np.array([[np.linalg.eigvals(G[i, j]).real.max() for j in range(l)] for i in range(l)])
    for i in range(l):
        if cl[i, i] >= 0.0:
            failures.append(f"vertex loop A_{i + 1} - B K_{i + 1} not Hurwitz (max Re eig {cl[i, i]:.4g})")
    p_ranges = []
    conditions: list[ConditionResult] = []
    for blk in blocks:
        P = np.asarray(blk.P, dtype=float)
        asym = float(np.abs(P - P.T).max())
        w = np.linalg.eigvalsh(0.5 * (P + P.T))
        p_ranges.append((float(w[0]), float(w[-1])))
        if asym > 1e-9 * max(abs(w[-1]), 1e-300):
            failures.append(f"{blk.label}: P not symmetric (max asymmetry {asym:.3g})")
        if not w[0] > p_rel_tol * abs(w[-1]):
            failures.append(f"{blk.label}: P not positive definite (eigenvalues {w[0]:.4g} .. {w[-1]:.4g})")
        terms = [(f"vertex {i + 1}", G[i, i]) for i in blk.rules]
        terms += [(f"cross {i + 1}-{j + 1}", 0.5 * (G[i, j] + G[j, i]))
                  for i, j in itertools.combinations(blk.rules, 2)]
        for label, H in terms:
            max_eig, alpha = decay_rate(H, P)
            conditions.append(ConditionResult(f"{blk.label}: {label}", max_eig, alpha))
            if not alpha > blk.required_decay:
                failures.append(f"{blk.label}: {label} decay rate {alpha:.4g} not > {blk.required_decay:g}")
    norms = tuple(float(np.linalg.norm(K[j], 2)) for j in range(l))
    if gain_bound is not None:
        for j, g in enumerate(norms):
            if g > gain_bound * (1.0 + 1e-6):
                failures.append(f"||K_{j + 1}|| = {g:.6g} exceeds the bound {gain_bound:.6g}")
    return CertificateReport(name=name, gain_bound=gain_bound,
                             p_eig_range=tuple(p_ranges), conditions=tuple(conditions),
                             closed_loop_max_real=cl, gain_norms=norms, failures=tuple(failures))
