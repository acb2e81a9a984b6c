"""Race waviness, ball waviness and ball-diameter variation (physics-spec-realism section 2): parsing, the
seeded recipe, and the per-case block the kernel reads.

Profile deviations along the contact normal (positive = material added) of bearing k, ball j at angle
theta_j:

    inner race (turns with the shaft): w_i,j(t) = sum_p A^i_p cos(p (theta_j - Omega t) + phi^i_p)
    outer race (fixed):                 w_o,j(t) = sum_p A^o_p cos(p theta_j + phi^o_p)
    ball j (turns with its spin):       dD_j(t) = dD_j0 + 2 sum_{p even} A^b_j,p cos(p omega_b t + phi^b_j,p)

and the approach of ball j becomes delta_j = A_j - A0 + w_i,j + w_o,j + dD_j(t) (contact angle unchanged;
Wardle 1988, Yhland 1992). omega_b is the ball's spin relative to the cage, omega_b = Omega (d_m / (2 D_b))
(1 - gamma^2) (header slot ``P_OMEGA_B``, 0 without ball waviness); the inner and outer contact lie at
opposite points of the ball, so an order p changes the diameter by 2 A cos(p psi) for even p and not at all
for odd p (spec 2.2). The kernel evaluates A cos(p x + phi) = a_p Re(e^{ipx}) - b_p Im(e^{ipx}) with
a_p = A cos(phi), b_p = A sin(phi) and powers of e^{ix} (no trigonometric call per order).

Block layout (float64, appended to the case's friction block; offset in the header slot
``P_WAV_OFF``): ``[P_Li, P_Lo, P_Ri, P_Ro]`` the highest order of each (bearing, race), then for each
(bearing, race) in that order ``a_1, b_1, .., a_P, b_P`` [m], then the Z ball-diameter deviations
dD_j0 [m] of the left and then of the right bearing, then ``[N_L, N_R]`` the number of even ball orders
of each bearing (orders 2, 4, .., 2N), then per bearing (left, right), ball j = 1..Z, order 2q, q = 1..N:
``a, b`` of the diameter term, i.e. 2 A^b cos(phi), 2 A^b sin(phi) [m].
"""

from __future__ import annotations

import math

import numpy as np

from .errors import ParameterError

RACES = ("left_inner", "left_outer", "right_inner", "right_outer")
BALLS = ("left_ball_diameters", "right_ball_diameters")
BALL_WAVINESS = ("left_ball_waviness", "right_ball_waviness")


def parse_race(text: str, name: str) -> list[tuple[int, float, float]]:
    """``"p:A:phi; ..."`` -> [(order, amplitude [m], phase [rad])]; errors name the field and the value."""
    out = []
    for item in filter(None, (t.strip() for t in text.split(";"))):
        parts = item.split(":")
        try:
            if len(parts) != 3:
                raise ValueError
            p, amp, phi = int(parts[0]), float(parts[1]), float(parts[2])
        except ValueError:
            raise ParameterError(
                f"{name} = {text!r}: item {item!r} must be 'order:amplitude:phase' "
                f"(integer order >= 1, amplitude [m], phase [rad])"
            ) from None
        if not (1 <= p <= 256 and math.isfinite(amp) and 0 <= amp <= 1e-4 and math.isfinite(phi)):
            raise ParameterError(
                f"{name} = {text!r}: item {item!r} is out of range; allowed order [1, 256], "
                f"amplitude [0, 1e-4] m, finite phase"
            )
        out.append((p, amp, phi))
    return out


def parse_balls(text: str, name: str) -> list[tuple[int, float]]:
    """``"j:dD; ..."`` -> [(ball 1..Z, diameter deviation [m])]."""
    out = []
    for item in filter(None, (t.strip() for t in text.split(";"))):
        parts = item.split(":")
        try:
            if len(parts) != 2:
                raise ValueError
            j, dd = int(parts[0]), float(parts[1])
        except ValueError:
            raise ParameterError(
                f"{name} = {text!r}: item {item!r} must be 'ball:deviation' (ball 1 .. Z, deviation [m])"
            ) from None
        if not (1 <= j <= 64 and math.isfinite(dd) and abs(dd) <= 1e-4):
            raise ParameterError(
                f"{name} = {text!r}: item {item!r} is out of range; allowed ball [1, 64], deviation [-1e-4, 1e-4] m"
            )
        out.append((j, dd))
    return out


