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


def rigid_clusters(conf, analysis, ax=None, title: str | None = None):
    """The rigid clusters of a packing frame: the largest cluster red, the next ones in
    muted colours, bodies in no cluster light grey, rattlers white. ``analysis`` is
    :func:`sesp.rigidity.analyse` of ``conf`` (either method)."""
    import matplotlib.pyplot as plt

    body = np.asarray(analysis.game.body_cluster)
    rattler = np.asarray(analysis.rattler)
    if len(body) != conf.n:
        raise ParameterError(
            f"analysis has {len(body)} bodies but the configuration {conf.n}: "
            "analyse this configuration"
        )
    muted = plt.cm.Pastel1
    colours = [
        "white" if r else "lightgrey" if c < 0 else "tab:red" if c == 0 else muted(c % 9)
        for c, r in zip(body, rattler, strict=True)
    ]
    ax = conf.plot(ax=ax, color_by=colours)
    from .rigidity import MatrixResult

    kind = "matrix" if isinstance(analysis.game, MatrixResult) else "pebble game"
    spans = " (spans)" if any(analysis.spans) else ""
    ax.set_title(
        title
        or f"{kind}: largest cluster {analysis.largest_cluster_fraction():.0%}{spans}, "
        f"φ = {conf.packing_fraction:.3f}"
    )
    return ax


def force_network(conf, contacts: pl.DataFrame, ax=None, title: str | None = None):
    """The contact forces of a packing frame as force chains: for every contact a line
    from each body's centroid to its centre of pressure, its width proportional to the
    contact's force (relative to the mean), over the particles in light grey. With
    friction (a ``sliding`` column, :func:`sesp.pack` ``friction > 0``) the contacts
    that slide at the Coulomb limit are red. ``contacts`` is ``run.contacts[label]``
    of the same frame."""
    from matplotlib.collections import LineCollection

    need = {"i", "j", "x", "y", "depth", "bx", "by"}
    if not need <= set(contacts.columns):
        raise ParameterError(
            f"contacts lacks columns {sorted(need - set(contacts.columns))}: pass "
            "PackingRun.contacts[label]"
        )
    ax = conf.plot(ax=ax, color_by=["#e4e4e4"] * conf.n)
    if contacts.height == 0:
        return ax
    poses = conf.poses
    cent = np.array([s.centroid for s in conf.shapes])[conf.species]
    cos, sin = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    # each body's centroid in the lab frame (the pose places the curve's centre)
    c_lab = poses[:, :2] + np.stack(
        [cos * cent[:, 0] - sin * cent[:, 1], sin * cent[:, 0] + cos * cent[:, 1]], axis=1
    )
    i = contacts["i"].to_numpy()
    j = contacts["j"].to_numpy()
    point = contacts.select("x", "y").to_numpy()
    branch = contacts.select("bx", "by").to_numpy()
    # j's centroid at its image next to i: i's origin + branch + (j's centroid - origin)
    cj = poses[i, :2] + branch + (c_lab[j] - poses[j, :2])
    force = (
        np.hypot(contacts["fx"].to_numpy(), contacts["fy"].to_numpy())
        if "fx" in contacts.columns
        else contacts["depth"].to_numpy() ** 1.5  # a table without forces: Hertz
    )  # widths are relative
    width = 2.5 * force / force.mean()
    slides = (
        contacts["sliding"].to_numpy()
        if "sliding" in contacts.columns
        else np.zeros(len(i), dtype=bool)
    )
    lx, ly = conf.box
    segs, widths, colours = [], [], []
    for shift in [(dx, dy) for dx in (-lx, 0, lx) for dy in (-ly, 0, ly)]:
        off = np.array(shift)
        for a, b in ((c_lab[i], point), (point, cj)):
            segs.extend(np.stack([a + off, b + off], axis=1))
            widths.extend(width)
            colours.extend(np.where(slides, "tab:red", "black"))
    ax.add_collection(LineCollection(segs, linewidths=widths, colors=colours, zorder=3))
    ax.set_xlim(0, lx)
    ax.set_ylim(0, ly)
    sliding = f", {slides.mean():.0%} sliding" if "sliding" in contacts.columns else ""
    ax.set_title(title or f"φ = {conf.packing_fraction:.3f}: {len(i)} contacts{sliding}")
    return ax


def pair_placements(result, count: int = 12, ax=None, seed: int = 0):
    """The pairwise method as a picture: the fixed particle (black) and ``count`` of the
    allowed placements of the second (true outlines coloured by Δθ), drawn at random
    from a :class:`~sesp.PairResult` kept with ``keep="allowed"`` or ``"all"``."""
    import matplotlib.pyplot as plt

    if result.table is None:
        raise ParameterError("result was run with keep='none': no placements to draw")
    ax = _axes(ax, (4.5, 4.5))
    t = result.table.filter(~pl.col("overlap"))
    if len(t) == 0:
        raise ParameterError("result has no allowed placement to draw")
    rng = np.random.default_rng(seed)
    reach = result.reach
    near = t.filter(pl.col("x") ** 2 + pl.col("y") ** 2 < (0.8 * reach) ** 2)
    pick = near if len(near) >= count else t
    rows = rng.choice(len(pick), size=min(count, len(pick)), replace=False)
    cmap = plt.get_cmap("twilight")
    for k in rows:
        x, y, d = (float(pick[c][int(k)]) for c in ("x", "y", "dtheta"))
        result.other.plot(
            ax,
            pose=(x, y, d),
            facecolor=cmap(d / (2 * math.pi)),
            edgecolor="black",
            linewidth=0.3,
            alpha=0.85,
        )
    _reference(ax, result.shape)
    ax.set_xlim(-reach, reach)
    ax.set_ylim(-reach, reach)
    ax.set_aspect("equal")
    ax.set_xlabel("x / curve half-width")
    ax.set_ylabel("y / curve half-width")
    ax.set_title(f"pairwise: {len(rows)} allowed placements", fontsize=9)
    return ax


