"""sesp: packings and dispersions of superellipse sector particles.

A Rust engine (``sesp._sesp``) behind a Python API. Start with :class:`Shape`, then
:func:`overlaps`, :func:`distance` and :func:`contacts`; :func:`pairwise` for the
excluded area and the allowed pair configurations.
"""

from . import errors
from ._sesp import __version__, num_threads
from .errors import BoxTooSmallError, InternalError, ParameterError, SespError
from .overlap import Contacts, contacts, distance, overlaps
from .pairwise import PairResult, pairwise
from .shape import DEFAULT_TOLERANCE, Shape

__all__ = [
    "DEFAULT_TOLERANCE",
    "BoxTooSmallError",
    "Contacts",
    "InternalError",
    "PairResult",
    "ParameterError",
    "SespError",
    "Shape",
    "__version__",
    "contacts",
    "distance",
    "errors",
    "num_threads",
    "overlaps",
    "pairwise",
]
