"""Figures of the paper: g(r), SODA plots, decomposed SODA maps, configurations.

Every function takes an optional matplotlib ``Axes`` (or a figure for multi-panel
plots), draws on it, and returns it. Lengths are in units of the curve's half-width.
"""

from __future__ import annotations

import math

import numpy as np
import polars as pl

from .analysis import SodaMap
from .errors import ParameterError
from .shape import Shape


def _axes(ax, size=(4.5, 4.0)):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=size, constrained_layout=True)
    return ax


def gofr(tables, labels=None, ax=None, errorbars: bool = True):
    """g(r) curves from :func:`sesp.analysis.gofr` tables (one or a list), one line each."""
    ax = _axes(ax)
    if isinstance(tables, pl.DataFrame):
        tables = [tables]
    labels = labels or [None] * len(tables)
    for t, lab in zip(tables, labels, strict=True):
        r, g = t["r"].to_numpy(), t["g"].to_numpy()
        (line,) = ax.plot(r, g, label=lab, lw=1.2)
        err = t["stderr"].to_numpy()
        if errorbars and np.isfinite(err).any():
            ax.fill_between(r, g - err, g + err, color=line.get_color(), alpha=0.25, lw=0)
    ax.axhline(1.0, color="grey", lw=0.6, ls="--")
    ax.set_xlabel("r / curve half-width")
    ax.set_ylabel("g(r)")
    ax.set_xlim(0, None)
    ax.set_ylim(0, None)
    if any(labels):
        ax.legend(fontsize=8)
    return ax


def _reference(ax, shape: Shape | None):
    if shape is not None:
        shape.plot(ax, facecolor="black", edgecolor="black", linewidth=0.3, zorder=3)


def soda(table: pl.DataFrame, shape: Shape | None = None, ax=None, size: float = 1.0, extent=None):
    """SODA plot: a dot at each neighbour's origin in the reference particle's frame,
    coloured by dtheta with a cyclic colormap; ``shape`` draws the reference particle
    at the centre."""
    ax = _axes(ax, (5.2, 4.4))
    sc = ax.scatter(
        table["x"].to_numpy(),
        table["y"].to_numpy(),
        c=table["dtheta"].to_numpy(),
        s=size,
        cmap="twilight",
        vmin=0,
        vmax=2 * math.pi,
        linewidths=0,
        rasterized=True,
    )
    _reference(ax, shape)
    cb = ax.figure.colorbar(
        sc, ax=ax, ticks=[0, math.pi / 2, math.pi, 3 * math.pi / 2, 2 * math.pi]
    )
    cb.ax.set_yticklabels(["0", "π/2", "π", "3π/2", "2π"])
    cb.set_label("Δθ")
    ax.set_aspect("equal")
    if extent is not None:
        ax.set_xlim(extent[0], extent[1])
        ax.set_ylim(extent[2], extent[3])
    ax.set_xlabel("x / curve half-width")
    ax.set_ylabel("y / curve half-width")
    return ax


def decomposed_soda(orientation: SodaMap, density: SodaMap, shape: Shape | None = None, fig=None):
    """The decomposed SODA: the orientation map (hue = circular mean of Δθ,
    saturation = agreement of the neighbours, see :mod:`sesp.analysis`) beside the
    density map (n / n_mean with a colour bar). Returns the figure."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import hsv_to_rgb

    if orientation.kind != "orientation" or density.kind != "density":
        raise ParameterError("give orientation_map(...) then density_map(...)")
    if fig is None:
        fig = plt.figure(figsize=(10, 4.4), constrained_layout=True)
    ax1, ax2 = fig.subplots(1, 2)
    hsv = np.stack(
        [
            orientation.values / (2 * math.pi),
            orientation.saturation,
            np.ones_like(orientation.values),
        ],
        axis=-1,
    )
    ax1.imshow(hsv_to_rgb(hsv), origin="lower", extent=orientation.extent, interpolation="nearest")
    _reference(ax1, shape)
    ax1.set_title("orientation map (hue: mean Δθ, saturation: agreement)", fontsize=9)
    im = ax2.imshow(
        density.values, origin="lower", extent=density.extent, cmap="gray", interpolation="nearest"
    )
    _reference(ax2, shape)
    fig.colorbar(im, ax=ax2, label="n / n_mean")
    ax2.set_title("density map", fontsize=9)
    for ax in (ax1, ax2):
        ax.set_xlabel("x / curve half-width")
        ax.set_ylabel("y / curve half-width")
        ax.set_xlim(orientation.extent[0], orientation.extent[1])
        ax.set_ylim(orientation.extent[2], orientation.extent[3])
    return fig


def configuration(conf, ax=None, **kwargs):
    """A configuration drawn as true outlines with periodic images (see
    :meth:`sesp.Configuration.plot`)."""
    return conf.plot(ax=ax, **kwargs)
