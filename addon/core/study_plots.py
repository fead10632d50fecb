"""The study's plots (matplotlib). Script-only: scripts/study.py imports this module, the extension never does
(matplotlib is not bundled with it; blender_tests/test_architecture.py checks that nothing in addon/ imports it)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .study import NATIVE


def write_plots(records: list[dict], out: Path) -> None:
    """plot_<scene>.png: error against spp and against seconds, one line per method."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    for scene in sorted({r["scene"] for r in records}):
        rows = [r for r in records if r["scene"] == scene]
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
        for name in sorted({r["method"] for r in rows}):
            by_spp: dict = {}
            for r in rows:
                if r["method"] == name:
                    by_spp.setdefault(r["spp"], []).append(r)
            spps = sorted(by_spp)
            err = [np.mean([r["rmse"] for r in by_spp[s]]) for s in spps]
            secs = [np.mean([r["time_total"] for r in by_spp[s]]) for s in spps]
            style = {"color": "black", "linestyle": "--", "linewidth": 2} if name == NATIVE else {}
            axes[0].loglog(spps, err, marker="o", label=name, **style)
            axes[1].loglog(secs, err, marker="o", label=name, **style)
        axes[0].set_xlabel("samples per pixel")
        axes[1].set_xlabel("seconds")
        for ax in axes:
            ax.set_ylabel("RMSE (linear)")
            ax.grid(True, which="both", alpha=0.3)
        axes[0].set_title(f"{scene}: error vs spp")
        axes[1].set_title(f"{scene}: error vs time")
        axes[1].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(Path(out) / f"plot_{scene}.png", dpi=90)
        plt.close(fig)
