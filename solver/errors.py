"""Typed errors raised by the solver."""


class ParameterError(ValueError):
    """A parameter is outside its allowed range; the message names field, value and range."""


class UnknownNameError(KeyError):
    """A registry lookup with a name that is not registered; the message lists the known names."""

    def __str__(self) -> str:  # KeyError quotes its message; keep it readable
        return str(self.args[0]) if self.args else ""


class SimulationDiverged(RuntimeError):
    """The integration produced a non-finite state or a runaway displacement.

    Attributes
    ----------
    time : float
        Simulated time [s] at which the divergence was detected.
    reason : str
        ``"non-finite state"`` or ``"runaway displacement"``.
    """

    def __init__(self, time: float, reason: str, limit: float):
        self.time = time
        self.reason = reason
        self.limit = limit
        super().__init__(
            f"simulation diverged at t = {time:.6g} s: {reason} "
            f"(displacement limit {limit:.3g} m / rad); try a smaller dt"
        )


class EquilibriumError(RuntimeError):
    """The quasi-static solver did not converge."""