def rcm(tables, labels=None, ax=None, column: str = "z"):
    """z against ρ·⟨A_ex⟩ from :func:`sesp.analysis.rcm` tables (one or a list), with the
    Random Contact Model line z = ρ·⟨A_ex⟩; RLP hollow squares (the pressure onset
    where no rigid cluster spanned), RCP filled circles."""
    ax = _axes(ax)
    if isinstance(tables, pl.DataFrame):
        tables = [tables]
    labels = labels or [None] * len(tables)
    top = 0.0
    for t, lab in zip(tables, labels, strict=True):
        if column not in t.columns:
            raise ParameterError(f"column = {column!r} must be one of 'z', 'z_nonrattler'")
        xs, zs = t["rho_aex"].to_numpy(), t[column].to_numpy()
        (line,) = ax.plot(xs, zs, ".-", lw=0.8, ms=3, label=lab)
        c = line.get_color()
        rlp = t.filter(pl.col("is_rlp")) if t["is_rlp"].any() else t.filter(pl.col("is_onset"))
        ax.plot(rlp["rho_aex"], rlp[column], "s", mfc="none", mec=c, ms=8)
        rcp = t.filter(pl.col("is_rcp"))
        ax.plot(rcp["rho_aex"], rcp[column], "o", color=c, ms=7)
        top = max(top, float(xs.max()))
    ax.plot([0, top], [0, top], color="grey", lw=0.8, ls="--", label="RCM: z = ρ·A_ex")
    ax.set_xlabel("ρ · A_ex")
    ax.set_ylabel("z (contacts per particle)" if column == "z" else "z without rattlers")
    ax.set_xlim(0, None)
    ax.set_ylim(0, None)
    ax.legend(fontsize=8)
    return ax


def critical_fractions(table: pl.DataFrame, ax=None, shapes: bool = True):
    """φ_RLP (open squares; the pressure onset, open triangles, where no rigid cluster
    spanned) and φ_RCP (filled circles) against n from
    :func:`sesp.analysis.critical_fractions`, one colour per aperture (viridis: purple
    ψ = 0 → light green ψ → 2π), with an inset row of the closed shapes of each n
    along the bottom of the axes."""
    import matplotlib.pyplot as plt

    ax = _axes(ax, size=(6.0, 4.8))
    cmap = plt.get_cmap("viridis")
    for psi in sorted(set(table["psi"].to_list())):
        t = table.filter(pl.col("psi") == psi).sort("n")
        c = cmap(0.9 * psi / (2 * math.pi))
        n = t["n"].to_numpy()
        lab = f"ψ = {psi / math.pi:.2g}π"
        ax.errorbar(n, t["rcp"], yerr=t["rcp_stderr"].fill_nan(0), fmt="o-", color=c, label=lab)
        rlp = t["rlp"].to_numpy()
        ok = np.isfinite(rlp)
        ax.errorbar(
            n[ok],
            rlp[ok],
            yerr=t["rlp_stderr"].fill_nan(0).to_numpy()[ok],
            fmt="s--",
            mfc="none",
            color=c,
        )
        onset = t["onset"].to_numpy()
        ax.plot(n[~ok], onset[~ok], "^", mfc="none", color=c)
    ax.set_xscale("log")
    ticks = sorted(set(table["n"].to_list()))
    ax.set_xticks(ticks, [f"{v:g}" for v in ticks])
    ax.minorticks_off()
    ax.set_xlabel("SeSP exponent n")
    ax.set_ylabel("packing fraction")
    ax.legend(fontsize=7, title="RLP □ (onset △), RCP ●", title_fontsize=7)
    if shapes:
        ns = sorted(set(table["n"].to_list()))
        lo, hi = ax.get_ylim()
        ax.set_ylim(lo - 0.3 * (hi - lo), hi)  # room for the shapes
        row = ax.inset_axes([0.0, 0.0, 1.0, 0.2])
        t = float(table["thickness"][0])
        for k, n in enumerate(ns):
            s = Shape.sesp(n, 0.0, thickness=t, tolerance=1e-3)
            s.plot(row, pose=(2.6 * k, 0.0, 0.0), facecolor="black", edgecolor="black", lw=0.3)
        row.set_aspect("equal")
        row.set_axis_off()
        row.set_xlim(-1.4 - 2.6, 2.6 * len(ns) + 1.4)
        row.set_ylim(-1.3, 1.3)
    return ax
