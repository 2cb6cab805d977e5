"""The batched twin of a scalar auv_control controller, for the sweeps' ensembles: the authors' laws
(``design: paper``) from auv_control.batched, a ``design: tracking`` law from auv_control.tracking.batched.
Its own module because tracking.batched builds on auv_control.batched's stacked products."""
from __future__ import annotations

from typing import Any

from .batched import BatchedLqr, BatchedMrac, BatchedMrafc
from .lqr import LqrController
from .mrac import MracController
from .mrafc import MrafcController
from .tracking.base import TrackingController
from .tracking.batched import batched_tracking_law


def batched_controller(scalar: Any) -> Any:
    """The batched twin of ``scalar`` (built from its gains, design models and options)."""
    if isinstance(scalar, TrackingController):
        return batched_tracking_law(scalar)
    if isinstance(scalar, MrafcController):
        return BatchedMrafc(scalar)
    if isinstance(scalar, MracController):
        return BatchedMrac(scalar)
    if isinstance(scalar, LqrController):
        return BatchedLqr(scalar)
    raise TypeError(f"no batched version of {type(scalar).__name__}")


__all__ = ["batched_controller"]
