"""The two-plane model against a 3-D rigid-body engine (issue #24): MuJoCo's box on a plane
with an elliptic friction cone (tests/mujoco_box.py) and the monitor's object with a
footprint depth, on the same translating deck.

A grid of footprints (B/H, D/H; H 2 m, mu 0.8 so rocking leads), excitation directions
(0, 30, 45, 90 deg from the object's x axis) and amplitudes (multiples of the along plane's
rocking threshold B/H g), harmonic (1 Hz, 6 s), irregular (a translating deck with a
peaked spectrum, 20 s, tests/mujoco_box.irregular_deck: not the project's sea model) and the
project's sea states (Hs 2.5 and 4 m, Tp 10 s, headings 0, 45 and 90 deg, 30 s: the specific
force, tilt included, as MuJoCo's gravity). Per
cell: the overturn verdicts of both, whether the monitor flagged its state as outside the
planar model (corner rocking, lift-off, a stall), and the rocking onsets (|theta| passing
1e-3 rad in the plane that tilts more). Then slides of a squat box (B = D = 2 m, H 1 m,
mu 0.3: it never rocks) under three excitations (straight at 30 deg, a turning one, two
tones in x and y): the largest difference of the slide vectors over the run against the
largest slide.

Prints the cells that disagree or whose onsets differ by more than 2 ms, the agreement
(overall, and among cells not flagged), the onsets' largest difference, the slides', the
wall time of each engine, and writes a PNG of the verdict grid.

``python bench/bench_mujoco_check.py [out.png]``
"""

from __future__ import annotations

import math
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from rocking_monitor.core import layout as lay  # noqa: E402
from tests.mujoco_box import (  # noqa: E402
    G,
    box_on_deck,
    compare,
    irregular_deck,
    monitor_on_deck,
)

HEIGHT, MU = 2.0, 0.8
FOOTPRINTS = ((0.25, 0.25), (0.25, 0.5), (0.25, 1.0), (0.5, 1.0))  # (B/H, D/H)
DIRECTIONS_DEG = (0.0, 30.0, 45.0, 90.0)
HARMONIC_LEVELS = (0.9, 1.3, 1.8, 2.5)   # x the along plane's threshold B/H g
IRREGULAR_LEVELS = (0.35, 0.5, 0.7)      # standard deviation, x B/H g
SEA_HS = (2.5, 4.0)                      # [m] the project's sea states (Tp 10 s)
RATE = 1000.0


def cells():
    """Every cell: (kind, B/H, D/H, direction [deg], level, t, acc)."""
    for bh, dh in FOOTPRINTS:
        for deg in DIRECTIONS_DEG:
            c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
            t = np.arange(0.0, 6.0, 1.0 / RATE)
            for level in HARMONIC_LEVELS:
                a = level * bh * G * np.sin(2 * np.pi * 1.0 * t)
                yield 'harmonic', bh, dh, deg, level, t, np.stack([a * c, a * s, 0 * a], 1)
            t = np.arange(0.0, 20.0, 1.0 / RATE)
            for k, level in enumerate(IRREGULAR_LEVELS):
                yield ('irregular', bh, dh, deg, level, t,
                       irregular_deck(t, level * bh * G, math.radians(deg), seed=11 + k))
            if deg == 30.0:
                continue  # the sea states' headings are 0, 45 and 90 deg
            for hs in SEA_HS:
                yield ('sea', bh, dh, deg, hs, *_sea(hs, deg))


