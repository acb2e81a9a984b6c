"""Calibration groups: regimes, known from the inputs alone, that an uncertain model calibrates apart.

A deep ensemble's spread is scaled on a calibration split so that its intervals cover their level
(:mod:`surrogates.models.ensemble`). One factor for all cases is a marginal guarantee: where the model
is worse than its spread says (the contact-loss corner, issue 12.3) the intervals cover less, and
elsewhere more. Group-conditional ("Mondrian") split-conformal calibration (Vovk et al., Algorithmic
Learning in a Random World, 2005, sec. 4.5) scales each group by the quantile of its own calibration
cases, so the level holds inside each group of cases exchangeable with the calibration ones.

A grouping is a plug-in: a class with ``name``, ``groups`` (labels) and ``assign(params, n)`` -> (n,)
int64 group indices in ``range(len(groups))``, computed from the parameters of the rows (``params``:
{path: (n,) array or float}, as :class:`~surrogates.derived.DerivedFeature` gets them), registered by
name with :func:`register`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import ClassVar

import numpy as np

from .plugins import Registry

FULL_CIRCLE_DEG = 360.0  # [deg] a load zone that spans the circle


class CalibrationGrouping:
    """Interface of a calibration grouping (see the module docstring)."""

    name: ClassVar[str] = ""
    groups: ClassVar[tuple[str, ...]] = ()
    requires: ClassVar[tuple[str, ...]] = ()  # parameter paths of which at least one must be an input

    @classmethod
    def assign(cls, params: Mapping[str, "np.ndarray | float"], n: int) -> np.ndarray:
        raise NotImplementedError

    @classmethod
    def applies_to(cls, varied) -> bool:
        """Whether data varying the parameter paths ``varied`` vary one that the groups depend on."""
        return bool(set(cls.requires) & set(varied))


CALIBRATION_GROUPINGS: Registry[type[CalibrationGrouping]] = Registry("calibration grouping")
register = CALIBRATION_GROUPINGS.add
get_grouping = CALIBRATION_GROUPINGS.lookup  # the grouping registered as ``name``; ValueError listing the known ones


@register
class ContactLoss(CalibrationGrouping):
    """Group 1 ("contact_loss"): at the quasi-static state some bearing's load zone does not span the
    circle, i.e. a ball would lose contact somewhere on its orbit (``load_zone_deg`` < 360 of
    :mod:`solver.static_features`, the static counterpart of the evaluation's dynamic regime
    ``contact_loss``, some ball unloaded part of the time); also the rows without a quasi-static
    equilibrium. Group 0: every ball loaded all the way round.

    Exact (one batched static solve per row, about 800 rows/s on one core): the grouping only enters
    the intervals, not the mean prediction. On the default run's 256 fresh cases it matched the
    dynamic regime on every case (28 of 28, no false positive; issue 12 note).
    """

    name = "contact_loss"
    groups = ("all_balls_loaded", "contact_loss")
    requires = ("operating.force_x", "operating.force_y", "operating.force_z")

    @classmethod
    def assign(cls, params, n):
        from .quasi_static import QuasiStatic, exact

        values = exact(params)
        zone = np.minimum(
            values[:, QuasiStatic.names.index("load_zone_deg_left")],
            values[:, QuasiStatic.names.index("load_zone_deg_right")],
        )
        lost = ~(zone >= FULL_CIRCLE_DEG)  # NaN (no equilibrium) counts as irregular
        return np.broadcast_to(lost.astype(np.int64), (n,)).copy()


def conformal_factor(z: np.ndarray, level: float, reference: float) -> np.ndarray:
    """(T,) split-conformal scale of |standardised errors| ``z`` (n, T): the ceil((n + 1) level)-th
    smallest |z| per column over ``reference`` (the normal quantile of the interval); NaN when n is too
    small for the level (ceil((n + 1) level) > n)."""
    z = np.abs(np.asarray(z, dtype=np.float64))
    n = len(z)
    k = int(np.ceil((n + 1) * level))
    if n == 0 or k > n:
        return np.full(z.shape[1], np.nan)
    return np.sort(z, axis=0)[k - 1] / reference
