"""Live pattern objects: the time an edit takes to regenerate a pattern object at about 4096 points, for every
method that regenerates live at that size, against the bare core generation in the same run; prints JSON.
Slow methods (live.LIVE_LIMITS) are timed at n or their live limit, whichever is smaller, and reported apart.

Each edit is a new seed on obj.sampling_lab_pattern (the update callback: generation, the point cloud's
attributes, overlay, measures where small); with --spectrum also the periodogram image (headless it is
made in the edit; in the UI a short timer makes it after the points, once for a burst of edits). Median
of --repeat edits; the goal is under 50 ms an edit.

  ./scripts/lab bench-ui
  ./scripts/lab bench-ui --n 4096 --repeat 7 --spectrum
"""

from __future__ import annotations

import statistics
import time

import _cli

GOAL_MS = 50.0


def _median_ms(run, repeat: int) -> float:
    times = []
    for i in range(repeat):
        start = time.perf_counter()
        run(i + 1)
        times.append(time.perf_counter() - start)
    return round(1e3 * statistics.median(times), 3)


def main(args) -> int:
    import bpy

    import addon
    from addon.blender import live
    from addon.core.figures.raster import periodogram_image
    from addon.core.measures.analysis import periodogram
    from addon.core.samplers.registry import METHODS, generate, nearest_n

    n_asked = _cli.check_int(args.n, "--n", 1, 1 << 20)
    repeat = _cli.check_int(args.repeat, "--repeat", 1, 100)
    bpy.ops.wm.read_homefile(use_empty=True)
    addon.register()
    try:
        scene = bpy.context.scene
        s = scene.sampling_lab
        rows, slow = {}, {}
        for name, m in METHODS.items():
            if m.min_dim > 2:
                continue
            n = nearest_n(name, n_asked, 2)
            limit = live.live_limit(m, {})
            if limit is not None and n > limit:
                n = nearest_n(name, limit, 2)  # a slow method: timed at its live limit, reported apart
                n = n if n <= limit else limit
            s.method, s.count, s.dim, s.seed = name, nearest_n(name, 64, 2), 2, 0
            obj = live.add_pattern_object(s, scene)[0]
            g = obj.sampling_lab_pattern
            g.count = n  # live: the object regenerates at n
            generate(name, n, seed=repeat + 1)  # warm: imports, caches
            core = _median_ms(lambda seed: generate(name, n, seed=seed), repeat)

            def edit(seed, g=g):
                g.seed = seed

            edited = _median_ms(edit, repeat)
            assert not g.status and len(obj.data.points) == n, g.status
            row = {"n": n, "core_ms": core, "live_ms": edited, "ratio_to_core": round(edited / max(core, 1e-6), 2),
                   "overhead_ms": round(edited - core, 3)}
            if args.spectrum:
                g.spectrum = True
                row["live_spectrum_ms"] = _median_ms(lambda seed: edit(seed + 100), repeat)
                row["spectrum_ms"] = round(row["live_spectrum_ms"] - edited, 3)
                pts = generate(name, n, seed=1)
                row["core_periodogram_ms"] = _median_ms(
                    lambda seed: periodogram_image(periodogram(pts, live.SPECTRUM_K)["image"]), repeat)
                row["spectrum_ratio_to_core"] = round(row["spectrum_ms"] / max(row["core_periodogram_ms"], 1e-6), 2)
            if limit is not None:  # a slow method (its live limit from its registry properties): apart
                slow[name] = {"live_limit": limit, **row}
            else:
                rows[name] = row
            bpy.data.objects.remove(obj)
        worst = max(rows, key=lambda k: rows[k]["live_ms"])
        summary = {"goal_ms": GOAL_MS, "methods": len(rows), "worst_method": worst,
                   "worst_live_ms": rows[worst]["live_ms"],
                   "under_goal": sum(r["live_ms"] < GOAL_MS for r in rows.values()),
                   "median_overhead_ms": round(statistics.median(r["overhead_ms"] for r in rows.values()), 3)}
        if args.spectrum:
            summary["worst_live_spectrum_ms"] = max(r["live_spectrum_ms"] for r in rows.values())
            summary["median_spectrum_ratio_to_core"] = statistics.median(r["spectrum_ratio_to_core"]
                                                                         for r in rows.values())
        _cli.print_json({"n_asked": n_asked, "repeat": repeat, "summary": summary, "methods": rows,
                         "slow_methods_at_their_live_limit": slow})
    finally:
        addon.unregister()
    return 0


if __name__ == "__main__":
    p = _cli.parser(__doc__)
    p.add_argument("--n", type=int, default=4096, help="points (each method's nearest allowed count)")
    p.add_argument("--repeat", type=int, default=5, help="edits timed per method (the median is reported)")
    p.add_argument("--spectrum", action="store_true", help="also time edits with Show Spectrum on")
    _cli.run(main, p)