def _sea(hs: float, heading_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """30 s of the project's sea state (JONSWAP through its vessel, the IMU 2 m above the
    roll centre) as the deck's specific force less gravity: MuJoCo's gravity is then minus
    the specific force, tilt included, which is what the monitor reads (its deck rotation
    off: the rotational terms are left out in both)."""
    from rocking_monitor.analysis.seastate import SeaState, deck_motion
    deck = deck_motion(SeaState(hs=hs, tp=10.0, heading=math.radians(heading_deg), seed=5,
                                imu_position=(0.0, 0.0, 2.0)), 30.0, RATE)
    return deck.t, deck.f - np.array([0.0, 0.0, G])


def slides():
    """The squat box's slides: the largest |slide difference| / largest |slide| per run."""
    t = np.arange(0.0, 4.0, 1.0 / RATE)
    runs = {
        'straight 30 deg': np.stack([0.5 * G * math.cos(0.52) * np.sin(2 * np.pi * t),
                                     0.5 * G * math.sin(0.52) * np.sin(2 * np.pi * t), 0 * t], 1),
        'turning': np.stack([0.5 * G * np.cos(np.pi * t), 0.5 * G * np.sin(np.pi * t), 0 * t], 1),
        'two tones': np.stack([0.45 * G * np.sin(2 * np.pi * 0.7 * t),
                               0.4 * G * np.sin(2 * np.pi * 1.1 * t + 1.0),
                               0.1 * G * np.sin(2 * np.pi * 0.5 * t)], 1)}
    out = {}
    for name, acc in runs.items():
        rows = monitor_on_deck(2.0, 2.0, 1.0, 0.3, t, acc)
        box = box_on_deck(2.0, 2.0, 1.0, 0.3, t, acc)
        ours = rows[:, [lay.STATUS_NET_SLIDE, lay.STATUS_NET_SLIDE_ACROSS]]
        out[name] = (float(np.hypot(*(ours - box.slide).T).max() /
                           np.hypot(*box.slide.T).max()), float(np.hypot(*box.slide.T).max()))
    return out


def main() -> None:
    png = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else 'mujoco_check.png')
    start = time.perf_counter()
    results = []
    for n, (kind, bh, dh, deg, level, t, acc) in enumerate(cells()):
        v = compare(bh * HEIGHT, dh * HEIGHT, HEIGHT, MU, t, acc)
        results.append((kind, bh, dh, deg, level, v))
        print(f'\r{n + 1} cells', end='', file=sys.stderr, flush=True)
    print(file=sys.stderr)
    wall = time.perf_counter() - start
    agree = [r[-1].agree for r in results]
    plain = [r[-1].agree for r in results if not r[-1].flagged]
    onsets = [abs(r[-1].onset - r[-1].onset_3d) * 1e3 for r in results
              if math.isfinite(r[-1].onset) and math.isfinite(r[-1].onset_3d)]
    plain_onsets = [abs(r[-1].onset - r[-1].onset_3d) * 1e3 for r in results
                    if not r[-1].flagged and math.isfinite(r[-1].onset + r[-1].onset_3d)]
    print('kind       B/H   D/H  dir  level  monitor  MuJoCo  flagged  onset diff [ms]')
    for kind, bh, dh, deg, level, v in results:
        diff = abs(v.onset - v.onset_3d) * 1e3
        if not v.agree or diff > 2.0 or math.isfinite(v.onset) != math.isfinite(v.onset_3d):
            print(f'{kind:9s} {bh:5.2f} {dh:5.2f} {deg:4.0f} {level:6.2f}  {v.overturned!s:7s} '
                  f'{v.overturned_3d!s:7s} {v.flagged!s:7s}  {diff:.3f}')
    flagged_off = sum(1 for r in results if not r[-1].agree and r[-1].flagged)
    print(f'cells {len(results)}: verdicts agree in {sum(agree)} ({100 * np.mean(agree):.1f} '
          f'%); among the {len(plain)} not flagged, {sum(plain)} '
          f'({100 * np.mean(plain):.1f} %)')
    print(f'disagreements in flagged cells: {flagged_off}, in cells not flagged: '
          f'{len(plain) - sum(plain)}')
    print(f'rocking onsets, both rocked ({len(onsets)} cells): largest difference '
          f'{max(onsets):.3f} ms, not flagged {max(plain_onsets):.3f} ms, median '
          f'{float(np.median(onsets)):.3f} ms')
    print(f'cells where only one model rocked: '
          f'{sum(math.isfinite(r[-1].onset) != math.isfinite(r[-1].onset_3d) for r in results)}')
    for name, (err, peak) in slides().items():
        print(f'slide {name}: largest vector difference {100 * err:.2f} % of the largest slide '
              f'({peak:.3f} m)')
    print(f'wall {wall:.1f} s for the grid (both engines)')
    _plot(results, png)
    print(f'wrote {png}')


def _plot(results, png: pathlib.Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8), sharey=False,
                             gridspec_kw={'width_ratios': [4, 3, 2]})
    for ax, kind in zip(axes, ('harmonic', 'irregular', 'sea')):
        rows = [r for r in results if r[0] == kind]
        labels = sorted({(r[1], r[2], r[3]) for r in rows})
        levels = sorted({r[4] for r in rows})
        for y, lab in enumerate(labels):
            for x, level in enumerate(levels):
                v = next(r[-1] for r in rows if (r[1], r[2], r[3]) == lab and r[4] == level)
                colour = ('tab:red' if v.overturned_3d else 'tab:green') if v.agree else 'black'
                ax.scatter(x, y, s=90, c=colour, marker='s' if not v.flagged else 'D')
        ax.set_xticks(range(len(levels)), [f'{lv:g}' for lv in levels])
        ax.set_yticks(range(len(labels)), [f'B/H {a:g} D/H {b:g} {d:.0f} deg'
                                           for a, b, d in labels], fontsize=7)
        ax.set_xlabel({'harmonic': 'amplitude / (B/H g)', 'irregular': 'std / (B/H g)',
                       'sea': 'Hs [m] (heading = direction)'}[kind])
        ax.set_title(kind, fontsize=10)
    fig.suptitle('Overturn verdicts, the monitor (two planes) against MuJoCo (3-D box): red '
                 'both overturn, green neither, black they disagree; diamond: the monitor '
                 'flagged the cell', fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=110)


if __name__ == '__main__':
    main()
