"""Type stubs of the native module (crates/sesp-py). Use the wrappers in `sesp`."""

from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt

DEFAULT_TOLERANCE: float
__version__: str
RELAXERS: tuple[str, ...]

class NativeShape:
    @staticmethod
    def sesp(
        n: float,
        psi: float,
        thickness: float,
        m: float | None = None,
        aspect: float = 1.0,
        tolerance: float | None = None,
    ) -> NativeShape: ...
    @staticmethod
    def disk(radius: float) -> NativeShape: ...
    @staticmethod
    def rod(length: float, thickness: float) -> NativeShape: ...
    @staticmethod
    def polyline(
        vertices: npt.NDArray[np.float64], thickness: float, closed: bool
    ) -> NativeShape: ...
    @staticmethod
    def polyline_cost(
        vertices: npt.NDArray[np.float64], thickness: float, closed: bool
    ) -> float: ...
    @property
    def vertices(self) -> npt.NDArray[np.float64]: ...
    @property
    def thickness(self) -> float: ...
    @property
    def closed(self) -> bool: ...
    @property
    def round(self) -> bool: ...
    @property
    def area(self) -> float: ...
    @property
    def centroid(self) -> tuple[float, float]: ...
    @property
    def inertia(self) -> float: ...
    @property
    def arc_length(self) -> float: ...
    @property
    def bounding_radius(self) -> float: ...
    @property
    def params(self) -> dict[str, float | str]: ...
    def outline(self, max_step: float) -> list[npt.NDArray[np.float64]]: ...

def overlaps_many(
    a: NativeShape,
    poses_a: npt.NDArray[np.float64],
    b: NativeShape,
    poses_b: npt.NDArray[np.float64],
    box: tuple[float, float] | None = None,
) -> npt.NDArray[np.bool_]:
    """Matching rows, or one row of ``poses_a`` against every row of ``poses_b``."""

def distance_many(
    a: NativeShape,
    poses_a: npt.NDArray[np.float64],
    b: NativeShape,
    poses_b: npt.NDArray[np.float64],
    box: tuple[float, float] | None = None,
) -> npt.NDArray[np.float64]:
    """Matching rows, or one row of ``poses_a`` against every row of ``poses_b``."""

def patches(
    a: NativeShape,
    pose_a: tuple[float, float, float],
    b: NativeShape,
    pose_b: tuple[float, float, float],
    box: tuple[float, float] | None = None,
) -> dict[str, npt.NDArray[Any]]:
    """Elastic-foundation contact patches of two placed shapes, per unit stiffness."""

def contacts(
    a: NativeShape,
    pose_a: tuple[float, float, float],
    b: NativeShape,
    pose_b: tuple[float, float, float],
    box: tuple[float, float] | None = None,
) -> tuple[
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.int64],
]: ...
def num_threads() -> int: ...
def relaxer_for(relaxer: str, friction: float) -> str: ...
def available_memory() -> int | None: ...

MEMORY_SHARE: float

def pairwise(
    a: NativeShape,
    b: NativeShape,
    samples: int,
    seed: int = 0,
    half_width: float | None = None,
    keep: str = "allowed",
    sampler: str = "random",
    progress: Callable[[int, int, float], object] | None = None,
) -> dict[str, Any]: ...
def disperse(
    shapes: list[NativeShape],
    box: tuple[float, float],
    target_fraction: float | None = None,
    max_failures: int = 100_000,
    max_attempts: int | None = None,
    seed: int = 0,
    counts: list[int] | None = None,
    progress: Callable[[int, int, float], object] | None = None,
) -> dict[str, Any]: ...
def distance_histogram(
    poses: npt.NDArray[np.float64], box: tuple[float, float], r_max: float, bins: int
) -> npt.NDArray[np.uint64]: ...
def soda(
    poses: npt.NDArray[np.float64], box: tuple[float, float], r_max: float
) -> dict[str, npt.NDArray[Any]]: ...
def soda_maps(
    x: npt.NDArray[np.float64],
    y: npt.NDArray[np.float64],
    dtheta: npt.NDArray[np.float64],
    extent: list[float],
    nx: int,
    ny: int,
    radius: float,
) -> tuple[npt.NDArray[np.uint32], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def pebble_game(n_bodies: int, bars: npt.NDArray[np.int64], k: int, l: int) -> dict[str, Any]: ...
def pack(
    shapes: list[NativeShape],
    species: list[int],
    poses: npt.NDArray[np.float64],
    box: tuple[float, float],
    stiffness: float,
    tolerance: float,
    max_steps: int,
    max_move: float,
    rest_depth: float,
    relaxer: str,
    phi_step: float,
    precision: float,
    onset_pressure: float,
    rcp_overlap: float,
    phi_max: float,
    search_tolerance: float,
    dt_factor: float,
    stall_window: int,
    rigidity: bool = True,
    frame_every: float = 0.0,
    progress: Callable[[int, int, float], object] | None = None,
    resume_from: bytes | None = None,
    checkpoint: Callable[[bytes, int, float], object] | None = None,
    matrix_tol: float | None = None,
    friction: float = 0.0,
    until: str = "rcp",
    early_verdict: bool = False,
) -> dict[str, Any]: ...
def network_rigidity(
    disk: list[bool],
    pairs: npt.NDArray[np.int64],
    branch: npt.NDArray[np.float64],
    box: tuple[float, float],
    sliding: list[bool] | None = None,
    bars: list[int] | None = None,
) -> dict[str, Any]: ...
def network_rigidity_matrix(
    disk: list[bool],
    centres: npt.NDArray[np.float64],
    pairs: npt.NDArray[np.int64],
    branch: npt.NDArray[np.float64],
    point: npt.NDArray[np.float64],
    normal: npt.NDArray[np.float64],
    box: tuple[float, float],
    tol: float,
    sliding: list[bool] | None = None,
    bars: list[int] | None = None,
    second_point: npt.NDArray[np.float64] | None = None,
    second_normal: npt.NDArray[np.float64] | None = None,
) -> dict[str, Any]: ...
def wrapping(
    n_bodies: int,
    bars: npt.NDArray[np.int64],
    branch: npt.NDArray[np.float64],
    labels: npt.NDArray[np.int64],
    box: tuple[float, float],
) -> list[tuple[bool, bool]]: ...
