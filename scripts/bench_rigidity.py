"""Times sesp.rigidity.pebble_game against a straightforward pure-Python (3, 3) pebble
game on the same random geometric contact graphs (1-3 bars per contact, bars in random
order), in the same run, and shows sesp's scaling with N up to 1e5 bodies.

    python scripts/bench_rigidity.py
"""

from __future__ import annotations

import math
import platform
import time

import numpy as np
from scipy.spatial import cKDTree

import sesp


def contact_graph(n: int, z: float, rng) -> np.ndarray:
    """Bodies at random in a periodic square at unit density, contacts within the
    radius giving mean degree z, 1-3 bars per contact, shuffled."""
    side = math.sqrt(n)
    tree = cKDTree(rng.uniform(0, side, (n, 2)), boxsize=side)
    pairs = tree.query_pairs(math.sqrt(z / math.pi), output_type="ndarray")
    bars = np.repeat(pairs, rng.integers(1, 4, len(pairs)), axis=0)
    return bars[rng.permutation(len(bars))]


def python_pebble_game(n: int, bars: np.ndarray, k: int = 3, l: int = 3) -> int:  # noqa: E741
    """The textbook game: DFS for a free pebble, path reversal; returns the number of
    independent bars."""
    pebbles = [k] * n
    out: list[list[int]] = [[] for _ in range(n)]

    def fetch(s: int, u: int, v: int) -> bool:
        seen = {u, v, s}
        parent = {}
        stack = [s]
        while stack:
            x = stack.pop()
            for y in out[x]:
                if y in seen:
                    continue
                seen.add(y)
                parent[y] = x
                if pebbles[y] > 0:
                    pebbles[y] -= 1
                    while y != s:
                        x = parent[y]
                        out[x].remove(y)
                        out[y].append(x)
                        y = x
                    pebbles[s] += 1
                    return True
                stack.append(y)
        return False

    independent = 0
    for u, v in bars.tolist():
        while pebbles[u] + pebbles[v] < l + 1:
            if not (fetch(u, u, v) or fetch(v, u, v)):
                break
        else:
            if pebbles[u] > 0:
                pebbles[u] -= 1
                out[u].append(v)
            else:
                pebbles[v] -= 1
                out[v].append(u)
            independent += 1
    return independent


def best(fn, repeat=3):
    t = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        t = min(t, time.perf_counter() - t0)
    return t


def main() -> None:
    rng = np.random.default_rng(1)
    print(
        f"# rigidity benchmark, {platform.processor() or platform.machine()}, "
        f"sesp {sesp.__version__} (one thread: the game is serial)\n"
    )
    print(
        "| bodies | mean degree | bars | sesp (ms) | pure Python (ms) | ratio | "
        "independent (sesp = Python) | largest cluster |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for n, z in ((500, 9.0), (1000, 9.0), (2000, 6.0), (2000, 9.0)):
        bars = contact_graph(n, z, rng)
        t_s = best(lambda bars=bars, n=n: sesp.rigidity.pebble_game(n, bars))
        r = sesp.rigidity.pebble_game(n, bars)
        t0 = time.perf_counter()
        ind_py = python_pebble_game(n, bars)
        t_p = time.perf_counter() - t0
        ok = int(r.independent.sum()) == ind_py
        print(
            f"| {n} | {z:g} | {len(bars)} | {t_s * 1e3:.2f} | {t_p * 1e3:.0f} | "
            f"{t_p / t_s:.0f}x | {ok} | {r.largest_cluster_fraction():.3f} |"
        )
    print("\n## sesp alone: scaling with N\n")
    print("| bodies | mean degree | bars | ms | µs per bar | largest cluster |")
    print("|---|---|---|---|---|---|")
    for n in (1000, 5000, 20000, 100000):
        for z in (6.0, 9.0):
            bars = contact_graph(n, z, rng)
            t = best(lambda bars=bars, n=n: sesp.rigidity.pebble_game(n, bars), repeat=2)
            r = sesp.rigidity.pebble_game(n, bars)
            print(
                f"| {n} | {z:g} | {len(bars)} | {t * 1e3:.1f} | {t / len(bars) * 1e6:.2f} | "
                f"{r.largest_cluster_fraction():.3f} |"
            )


if __name__ == "__main__":
    main()
