"""The study's plots (matplotlib). Script-only: scripts/study.py imports this module, the extension never does
(matplotlib is not bundled with it; blender_tests/test_architecture.py checks that nothing in addon/ imports it).

Every scene's plot has the same look: one colour (a colour-blind-safe palette) and marker per row across all
scenes, the same axis ranges, log axes whose ticks are the spp actually measured and plain seconds. The line is
the expected RMSE (root of the mean MSE over seeds: errors.json), the band its 95 % interval from the
seed-to-seed spread, the legend names each row's mode and route and its fitted slope with its interval, and
dotted grey lines are the published rates (Pilleboue et al. 2015) where one exists. Times are the median over
the timed seeds of each cell (a discarded warm-up, then the median of repeats)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..figures.palette import PALETTE
from ..figures.palette import hex as palette_hex
from .sweep import CYCLES_ROWS, NATIVE, StudyRecord, StudySummary, error_rows

_MARKERS = "osD^v<>pPXh*"
# The figures' one palette (Okabe & Ito): black is Cycles' own rows', the other seven are ours.
_OURS = tuple(palette_hex(i) for i, c in enumerate(PALETTE) if c != (0, 0, 0))


def _style(methods: list[str]) -> dict[str, dict]:
    """One fixed style per row, the same in every scene's plot; past the palette, dash-dot lines tell rows apart."""
    ours = [m for m in methods if m.partition(":")[0] not in CYCLES_ROWS]
    colours = _OURS
    styles = {}
    for i, name in enumerate(ours):
        styles[name] = {"color": colours[i % len(colours)], "marker": _MARKERS[i % len(_MARKERS)], "linewidth": 1.6,
                        "linestyle": "-" if i < len(colours) else "-."}
    for name in methods:
        if name not in styles:
            dashed = "--" if name.startswith(NATIVE) else ":"
            styles[name] = {"color": "black", "marker": "o", "linestyle": dashed, "linewidth": 2.0}
    return styles


def _seconds(x, _pos=None) -> str:
    return f"{x:g}"


def write_plots(records: list[StudyRecord], out: Path, summary: StudySummary | None = None) -> None:
    """plot_<scene>.png: expected error against spp and against seconds, one line per row, its interval a band."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FixedLocator, FuncFormatter, LogLocator, NullFormatter

    rows = summary.errors if summary is not None and summary.errors else error_rows(records)
    slopes = {(s.scene, s.method): s for s in (summary.slopes if summary is not None else [])}
    methods = sorted({r.method for r in rows})
    styles = _style(methods)
    spp_ticks = sorted({r.spp for r in rows})
    lows = [r.rmse_ci95[0] if r.rmse_ci95 else r.rmse for r in rows]
    highs = [r.rmse_ci95[1] if r.rmse_ci95 else r.rmse for r in rows]
    err = np.array([v for v in lows + highs if v > 0], float)
    secs = np.array([r.time_total for r in rows], float)
    err_lim = (err.min() / 1.5, err.max() * 1.5) if err.size else (1e-4, 1)
    sec_lim = (max(secs[secs > 0].min(), 1e-6) / 1.5, secs.max() * 1.5) if (secs > 0).any() else (1e-3, 1)
    repeats = sorted({r.time_repeats for r in records if r.timed is not False} or {1})
    how = (f"median of {repeats[-1]} timed renders after a warm-up, timed seeds" if repeats[-1] > 1
           else "one timed render per point")
    for scene in sorted({r.scene for r in rows}):
        mine_all = [r for r in rows if r.scene == scene]
        fig, axes = plt.subplots(1, 2, figsize=(12.5, 5.0))
        seeds = sorted({r.seeds for r in mine_all})
        for name in [m for m in methods if any(r.method == m for r in mine_all)]:
            mine = sorted((r for r in mine_all if r.method == name), key=lambda r: r.spp)
            spps = np.array([r.spp for r in mine])
            e = np.array([r.rmse for r in mine])
            lo = np.array([r.rmse_ci95[0] if r.rmse_ci95 else r.rmse for r in mine])
            hi = np.array([r.rmse_ci95[1] if r.rmse_ci95 else r.rmse for r in mine])
            t = np.array([r.time_total for r in mine])
            st = styles[name]
            fit = slopes.get((scene, name))
            label = f"{name} ({mine[0].mode}, {mine[0].route})"
            if fit is not None:
                label += f"  slope {fit.slope:.2f} [{fit.ci95[0]:.2f}, {fit.ci95[1]:.2f}]"
            axes[0].plot(spps, e, label=label, markersize=4, **st)
            axes[1].plot(t, e, label=name, markersize=4, **st)
            axes[0].fill_between(spps, lo, hi, color=st["color"], alpha=0.18, linewidth=0)
            order = np.argsort(t)
            axes[1].fill_between(t[order], lo[order], hi[order], color=st["color"], alpha=0.18, linewidth=0)
            if fit is not None and fit.published is not None:  # the published rate through the fit's first point
                x0 = fit.fit_low
                y0 = next(r.rmse for r in mine if r.spp == x0)
                xs = np.array([x0, fit.fit_high], float)
                axes[0].plot(xs, y0 * (xs / x0) ** fit.published, color="grey", linestyle=":", linewidth=1.2)
                axes[0].annotate(f"{name}: published {fit.published:g}", (xs[-1], y0 * (xs[-1] / x0) ** fit.published),
                                 fontsize=6, color="grey", ha="right", va="top")
        for ax in axes:
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_ylim(*err_lim)
            ax.set_ylabel("expected RMSE (linear)")
            ax.grid(True, which="major", alpha=0.35)
            ax.grid(True, which="minor", alpha=0.12)
        axes[0].xaxis.set_major_locator(FixedLocator(spp_ticks[:: max(1, len(spp_ticks) // 8)]))
        axes[0].xaxis.set_major_formatter(FuncFormatter(lambda x, _p: f"{x:g}"))
        axes[0].xaxis.set_minor_formatter(NullFormatter())
        axes[0].set_xlim(spp_ticks[0] / 1.3, spp_ticks[-1] * 1.3)
        axes[0].set_xlabel("samples per pixel")
        axes[1].set_xlim(*sec_lim)
        axes[1].xaxis.set_major_locator(LogLocator(base=10, numticks=8))
        axes[1].xaxis.set_major_formatter(FuncFormatter(_seconds))
        axes[1].xaxis.set_minor_formatter(NullFormatter())
        axes[1].set_xlabel(f"seconds ({how})")
        seeds_text = f"{seeds[0]}" if len(seeds) == 1 else f"{seeds[0]}-{seeds[-1]}"
        axes[0].set_title(f"{scene}: expected error vs spp (band: 95 % interval over {seeds_text} seeds)", fontsize=10)
        axes[1].set_title(f"{scene}: expected error vs time", fontsize=10)
        axes[0].legend(fontsize=6, loc="lower left")
        fig.tight_layout()
        fig.savefig(Path(out) / f"plot_{scene}.png", dpi=90)
        plt.close(fig)
