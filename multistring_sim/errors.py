"""The package's error types: one place, so callers can catch them by kind."""


class MultistringError(Exception):
    """Base class of every error this package raises on purpose."""


class ConfigError(MultistringError, ValueError):
    """An invalid configuration or parameter: names the key, the value and what is allowed."""

    def __init__(self, key: str, value: object, allowed: str) -> None:
        self.key = key
        self.value = value
        self.allowed = allowed
        shown = key if isinstance(key, str) and key.isprintable() else repr(key)  # a file's name may hold a newline
        super().__init__(f'{shown} = {value!r} is invalid: expected {allowed}')


class InputError(MultistringError, ValueError):
    """An input sample (message) that is rejected: non-finite, out of order, wrong frame."""


class BagError(MultistringError):
    """A bag that cannot be read or written: names the file and the problem."""


class DesignInfeasibleError(MultistringError, ValueError):
    """A design problem with no feasible answer: names the constraint and by how much."""


class SimulationError(MultistringError, ArithmeticError):
    """The physics cannot go on from a state (non-finite input or state, no consistent taut set,
    an event that cannot be resolved): names the time and the state.  The simulation is left at
    its last good state; ``Simulation.restart_from`` / ``reset_to_rest`` carry on from there."""

    def __init__(self, what: str, t_s: float, state: object = None) -> None:
        self.what = what
        self.t_s = t_s
        self.state = state
        where = f' (state {state!r})' if state is not None else ''
        super().__init__(f'simulation failed at t = {t_s!r} s: {what}{where}')
