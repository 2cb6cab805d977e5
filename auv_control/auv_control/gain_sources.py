"""Resolve the MRAFC's gain source ("paper" or "lmi") into a GainSet plus its numpy certificate.

"paper": the authors' saved K_j*, P; their known semidefiniteness is reported in the certificate,
not hidden, and does not stop their use (they are what the published tables ran on).
"lmi": our VP synthesis (lmi_synthesis.py); a failed certificate raises CertificateError before
any gain is used.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

from auv_control.certificate import CertificateReport
from auv_control.design_models import DesignModels
from auv_control.gain_set import GainSet, paper_gains

if TYPE_CHECKING:
    from auv_control.mrafc import MrafcConfig


def resolve_gains(config: "MrafcConfig", models: DesignModels) -> tuple[GainSet, CertificateReport]:
    if config.gains == "paper":
        from auv_control.lmi_synthesis import paper_gains_certificate

        gains = paper_gains()
        return gains, paper_gains_certificate(models, gains)
    from auv_control.lmi_synthesis import vehicle_parallel_lmi

    result = vehicle_parallel_lmi(models, config.lmi.decay_rate, config.lmi.gain_bound, config.lmi.cache_dir)
    if result.gains is None or result.certificate is None:
        from auv_control.certificate import CertificateError

        raise CertificateError(f"LMI synthesis returned no gains (status {result.status})")
    result.certificate.require_passed()
    return result.gains, result.certificate
