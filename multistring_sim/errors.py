"""The package's error types: one place, so callers can catch them by kind."""


class MultistringError(Exception):
    """Base class of every error this package raises on purpose."""


class ConfigError(MultistringError, ValueError):
    """An invalid configuration or parameter: names the key, the value and what is allowed."""

    def __init__(self, key: str, value: object, allowed: str) -> None:
        self.key = key
        self.value = value
        self.allowed = allowed
        super().__init__(f'{key} = {value!r} is invalid: expected {allowed}')


class InputError(MultistringError, ValueError):
    """An input sample (message) that is rejected: non-finite, out of order, wrong frame."""


class BagError(MultistringError):
    """A bag that cannot be read or written: names the file and the problem."""


class DesignInfeasibleError(MultistringError, ValueError):
    """A design problem with no feasible answer: names the constraint and by how much."""
