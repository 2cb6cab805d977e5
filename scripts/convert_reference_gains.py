#!/usr/bin/env python3
"""Convert the authors' saved LMI solution (.mat: Plmi2, Kjastt) into auv_control/config/paper_gains.yaml.

Run once; the product reads only the YAML (full float precision: repr floats round-trip exactly).
Usage: python scripts/convert_reference_gains.py [path/to/authors_lmi_solution.mat]
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import scipy.io

DEFAULT_MAT = Path("/work/shared/reference/authors_lmi_solution.mat")
OUT = Path(__file__).resolve().parent.parent / "auv_control" / "config" / "paper_gains.yaml"


def _row(values: np.ndarray) -> str:
    return "[" + ", ".join(repr(float(v)) for v in values) + "]"


def convert(mat_path: Path, out_path: Path) -> None:
    data = scipy.io.loadmat(str(mat_path))
    P = np.asarray(data["Plmi2"], dtype=float)
    K = np.asarray(data["Kjastt"], dtype=float)
    if P.shape != (12, 12) or K.shape != (6, 12, 4):
        raise SystemExit(f"unexpected shapes: Plmi2 {P.shape}, Kjastt {K.shape}")
    lines = [
        "# The paper authors' saved LMI solution (used for their published results), converted by",
        "# scripts/convert_reference_gains.py from authors_lmi_solution.mat (Plmi2 -> P, Kjastt -> K).",
        "# Rules in the order psi = pi, pi/2, 0, -pi/2 (MODEL.md section 5.3). Known: P is tiny",
        "# (eigenvalues ~5e-7..1e-6) and only certifies a semidefinite Lyapunov derivative.",
        "rule_yaws_deg: [180.0, 90.0, 0.0, -90.0]",
        "P:",
    ]
    lines += [f"  - {_row(r)}" for r in P]
    lines.append("K:")
    for j in range(4):
        lines.append(f"  - # rule {j + 1}")
        lines += [f"    - {_row(r)}" for r in K[:, :, j]]
    out_path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(f"wrote {out_path}")


if __name__ == "__main__":
    convert(Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT_MAT, OUT)
