"""Progress reporting for long runs: one policy for every method.

``progress`` arguments mean the same everywhere: ``None`` shows a bar when the run is
long (the caller says what long is), ``True``/``False`` force it, a callable receives
``(done, total)`` from the engine between batches of work. The engine itself calls
``(done, total, value)``, ``value`` being the method's running estimate (``label``
names it on the bar); ``total`` 0 means the end is not known in advance.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator

from .errors import ParameterError

Callback = Callable[[int, int, float], object]


@contextlib.contextmanager
def progress_callback(
    progress: object,
    total: int,
    long_run: bool,
    desc: str,
    unit: str,
    label: str = "",
) -> Iterator[Callback | None]:
    """The callback to hand the engine for ``progress`` (None when nothing watches)."""
    if callable(progress):
        user = progress

        def forward(done: int, total: int, _value: float) -> None:
            user(done, total)

        yield forward
        return
    if progress is None:
        progress = long_run
    if not isinstance(progress, bool):
        raise ParameterError(
            f"progress = {progress!r} must be None, True, False or a callable(done, total)"
        )
    if not progress:
        yield None
        return
    from tqdm.auto import tqdm

    bar = tqdm(total=total or None, desc=desc, unit=unit, unit_scale=True, dynamic_ncols=True)

    def update(done: int, _total: int, value: float) -> None:
        bar.update(done - bar.n)
        if label:
            bar.set_postfix_str(f"{label}={value:.5g}", refresh=False)

    try:
        yield update
    finally:
        bar.close()
