"""Frozen, validated parameter objects of the rotor–bearing system, in SI units.

Every scalar field is declared with :func:`param`, which records its unit, its allowed
range and a description. :func:`validate` (called from each ``__post_init__``) checks every
field once, at construction, and raises :class:`~solver.errors.ParameterError` naming the
field, the value and the allowed range.

The whole system is addressable by dotted paths (``"bearing.diametral_clearance"``), which is
what sweeps use: :func:`flatten` lists every scalar, :func:`replace_path` rebuilds a system with
some of them changed (and re-validated).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from .errors import ParameterError

INF = math.inf


def param(
    default: Any,
    unit: str,
    lo: float = -INF,
    hi: float = INF,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
    doc: str = "",
    choices: tuple | None = None,
):
    """A dataclass field with unit, range and description in its metadata."""
    return field(
        default=default,
        metadata=dict(unit=unit, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open, doc=doc, choices=choices),
    )


def text_param(default: str, doc: str = ""):
    """A free-text dataclass field (parsed and checked by its class's ``_check``), unit ``""``."""
    return field(
        default=default,
        metadata=dict(unit="", lo=-INF, hi=INF, lo_open=False, hi_open=False, doc=doc, choices=None, text=True),
    )


def _range_text(md: Mapping[str, Any]) -> str:
    if md.get("choices"):
        return "one of " + ", ".join(repr(c) for c in md["choices"])
    lo, hi = md["lo"], md["hi"]
    left = "(" if md["lo_open"] or lo == -INF else "["
    right = ")" if md["hi_open"] or hi == INF else "]"
    unit = f" {md['unit']}" if md["unit"] not in ("", "-") else ""
    return f"{left}{lo:g}, {hi:g}{right}{unit}"


def validate(obj: Any, prefix: str = "") -> None:
    """Check every declared field of a parameter dataclass against its range."""
    for f in dataclasses.fields(obj):
        md = f.metadata
        if "unit" not in md:
            continue
        value = getattr(obj, f.name)
        name = f"{prefix}{f.name}"
        if md.get("text"):
            if not isinstance(value, str):
                raise ParameterError(f"{name} = {value!r} must be a string")
            continue
        if md.get("choices"):
            if value not in md["choices"]:
                raise ParameterError(f"{name} = {value!r} is not allowed; expected {_range_text(md)}")
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParameterError(f"{name} = {value!r} must be a number in {_range_text(md)}")
        if isinstance(f.default, int) and not isinstance(f.default, bool) and value != int(value):
            raise ParameterError(f"{name} = {value!r} must be an integer in {_range_text(md)}")
        v = float(value)
        lo, hi = md["lo"], md["hi"]
        bad = not math.isfinite(v) or v < lo or (md["lo_open"] and v == lo) or v > hi or (md["hi_open"] and v == hi)
        if bad:
            raise ParameterError(f"{name} = {value!r} is out of range; allowed {_range_text(md)}")


class _Validated:
    _prefix = ""

    def __post_init__(self):
        validate(self, self._prefix)
        self._check()

    def _check(self) -> None:
        """Cross-field checks; override."""


@dataclass(frozen=True)
class BearingGeometry(_Validated):
    """Deep-groove ball bearing geometry [m, N]."""

    _prefix = "bearing."
    n_balls: int = param(8, "-", 3, 64, doc="number of balls Z")
    ball_diameter: float = param(15.081e-3, "m", 0, 1, lo_open=True, doc="ball diameter D_b")
    pitch_diameter: float = param(65e-3, "m", 0, 10, lo_open=True, doc="pitch diameter d_m")
    inner_groove_radius: float = param(7.665e-3, "m", 0, 1, lo_open=True, doc="inner groove curvature radius r_i")
    outer_groove_radius: float = param(8.01e-3, "m", 0, 1, lo_open=True, doc="outer groove curvature radius r_o")
    diametral_clearance: float = param(5e-6, "m", 0, 1e-3, doc="diametral clearance P_d")
    bore: float = param(40e-3, "m", 0, 10, lo_open=True, doc="bore diameter d")
    outside_diameter: float = param(90e-3, "m", 0, 10, lo_open=True, doc="outside diameter D")
    width: float = param(23e-3, "m", 0, 1, lo_open=True, doc="ring width B")
    static_load_rating: float = param(24e3, "N", 0, 1e8, lo_open=True, doc="basic static load rating C0")

    def _check(self) -> None:
        d_b = self.ball_diameter
        for name, r in (
            ("inner_groove_radius", self.inner_groove_radius),
            ("outer_groove_radius", self.outer_groove_radius),
        ):
            if not r > d_b / 2:
                raise ParameterError(f"bearing.{name} = {r!r} m must exceed ball_diameter/2 = {d_b / 2:g} m")
        a0 = self.inner_groove_radius + self.outer_groove_radius - d_b
        if self.diametral_clearance >= 2 * a0:
            raise ParameterError(
                f"bearing.diametral_clearance = {self.diametral_clearance!r} m must be below "
                f"2 (r_i + r_o - D_b) = {2 * a0:g} m"
            )
        if not self.bore < self.pitch_diameter - d_b:
            raise ParameterError(
                f"bearing.bore = {self.bore!r} m must be below pitch_diameter - ball_diameter "
                f"= {self.pitch_diameter - d_b:g} m"
            )
        if not self.outside_diameter > self.pitch_diameter + d_b:
            raise ParameterError(
                f"bearing.outside_diameter = {self.outside_diameter!r} m must exceed "
                f"pitch_diameter + ball_diameter = {self.pitch_diameter + d_b:g} m"
            )
        if self.n_balls * d_b >= math.pi * self.pitch_diameter:
            raise ParameterError(
                f"bearing.n_balls = {self.n_balls} balls of {d_b:g} m do not fit on "
                f"pitch circle {self.pitch_diameter:g} m (need Z D_b < pi d_m)"
            )


@dataclass(frozen=True)
class Material(_Validated):
    """Elastic constants of rings and balls (same material)."""

    _prefix = "material."
    youngs_modulus: float = param(206e9, "Pa", 1e6, 1e13, doc="Young's modulus E")
    poisson_ratio: float = param(0.33, "-", 0.0, 0.5, hi_open=True, doc="Poisson ratio nu")


@dataclass(frozen=True)
class Lubricant(_Validated):
    """Oil properties."""

    _prefix = "lubricant."
    dynamic_viscosity: float = param(0.37, "Pa s", 0, 100, lo_open=True, doc="dynamic viscosity eta")
    pressure_viscosity: float = param(1.5e-8, "m^2/N", 0, 1e-6, doc="pressure-viscosity coefficient alpha_p")
    density: float = param(960.0, "kg/m^3", 1, 5000, doc="oil density rho")

    @property
    def kinematic_viscosity(self) -> float:
        """Kinematic viscosity nu = eta / rho [m^2/s]."""
        return self.dynamic_viscosity / self.density


@dataclass(frozen=True)
class Rotor(_Validated):
    """Rigid rotor; bearing and load positions measured along the shaft."""

    _prefix = "rotor."
    mass: float = param(3.5, "kg", 0, 1e5, lo_open=True, doc="rotor mass m_r")
    inertia_transverse: float = param(0.5177, "kg m^2", 0, 1e5, lo_open=True, doc="I_x = I_y about the COG")
    inertia_polar: float = param(0.0044, "kg m^2", 0, 1e5, doc="I_z, polar moment of inertia")
    left_bearing_distance: float = param(0.0875, "m", 0, 10, lo_open=True, doc="l1, left bearing to COG")
    right_bearing_distance: float = param(0.1275, "m", 0, 10, lo_open=True, doc="l2, right bearing to COG")
    load_position: float = param(0.174, "m", -10, 10, doc="l, point of the external load from the left bearing")


@dataclass(frozen=True)
class Housing(_Validated):
    """Each bearing housing (with its outer race) on a spring-damper to ground, per direction."""

    _prefix = "housing."
    mass: float = param(4.2, "kg", 0, 1e5, lo_open=True, doc="housing + outer race mass m_h")
    stiffness: float = param(2.9911e7, "N/m", 0, 1e12, lo_open=True, doc="support stiffness k_h")
    damping: float = param(5000.0, "N s/m", 0, 1e7, doc="support damping c_h")


# --------------------------------------------------------------------------- realism options (issue 10)

FRICTION_SHARING_OVERRIDES = ("spec", "load", "uniform", "split")


@dataclass(frozen=True)
class Unbalance(_Validated):
    """Rotor unbalance (physics-spec-realism section 1; ISO 21940-11:2016). Off by default (all zero).

    Static unbalance: ``static`` U [kg m] fixed, or ``grade`` G [mm/s] (U = m_r G / Omega at each run's
    speed, so the force m_r G Omega grows linearly with speed); giving both is an error. The force
    U Omega^2 turns with the shaft, heavy spot at ``phase`` from +x at t = 0, in the plane ``plane`` (axial
    position from the centre of gravity). Couple unbalance U_c b [kg m^2] with its own phase.
    """

    _prefix = "realism.unbalance."
    static: float = param(0.0, "kg m", 0, 1e-2, doc="static unbalance U = m_u e_u (spec 1.4: 0 .. 1e-4 typical)")
    grade: float = param(
        0.0,
        "mm/s",
        0,
        4000,
        doc="balance grade G (ISO 21940-11: 0.4 spindles .. 6.3 fans; 2.5 machine-tool drives); 0 = not given",
    )
    plane: float = param(
        0.0, "m", -10, 10, doc="axial position a_u of the static unbalance from the COG (spec 1.4: -l1 .. l2)"
    )
    phase: float = param(0.0, "rad", -2 * math.pi, 2 * math.pi, doc="heavy-spot angle phi_u in the rotor frame")
    couple: float = param(0.0, "kg m^2", 0, 1e-3, doc="couple unbalance U_c b (spec 1.4: 0 .. 1e-6 typical)")
    couple_phase: float = param(0.0, "rad", -2 * math.pi, 2 * math.pi, doc="couple phase phi_c")

    def _check(self) -> None:
        if self.static > 0 and self.grade > 0:
            raise ParameterError(
                f"realism.unbalance.static = {self.static!r} kg m and realism.unbalance.grade = "
                f"{self.grade!r} mm/s are both given; give one of them (the other 0)"
            )

    @property
    def active(self) -> bool:
        return self.static > 0 or self.grade > 0 or self.couple > 0

    def static_unbalance(self, rotor_mass: float, omega: float) -> float:
        """U [kg m] at shaft speed ``omega`` [rad/s]: ``static``, or m_r G / Omega from the grade (0 at rest)."""
        if self.grade > 0:
            return rotor_mass * self.grade * 1e-3 / omega if omega > 0 else 0.0
        return self.static


WAVINESS_BEARINGS = ("both", "left", "right")  # names of realism.waviness.bearings = 0, 1, 2


@dataclass(frozen=True)
class Waviness(_Validated):
    """Race waviness and ball-diameter variation (physics-spec-realism section 2). Off by default.

    Generated set (sweepable scalars): on the inner and outer race of ``bearings``, orders
    ``order_min`` .. ``order_max`` with radius amplitude A_p = ``race_amplitude`` x 2 / p (falling with
    order as measured spectra do), phases and ball-diameter deviations (uniform in +-``ball_diameter_max``)
    drawn with the spec's seeded recipe (section 2.2, :mod:`solver.waviness`).
    Explicit components (strings, also sweepable): per bearing and race ``"p:A:phi; ..."`` (order, radius
    amplitude [m], phase [rad]); per bearing ball-diameter deviations ``"j:dD; ..."`` (ball 1 .. Z, [m]).
    Ball waviness (spec 2.2, spin-frequency orders): generated on every ball of ``bearings`` with even
    orders 2 .. ``ball_order_max`` and radius amplitude A^b_p = ``ball_amplitude`` x 2 / p, phases by the
    recipe (after the diameter deviations); explicit per bearing ``"j:p:A:phi; ..."`` (ball 1 .. Z, order,
    radius amplitude [m], phase [rad]). An odd ball order changes no contact (the inner and outer
    contacts lie at opposite points of the ball: 2A cos(p psi) for even p, 0 for odd p) and adds nothing.
    Every amplitude is multiplied by ``amplitude_scale``. The explicit lists are free text: they are
    not dataset inputs (:func:`flatten` leaves them out; :func:`replace_path` sets them).
    """

    _prefix = "realism.waviness."
    race_amplitude: float = param(
        0.0, "m", 0, 1e-4, doc="generated set: amplitude at order 2 (spec 2.4: 0.05 .. 1 um for orders 2-10); 0 = none"
    )
    order_min: int = param(2, "-", 1, 64, doc="generated set: lowest order")
    order_max: int = param(10, "-", 1, 64, doc="generated set: highest order")
    bearings: int = param(
        0,
        "-",
        0,
        2,
        doc="generated set: which bearings, 0 both, 1 left, 2 right (a number so that datasets can hold it)",
    )
    ball_diameter_max: float = param(
        0.0, "m", 0, 1e-4, doc="generated ball-diameter deviations uniform in +-this (ISO 3290-1 G10 lot: 0.25 um)"
    )
    seed: int = param(2024, "-", 0, 2**32 - 1, doc="seed of the phase / diameter recipe (spec 2.2)")
    amplitude_scale: float = param(1.0, "-", 0, 1e3, doc="multiplies every waviness amplitude and deviation")
    left_inner: str = text_param("", doc="explicit 'p:A:phi; ...' [-, m, rad], left inner race")
    left_outer: str = text_param("", doc="explicit 'p:A:phi; ...', left outer race")
    right_inner: str = text_param("", doc="explicit 'p:A:phi; ...', right inner race")
    right_outer: str = text_param("", doc="explicit 'p:A:phi; ...', right outer race")
    left_ball_diameters: str = text_param("", doc="explicit 'j:dD; ...' [-, m], left bearing")
    right_ball_diameters: str = text_param("", doc="explicit 'j:dD; ...' [-, m], right bearing")
    ball_amplitude: float = param(
        0.0,
        "m",
        0,
        1e-5,
        doc="generated ball waviness: radius amplitude at order 2, A_p = this x 2/p (spec 2.4: 0.01-0.1 um)",
    )
    ball_order_max: int = param(4, "-", 2, 32, doc="generated ball waviness: highest (even) order")
    left_ball_waviness: str = text_param("", doc="explicit ball waviness 'j:p:A:phi; ...' [-, -, m, rad], left bearing")
    right_ball_waviness: str = text_param("", doc="explicit ball waviness 'j:p:A:phi; ...', right bearing")

    def _check(self) -> None:
        if self.order_max < self.order_min:
            raise ParameterError(
                f"realism.waviness.order_max = {self.order_max} must be >= order_min = {self.order_min}"
            )
        from .waviness import parse_ball_waviness, parse_balls, parse_race

        for name in ("left_inner", "left_outer", "right_inner", "right_outer"):
            parse_race(getattr(self, name), f"realism.waviness.{name}")
        for name in ("left_ball_diameters", "right_ball_diameters"):
            parse_balls(getattr(self, name), f"realism.waviness.{name}")
        for name in ("left_ball_waviness", "right_ball_waviness"):
            parse_ball_waviness(getattr(self, name), f"realism.waviness.{name}")

    @property
    def active(self) -> bool:
        explicit = any(
            getattr(self, n)
            for n in (
                "left_inner",
                "left_outer",
                "right_inner",
                "right_outer",
                "left_ball_diameters",
                "right_ball_diameters",
                "left_ball_waviness",
                "right_ball_waviness",
            )
        )
        generated = self.race_amplitude > 0 or self.ball_diameter_max > 0 or self.ball_amplitude > 0
        return self.amplitude_scale > 0 and (generated or explicit)


@dataclass(frozen=True)
class Realism(_Validated):
    """Switchable physics of a real machine (issue 10, physics-spec-realism.md). Every default is "off":
    with it the model is exactly the ideal one of physics-spec.md (bit for bit).

    ``friction_sharing``: 0 keeps the :class:`~solver.friction.FrictionSpec`'s sharing; 1 "load",
    2 "uniform" or 3 "split" (spec section 5) override it, so that a sweep can vary it by dotted name.
    ``rolling_resistance_ehl``: 1 turns the analytical friction model's EHL rolling resistance on (spec 4.7)
    whatever its coefficient ``friction.analytical.rolling_resistance_ehl`` says (the system-level switch a
    parameter set or a dataset carries); 0 leaves it to that coefficient.
    """

    _prefix = "realism."
    unbalance: Unbalance = field(default_factory=Unbalance)
    waviness: Waviness = field(default_factory=Waviness)
    friction_sharing: int = param(
        0,
        "-",
        0,
        3,
        doc="0: the friction spec's own sharing; 1 'load', 2 'uniform', "
        "3 'split' override it (physics-spec-realism section 5; a "
        "number so that datasets can hold it)",
    )
    ball_centrifugal: int = param(
        0,
        "-",
        0,
        1,
        doc="1: ball centrifugal force F_c = m_b d_m omega_c^2 / 2 with the per-ball two-contact equilibrium "
        "(physics-spec-realism section 3; Jones 1960); 0: the series contact law (a number so that "
        "datasets can hold it)",
    )
    ball_density: float = param(
        7850.0,
        "kg/m^3",
        0,
        25000,
        lo_open=True,
        doc="ball material density rho_b, m_b = rho_b pi D_b^3 / 6 (spec 3.4: 7850 bearing steel, 3200 Si3N4)",
    )
    ball_newton_tol: float = param(
        1e-10,
        "N",
        1e-14,
        1e-6,
        doc="force residual of the per-ball equilibrium below which its Newton steps stop (spec 3.4: 1e-10 .. 1e-12 N)",
    )

    # EHL film (physics-spec-realism section 4); the oil's eta0 and alpha are ``lubricant.*``
    ehl_film: int = param(
        0,
        "-",
        0,
        1,
        doc="1: Hamrock-Dowson central film in the contact law (spec 4.3; isothermal, fully flooded), 0: dry "
        "(a number so that datasets can hold it)",
    )
    film_floor: float = param(
        5.0, "N", 0, 1e3, lo_open=True, doc="load floor Q_f below which the film is frozen (spec 4.3/4.4: 1 .. 10)"
    )
    film_scale: float = param(
        1.0, "-", 0, 2, doc="film scale phi_film (starvation or a measured correction; spec 4.4: 0.3 .. 1)"
    )
    roughness: float = param(
        0.1e-6,
        "m",
        0,
        1e-5,
        lo_open=True,
        doc="composite RMS roughness sigma, for Lambda = h_min / sigma only (spec 4.4: 0.05e-6 .. 0.3e-6)",
    )
    film_damping: int = param(
        0,
        "-",
        0,
        1,
        doc="1: squeeze-film damping of each loaded contact (spec 4.6; acts only with ehl_film = 1), 0: none",
    )
    rolling_resistance_ehl: int = param(
        0,
        "-",
        0,
        1,
        doc="1: the analytical friction model's EHL rolling resistance on (spec 4.7; with or without ehl_film) "
        "whatever friction.analytical.rolling_resistance_ehl says; 0: as that coefficient (a number so that "
        "datasets can hold it)",
    )

    @property
    def friction_sharing_name(self) -> str:
        """``friction_sharing`` as its name: 'spec', 'load', 'uniform' or 'split'."""
        return FRICTION_SHARING_OVERRIDES[int(self.friction_sharing)]


@dataclass(frozen=True)
class RotorBearingSystem(_Validated):
    """The whole mechanical system: two identical bearings, rotor, housings, lubricant."""

    bearing: BearingGeometry = field(default_factory=BearingGeometry)
    material: Material = field(default_factory=Material)
    lubricant: Lubricant = field(default_factory=Lubricant)
    rotor: Rotor = field(default_factory=Rotor)
    housing: Housing = field(default_factory=Housing)
    bearing_damping: float = param(5000.0, "N s/m", 0, 1e7, doc="c_b, bearing damping per direction")
    axial_preload: float = param(20.0, "N", -1e6, 1e6, doc="axial preload on the rotor along +z")
    gravity_x: float = param(9.81, "m/s^2", -100, 100, doc="gravity on the rotor along x")
    gravity_y: float = param(0.0, "m/s^2", -100, 100, doc="gravity on the rotor along y")
    gravity_z: float = param(0.0, "m/s^2", -100, 100, doc="gravity on the rotor along z")
    realism: Realism = field(default_factory=Realism)


@dataclass(frozen=True)
class OperatingPoint(_Validated):
    """Shaft speed and the external load acting at the rotor's load point."""

    _prefix = "operating."
    speed_rpm: float = param(3000.0, "r/min", 0, 1e5, doc="shaft speed n")
    force_x: float = param(50.0, "N", -1e6, 1e6, doc="external load F_x")
    force_y: float = param(50.0, "N", -1e6, 1e6, doc="external load F_y")
    force_z: float = param(50.0, "N", -1e6, 1e6, doc="external load F_z (axial)")

    @property
    def omega(self) -> float:
        """Shaft angular speed Omega = 2 pi n / 60 [rad/s]."""
        return 2.0 * math.pi * self.speed_rpm / 60.0


INITIAL_CONDITIONS = ("equilibrium", "paper")
# Time steps one simulation may take: t_end / dt. The analysed window and the stored signals hold one
# value per step and channel (8 bytes each), so 2e7 steps (200 s at the paper's dt = 1e-5 s, 100 times
# its 2 s) keep a simulation's arrays within a few GB; more is refused before anything is allocated.
MAX_STEPS = 20_000_000


@dataclass(frozen=True)
class SimulationSettings(_Validated):
    """Integration and signal-analysis settings."""

    _prefix = "settings."
    dt: float = param(1e-5, "s", 1e-8, 1e-3, doc="fixed RK4 step")
    t_end: float = param(2.0, "s", 0, 1e3, lo_open=True, doc="simulated time")
    t_settle: float = param(1.0, "s", 0, 1e3, doc="initial time discarded before analysis")
    f_max: float = param(1000.0, "Hz", 0, 1e6, lo_open=True, doc="upper end of the reported spectrum")
    initial: str = param(
        "equilibrium",
        "",
        choices=INITIAL_CONDITIONS,
        doc="'equilibrium' (quasi-static) or 'paper' (1e-6 m displacements, zero velocity)",
    )
    initial_displacement: float = param(1e-6, "m", -1e-3, 1e-3, doc="displacement of the 'paper' start")
    cage_angle0: float = param(0.0, "rad", -10, 10, doc="theta_0, angle of the first ball at t = 0")
    max_displacement: float = param(
        1e-3, "m", 0, 1, lo_open=True, doc="any displacement (m) or tilt (rad) beyond this is a divergence"
    )
    store_signals: bool = field(default=False, metadata=dict(doc="return the analysed time signals"))

    def _check(self) -> None:
        if self.n_steps > MAX_STEPS:
            raise ParameterError(
                f"settings.t_end / dt = {self.t_end:g} s / {self.dt:g} s = {self.n_steps:.3g} "
                f"steps, more than the limit {MAX_STEPS:.3g} (solver.params.MAX_STEPS); "
                "shorten t_end or increase dt"
            )
        if not self.t_settle < self.t_end:
            raise ParameterError(f"settings.t_settle = {self.t_settle!r} s must be below t_end = {self.t_end!r} s")
        n_window = round((self.t_end - self.t_settle) / self.dt)
        if n_window < 16:
            raise ParameterError(
                f"settings.t_end - t_settle = {self.t_end - self.t_settle:g} s holds "
                f"{n_window} steps of dt = {self.dt:g} s; need at least 16"
            )
        nyquist = 0.5 / self.dt
        if self.f_max > nyquist:
            raise ParameterError(
                f"settings.f_max = {self.f_max!r} Hz exceeds the Nyquist frequency {nyquist:g} Hz of dt = {self.dt:g} s"
            )

    @property
    def n_steps(self) -> int:
        return int(round(self.t_end / self.dt))

    @property
    def n_settle(self) -> int:
        return int(round(self.t_settle / self.dt))

    @property
    def n_window(self) -> int:
        return self.n_steps - self.n_settle


# --------------------------------------------------------------------------- dotted paths


def _is_param_dataclass(value: Any) -> bool:
    return dataclasses.is_dataclass(value) and not isinstance(value, type)


def flatten(obj: Any, prefix: str = "", include_text: bool = False) -> dict[str, Any]:
    """All scalar fields of a (nested) parameter object by dotted path (numbers, and strings with choices).
    Free-text fields (the explicit waviness lists) only with ``include_text``."""
    out: dict[str, Any] = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        path = f"{prefix}{f.name}"
        if _is_param_dataclass(value):
            out.update(flatten(value, path + ".", include_text))
        elif include_text or not f.metadata.get("text"):
            out[path] = value
    return out


def field_info(obj: Any, path: str) -> Mapping[str, Any]:
    """Metadata (unit, lo, hi, doc) of the field at ``path``; raises KeyError listing valid paths."""
    head, _, rest = path.partition(".")
    names = {f.name: f for f in dataclasses.fields(obj)}
    if head not in names:
        raise KeyError(f"unknown parameter {path!r}; known: {', '.join(sorted(flatten(obj)))}")
    value = getattr(obj, head)
    if rest:
        if not _is_param_dataclass(value):
            raise KeyError(f"unknown parameter {path!r}; known: {', '.join(sorted(flatten(obj)))}")
        return field_info(value, rest)
    if _is_param_dataclass(value):
        raise KeyError(f"{path!r} is a group, not a scalar parameter")
    return names[head].metadata


def replace_path(obj: Any, updates: Mapping[str, Any]) -> Any:
    """A copy of ``obj`` with the dotted-path fields in ``updates`` replaced (and re-validated).

    An unknown path raises KeyError listing every known path of ``obj``.
    """
    known_paths = flatten(obj, include_text=True)
    for path in updates:
        if path not in known_paths:
            if any(k.startswith(path + ".") for k in known_paths):
                raise KeyError(f"{path!r} is a group, not a scalar parameter")
            raise KeyError(f"unknown parameter {path!r}; known: {', '.join(sorted(known_paths))}")
    return _replace(obj, updates)


def _replace(obj: Any, updates: Mapping[str, Any]) -> Any:
    grouped: dict[str, dict[str, Any]] = {}
    direct: dict[str, Any] = {}
    for path, value in updates.items():
        head, _, rest = path.partition(".")
        if rest:
            grouped.setdefault(head, {})[rest] = value
        else:
            direct[head] = value
    for head, sub in grouped.items():
        direct[head] = _replace(getattr(obj, head), sub)
    return dataclasses.replace(obj, **direct)
