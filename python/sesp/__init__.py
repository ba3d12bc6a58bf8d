"""sesp: packings and dispersions of superellipse sector particles.

A Rust engine (``sesp._sesp``) behind a Python API. Start with :class:`Shape`, then
:func:`overlaps`, :func:`distance`, :func:`contacts` and :func:`contact_forces`;
:func:`pairwise` for the
excluded area and the allowed pair configurations; :func:`disperse` for random
sequential addition, which returns a :class:`Configuration`; :mod:`sesp.analysis`
(g(r), SODA tables and maps) and :mod:`sesp.plot` for the paper's figures;
:class:`Scene` and :func:`run` declare a simulation and compute only what it asks for,
:func:`study` runs the paper's whole study.
"""

from . import analysis, errors, exchange, plot, rigidity
from ._sesp import __version__, num_threads
from .configuration import Configuration
from .dispersion import disperse
from .errors import BoxTooSmallError, InternalError, Interrupted, ParameterError, SespError
from .overlap import Contacts, contact_forces, contacts, distance, overlaps
from .packing import PackingRun, pack
from .pairwise import PairResult, pairwise
from .scene import Scene, SceneResult, run
from .shape import DEFAULT_TOLERANCE, Shape
from .study import load, study

__all__ = [
    "DEFAULT_TOLERANCE",
    "BoxTooSmallError",
    "Configuration",
    "Contacts",
    "InternalError",
    "Interrupted",
    "PackingRun",
    "PairResult",
    "Scene",
    "SceneResult",
    "ParameterError",
    "SespError",
    "Shape",
    "__version__",
    "analysis",
    "exchange",
    "load",
    "contact_forces",
    "contacts",
    "disperse",
    "distance",
    "errors",
    "num_threads",
    "overlaps",
    "pack",
    "plot",
    "rigidity",
    "pairwise",
    "run",
    "study",
]