def parse_ball_waviness(text: str, name: str) -> list[tuple[int, int, float, float]]:
    """``"j:p:A:phi; ..."`` -> [(ball 1..Z, order, radius amplitude [m], phase [rad])]."""
    out = []
    for item in filter(None, (t.strip() for t in text.split(";"))):
        parts = item.split(":")
        try:
            if len(parts) != 4:
                raise ValueError
            j, p, amp, phi = int(parts[0]), int(parts[1]), float(parts[2]), float(parts[3])
        except ValueError:
            raise ParameterError(
                f"{name} = {text!r}: item {item!r} must be 'ball:order:amplitude:phase' "
                f"(ball 1 .. Z, integer order >= 1, amplitude [m], phase [rad])"
            ) from None
        if not (1 <= j <= 64 and 1 <= p <= 256 and math.isfinite(amp) and 0 <= amp <= 1e-4 and math.isfinite(phi)):
            raise ParameterError(
                f"{name} = {text!r}: item {item!r} is out of range; allowed ball [1, 64], order [1, 256], "
                f"amplitude [0, 1e-4] m, finite phase"
            )
        out.append((j, p, amp, phi))
    return out


def recipe_draws(
    seed: int, orders: list[int], n_balls: int, dd_max: float, ball_orders: list[int] | None = None
) -> tuple[dict[tuple[int, int], list[float]], np.ndarray] | tuple[dict, np.ndarray, np.ndarray]:
    """The spec's seeded recipe (section 2.2): ``rng = numpy.random.default_rng(seed)``; for bearing L then
    R, inner then outer race, p ascending: phi_p = rng.uniform(0, 2 pi); then for bearing L then R, j = 1..Z:
    dD_j = rng.uniform(-dD_max, dD_max); then (when ``ball_orders`` is given) the ball waviness phases,
    bearing L then R, ball 1..Z, p ascending, in the same way. Returns ({(bearing, race): phases}, dD (2, Z)),
    and with ``ball_orders`` also the ball phases (2, Z, len(ball_orders))."""
    rng = np.random.default_rng(seed)
    phases = {}
    for k in range(2):
        for r in range(2):
            phases[(k, r)] = [float(rng.uniform(0.0, 2.0 * math.pi)) for _ in orders]
    dd = np.array([[rng.uniform(-dd_max, dd_max) for _ in range(n_balls)] for _ in range(2)])
    if ball_orders is None:
        return phases, dd
    ball = np.array(
        [[[rng.uniform(0.0, 2.0 * math.pi) for _ in ball_orders] for _ in range(n_balls)] for _ in range(2)]
    ).reshape(2, n_balls, len(ball_orders))
    return phases, dd, ball


def ball_orders(waviness) -> list[int]:
    """The generated ball-waviness orders 2, 4, .., <= ``ball_order_max`` (empty without ``ball_amplitude``)."""
    return list(range(2, waviness.ball_order_max + 1, 2)) if waviness.ball_amplitude > 0 else []


def ball_components(waviness, n_balls: int) -> dict[tuple[int, int], dict[int, complex]]:
    """{(bearing 0/1, ball 0..Z-1): {even order p: 2 A^b e^{i phi}}}: the ball-diameter terms of the ball
    waviness (spec 2.2; odd orders dropped, they change no contact), scaled by ``amplitude_scale``."""
    w = waviness
    scale = w.amplitude_scale
    out: dict[tuple[int, int], dict[int, complex]] = {(k, j): {} for k in range(2) for j in range(n_balls)}
    b_orders = ball_orders(w)
    if b_orders:
        orders = list(range(w.order_min, w.order_max + 1))
        _, _, phases = recipe_draws(w.seed, orders, n_balls, w.ball_diameter_max, b_orders)
        for k in ((0, 1), (0,), (1,))[int(w.bearings)]:
            for j in range(n_balls):
                for i, p in enumerate(b_orders):
                    amp = 2.0 * w.ball_amplitude * 2.0 / p * scale
                    phi = phases[k, j, i]
                    out[(k, j)][p] = out[(k, j)].get(p, 0j) + amp * complex(math.cos(phi), math.sin(phi))
    for k, name in enumerate(BALL_WAVINESS):
        for j, p, amp, phi in parse_ball_waviness(getattr(w, name), f"realism.waviness.{name}"):
            if j > n_balls:
                raise ParameterError(f"realism.waviness.{name}: ball {j} does not exist (Z = {n_balls})")
            if p % 2 == 0:
                c = 2.0 * amp * scale * complex(math.cos(phi), math.sin(phi))
                out[(k, j - 1)][p] = out[(k, j - 1)].get(p, 0j) + c
    return out


