"""Derived input features: closed-form physics of the operating conditions, appended to the scaled inputs.

A derived feature is a plug-in registered by name in :data:`DERIVED_FEATURES`. It declares the
parameter paths it ``requires`` and computes ``(n, k)`` values from a mapping {path: (n,) array}
(the model's varied inputs plus the parameters its training data held fixed). The feature map
(:class:`~surrogates.features.FeatureSpec`) scales them by their range over the declared input box,
so a model still needs nothing but the operating conditions at prediction time.

``bearing_load_ratio``: for each bearing, the ratio of its quasi-static radial load to the net axial
load, R_b / A [-]. Why: an axially preloaded deep-groove ball bearing (free contact angle 5.3°
in the liu2021 set) keeps every ball loaded while its load zone spans the whole circle, which is a
condition on R / A alone (the load-distribution factor ε of a ball bearing under combined load is
a function of F_r tan α / F_a: Harris & Kennedy, *Rolling Bearing Analysis*, 5th ed., 2006). Past
that limit balls lose contact as they pass, and the vibration varies
non-monotonically with the loads along lines of constant R / A (see docs/surrogates.md, "Irregular
physics"). The radial loads follow from the rigid rotor's lever rule with the bearings at -l1 and
+l2 from the centre of gravity (physics spec section 4): a transverse force at axial position a
from the COG puts the share (a + l1) / (l1 + l2) on the right bearing and (l2 - a) / (l1 + l2) on
the left; the external load acts at a_F = l - l1 and gravity at the COG. A = F_z + preload + m g_z.
The lever rule itself is the solver's (:mod:`solver.load_sharing`), the one the static equilibrium
starts from.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .plugins import Registry


class DerivedFeature:
    """Interface of a derived feature: ``requires`` parameter paths, ``names`` of its k columns,
    ``compute(params)`` -> (n, k) float64 (``params``: {path: (n,) float64 array, or a float for a
    parameter the training data held fixed; the result broadcasts like numpy arithmetic)."""

    name: ClassVar[str] = ""
    requires: ClassVar[tuple[str, ...]] = ()
    names: ClassVar[tuple[str, ...]] = ()
    auto: ClassVar[bool] = True  # chosen by derived_features = "auto" when its parameters are there

    @classmethod
    def compute(cls, params: Mapping[str, np.ndarray]) -> np.ndarray:
        raise NotImplementedError

    @classmethod
    def compute_in_box(cls, params: Mapping[str, np.ndarray], box: "Box | None") -> np.ndarray:
        """The values a model sees for rows ``params`` of a model whose input box is ``box``: by
        default :meth:`compute` (a feature too slow for the prediction path overrides this with a
        cheap emulator built once per box)."""
        return cls.compute(params)


@dataclass(frozen=True)
class Box:
    """A model's declared input box: continuous ``inputs`` with their ``lows``/``highs`` and the
    ``fixed`` (path, value) parameters of its training data (a hashable key of the emulator cache)."""

    inputs: tuple[str, ...]
    lows: tuple[float, ...]
    highs: tuple[float, ...]
    fixed: tuple[tuple[str, float], ...]


DERIVED_FEATURES: Registry[type[DerivedFeature]] = Registry("derived feature")
register = DERIVED_FEATURES.add
get_derived = DERIVED_FEATURES.lookup  # the feature registered as ``name``; ValueError listing the known ones


@register
class BearingLoadRatio(DerivedFeature):
    """R_left / A and R_right / A [-] (see the module docstring)."""

    name = "bearing_load_ratio"
    requires = (
        "operating.force_x",
        "operating.force_y",
        "operating.force_z",
        "rotor.mass",
        "rotor.left_bearing_distance",
        "rotor.right_bearing_distance",
        "rotor.load_position",
        "axial_preload",
        "gravity_x",
        "gravity_y",
        "gravity_z",
    )
    names = ("load_ratio_left", "load_ratio_right")

    @classmethod
    def compute(cls, params):
        from solver.load_sharing import radial_bearing_loads

        fx, fy, fz = params["operating.force_x"], params["operating.force_y"], params["operating.force_z"]
        m = params["rotor.mass"]
        l1, l2 = params["rotor.left_bearing_distance"], params["rotor.right_bearing_distance"]
        axial = fz + params["axial_preload"] + m * params["gravity_z"]
        if np.any(axial <= 0):
            bad = float(np.asarray(axial)[np.asarray(axial) <= 0].flat[0])
            raise ValueError(
                f"derived feature {cls.name!r} needs a positive net axial load F_z + preload + m g_z; got {bad:g} N"
            )
        # bearings at -l1 and +l2 from the COG, the load at l - l1, the weight m g at the COG
        left, right = radial_bearing_loads(
            fx,
            fy,
            m * params["gravity_x"],
            m * params["gravity_y"],
            -np.asarray(l1),
            l2,
            params["rotor.load_position"] - l1,
        )
        return np.column_stack([left / axial, right / axial])


def resolve(names, inputs: set[str], fixed: set[str], auto: bool) -> tuple[str, ...]:
    """The derived features a model uses. ``auto``: every registered one whose required parameters
    are all varied ``inputs`` or ``fixed``, at least one of them varied; otherwise ``names`` exactly,
    each checked."""
    available = inputs | fixed
    if auto:
        return tuple(
            n
            for n, cls in DERIVED_FEATURES.items()
            if cls.auto and set(cls.requires) <= available and set(cls.requires) & inputs
        )
    out = []
    for n in names:
        cls = get_derived(n)
        missing = [p for p in cls.requires if p not in available]
        if missing:
            raise ValueError(
                f"derived feature {n!r} needs the parameter(s) {missing}, which the training "
                "data neither varies nor records as fixed"
            )
        out.append(n)
    return tuple(out)


def compute_all(
    names: tuple[str, ...], params: Mapping[str, "np.ndarray | float"], n: int, box: "Box | None" = None
) -> np.ndarray:
    """(n, sum k) values of the named derived features, in order (a feature of fixed parameters only
    is broadcast to the n rows); ``box``: the model's input box (see :meth:`DerivedFeature.compute_in_box`)."""
    blocks = []
    for k in names:
        cls = get_derived(k)
        values = cls.compute_in_box(params, box)
        blocks.append(np.broadcast_to(np.asarray(values, dtype=np.float64), (n, len(cls.names))))
    return np.hstack(blocks) if blocks else np.zeros((n, 0))


def feature_names(names: tuple[str, ...]) -> tuple[str, ...]:
    return tuple(c for k in names for c in get_derived(k).names)


from . import quasi_static  # noqa: E402,F401  (registers "quasi_static")
