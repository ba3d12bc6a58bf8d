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