def components(waviness, n_balls: int) -> tuple[dict[tuple[int, int], dict[int, complex]], np.ndarray]:
    """({(bearing 0/1, race 0 inner / 1 outer): {order: A e^{i phi}}}, dD (2, Z)) of a
    :class:`~solver.params.Waviness`, amplitudes scaled by its ``amplitude_scale``."""
    w = waviness
    scale = w.amplitude_scale
    coeff: dict[tuple[int, int], dict[int, complex]] = {(k, r): {} for k in range(2) for r in range(2)}
    dd = np.zeros((2, n_balls))
    if w.race_amplitude > 0 or w.ball_diameter_max > 0:
        orders = list(range(w.order_min, w.order_max + 1))
        phases, dd_drawn = recipe_draws(w.seed, orders, n_balls, w.ball_diameter_max)
        used = ((0, 1), (0,), (1,))[int(w.bearings)]
        for k in used:
            dd[k] += dd_drawn[k] * scale
            if w.race_amplitude > 0:
                for r in range(2):
                    for p, phi in zip(orders, phases[(k, r)]):
                        amp = w.race_amplitude * 2.0 / p * scale
                        coeff[(k, r)][p] = coeff[(k, r)].get(p, 0j) + amp * complex(math.cos(phi), math.sin(phi))
    for i, name in enumerate(RACES):
        k, r = divmod(i, 2)
        for p, amp, phi in parse_race(getattr(w, name), f"realism.waviness.{name}"):
            coeff[(k, r)][p] = coeff[(k, r)].get(p, 0j) + amp * scale * complex(math.cos(phi), math.sin(phi))
    for k, name in enumerate(BALLS):
        for j, dev in parse_balls(getattr(w, name), f"realism.waviness.{name}"):
            if j > n_balls:
                raise ParameterError(f"realism.waviness.{name}: ball {j} does not exist (Z = {n_balls})")
            dd[k, j - 1] += dev * scale
    return coeff, dd


def block(waviness, n_balls: int) -> np.ndarray:
    """The kernel's waviness block (module docstring); empty when the waviness is off."""
    if not waviness.active:
        return np.zeros(0)
    coeff, dd = components(waviness, n_balls)
    orders = [max(coeff[(k, r)], default=0) for k in range(2) for r in range(2)]
    out = [float(p) for p in orders]
    for (k, r), p_max in zip(((0, 0), (0, 1), (1, 0), (1, 1)), orders):
        for p in range(1, p_max + 1):
            c = coeff[(k, r)].get(p, 0j)
            out += [c.real, c.imag]
    out += list(dd.reshape(-1))
    balls = ball_components(waviness, n_balls)
    n_q = [max((p // 2 for j in range(n_balls) for p in balls[(k, j)]), default=0) for k in range(2)]
    out += [float(n) for n in n_q]
    for k in range(2):
        for j in range(n_balls):
            for q in range(1, n_q[k] + 1):
                c = balls[(k, j)].get(2 * q, 0j)
                out += [c.real, c.imag]
    return np.array(out, dtype=np.float64)


def has_ball_waviness(waviness, n_balls: int) -> bool:
    """Whether any ball carries an (even-order) waviness term: the kernel then advances the spin angle."""
    return waviness.active and any(ball_components(waviness, n_balls).values())


def profile(
    waviness, n_balls: int, bearing: int, theta: np.ndarray, shaft_angle: float, spin_angle: float = 0.0
) -> np.ndarray:
    """w_i,j + w_o,j + dD_j(t) [m] of the balls at angles ``theta`` (Z,) of ``bearing`` (0 left, 1 right) at
    shaft angle Omega t = ``shaft_angle`` and ball spin angle omega_b t = ``spin_angle``: the same sums
    written directly with cosines (for the reference path and the tests)."""
    if not waviness.active:
        return np.zeros_like(theta)
    coeff, dd = components(waviness, n_balls)
    w = dd[bearing].copy()
    for (k, j), terms in ball_components(waviness, n_balls).items():
        if k == bearing:
            for p, c in terms.items():
                w[j] += abs(c) * np.cos(p * spin_angle + np.angle(c))
    for p, c in coeff[(bearing, 0)].items():
        w += abs(c) * np.cos(p * (theta - shaft_angle) + np.angle(c))
    for p, c in coeff[(bearing, 1)].items():
        w += abs(c) * np.cos(p * theta + np.angle(c))
    return w
