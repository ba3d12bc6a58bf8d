"""The sesp exception hierarchy.

Every error sesp raises on bad input is a :class:`ParameterError`, which is also a
:class:`ValueError`; its message names the parameter and the allowed range.
"""


class SespError(Exception):
    """Base class of every sesp error."""


class ParameterError(SespError, ValueError):
    """A parameter is outside its allowed range (the message says which and why)."""


class BoxTooSmallError(ParameterError):
    """A periodic box cannot hold a pair under the minimum-image convention."""


class InternalError(SespError, RuntimeError):
    """The engine failed unexpectedly; this is a bug, please report it."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C stopped a method that keeps what it finished; ``partial`` holds it (e.g. the
    :class:`~sesp.Configuration` placed so far). A ``KeyboardInterrupt``, so a bare
    Ctrl-C still ends a script."""

    def __init__(self, message: str, partial: object = None):
        super().__init__(message)
        self.partial = partial
