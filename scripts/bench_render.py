"""Our sample positions through Cycles vs Cycles' own K-spp render, side by side; prints JSON.

256x256 perspective checkerboard; for K = 16 and 64 (and 256 for the shared mode) each of
our modes and a native render of the same scene, interleaved, median of --repeat runs. Then
Cycles' own sampling patterns (every one the running Blender offers, debug ones included) as
rows "cycles_native:PATTERN" at K = 16 and 64, each warmed up after its switch, timed against the
scene's own pattern measured the same way.

  ./scripts/lab bench-render [--size 256] [--repeat 3] [--decompose]

--decompose: where the per-pixel route's time goes over Cycles' native K-spp render, with ONE Cycles
thread (--threads overrides), each row one warm-up render then the median of --repeat (study.timed):
  native            Cycles K spp at WxH, the scene camera, SVM shading (the reference of every ratio)
  osl_shading       the same with the OSL shading system on (ours never turns it on)
  batched_native    one 1-spp render of the K passes' tiles (W*tx x H*ty), the scene camera: batching
  osl_pinhole       the same tiles through an OSL camera that only does the pinhole: the camera call
  pattern_camera    our pattern camera (jitter, shift): table point, per-pixel hash, tiles
  texture_camera    the film camera reading per-pixel positions (jitter, independent) from a texture
  ours              the whole route, run_render: generation + pattern camera + accumulation
  native_again      native once more at the end: how far the machine drifted meanwhile
"""

from __future__ import annotations

import statistics
import time

import _cli


def decompose(args, scene, size: int) -> list[dict]:
    """Rows of --decompose (module docstring) at K = 16 and 64: seconds, Cycles' part, ratios to native."""
    from addon.blender.evaluator import CyclesEvaluator
    from addon.blender.pattern_camera import pinhole_camera_source
    from addon.core.render.render_job import RenderSpec
    from addon.core.samplers.decorrelation import PixelPattern
    from addon.core.study.comparison import render_once
    from addon.core.study.sweep import timed

    records = []
    with CyclesEvaluator(scene, threads=1 if args.threads is None else args.threads) as ev:
        def timing(render):  # (None, seconds per part) of one render: wall, CPU (robust on a shared machine), Cycles'
            before, cpu, t = dict(ev.timing), time.process_time(), time.perf_counter()
            render()
            parts = {key: ev.timing[key] - before[key] for key in ev.timing}
            return None, dict(parts, generation=0.0, render=time.perf_counter() - t, accumulate=0.0,
                              cpu=time.process_time() - cpu)

        for k in (16, 64):
            tiles_x, tiles_y = ev.tile_grid(k)
            big = (tiles_x * size, tiles_y * size)
            jitter = PixelPattern("jitter", k, size, size, mode="shift")
            positions = PixelPattern("jitter", k, size, size, mode="independent").passes(0, k)
            spec = RenderSpec(scene="checkerboard", method="jitter", spp=k, width=size, height=size)
            rows = {"native": lambda: ev.render_native(k, "GAUSSIAN", 0.01),
                    "osl_shading": lambda: ev.render_native(k, "GAUSSIAN", 0.01),
                    "batched_native": lambda: ev.render_native(1, "GAUSSIAN", 0.01, size=big),
                    "osl_pinhole": lambda: ev.render_camera(pinhole_camera_source(), *big, {"base_width": size,
                                                                            "base_height": size}),
                    "pattern_camera": lambda: ev.render_pattern(jitter, 0, k),
                    "texture_camera": lambda: ev.render_passes(positions),
                    "ours": lambda: render_once(spec, ev),
                    "native_again": lambda: ev.render_native(k, "GAUSSIAN", 0.01)}
            times = {}
            for name, render in rows.items():  # row by row: switching cameras between renders re-syncs Cycles
                ev.scene.cycles.shading_system = name == "osl_shading"
                times[name] = timed(lambda: timing(render), repeats=args.repeat)[1]
            native = times["native"]
            for name, t in times.items():
                records.append({"row": name, "spp": k, "size": [size, size], "tiles": [tiles_x, tiles_y],
                                "threads": ev.threads, "seconds": t.render, "cpu_s": t.extra["cpu"],
                                "cycles_s": t.extra["cycles"], "ratio": t.render / native.render,
                                "cpu_ratio": t.extra["cpu"] / native.extra["cpu"],
                                "cycles_ratio": t.extra["cycles"] / native.extra["cycles"],
                                "warmup_s": t.warmup, "repeats": t.repeats})
    return records


def main(args) -> int:
    if not 4 <= args.size <= 2048:
        raise _cli.UsageError(f"--size must be in [4, 2048] pixels, got {args.size}")
    if not 1 <= args.repeat <= 50:
        raise _cli.UsageError(f"--repeat must be in [1, 50], got {args.repeat}")
    if args.threads is not None and not 0 <= args.threads <= 256:
        raise _cli.UsageError(f"--threads must be in [0, 256], got {args.threads}")
    from addon.blender.evaluator import CyclesEvaluator
    from addon.blender.scene_builder import build_scene
    from addon.core.render.render_job import RenderSpec, run_render
    from addon.core.runs.request import route
    from addon.core.scenes.scene_spec import load_scene

    spec = load_scene("checkerboard")
    spec.resolution = (args.size, args.size)
    scene = build_scene(spec)
    if args.decompose:
        _cli.print_json(decompose(args, scene, args.size))
        return 0
    # (mode, K, method): independent random is hashed in the camera, independent sobol_owen is its camera
    # kernel from one seed per pixel; independent jitter reads a table per pixel from the positions texture.
    cases = [(mode, k, "random" if mode == "independent" else "jitter") for k in (16, 64)
             for mode in ("shared", "shift", "rotate_shift", "independent")]
    cases += [("independent", 64, "sobol_owen"), ("independent", 64, "jitter"), ("shared", 256, "jitter")]
    times = {case: [] for case in cases}
    native = {k: [] for k in {k for _, k, _ in cases}}
    split = {}
    with CyclesEvaluator(scene, threads=args.threads or 0) as ev:
        ev.render_native(1)  # warm-up: scene sync, kernels
        for _ in range(args.repeat):
            for mode, k, method in cases:
                t = time.perf_counter()
                ev.render_native(k, "GAUSSIAN", 0.01)
                native[k].append(time.perf_counter() - t)
                run = RenderSpec(scene="checkerboard", method=method, spp=k, mode=mode, width=args.size,
                                 height=args.size)
                before = dict(ev.timing)
                t = time.perf_counter()
                final = None
                for final in run_render(run, ev):
                    pass
                times[(mode, k, method)].append(time.perf_counter() - t)
                deltas = {key: ev.timing[key] - before[key] for key in ev.timing}
                split[(mode, k, method)] = dict(final.timing, **deltas)
    records = []
    pixels = args.size * args.size
    for mode, k, method in cases:
        ours, ref = statistics.median(times[(mode, k, method)]), statistics.median(native[k])
        records.append({"mode": mode, "spp": k, "method": method, "route": route(method, mode, k, "cycles"),
                        "ours_s": ours, "native_s": ref, "ratio": ours / ref,
                        "ours_ns_per_sample": ours / (pixels * k) * 1e9,
                        "native_ns_per_sample": ref / (pixels * k) * 1e9,
                        "goal_ratio": 1.5 if mode == "shared" else (3.0 if k == 64 else None),
                        "last_run_split_s": split[(mode, k, method)]})
    from addon.blender.native_patterns import sampling_pattern, sampling_patterns

    with CyclesEvaluator(scene, threads=args.threads or 0) as ev:
        own = scene.cycles.sampling_pattern
        pattern_times = {}
        for pattern in sampling_patterns():  # one pattern at a time: switching re-syncs Cycles
            with sampling_pattern(scene, pattern):
                ev.render_native(1)  # warm-up after the switch
                for k in (16, 64):
                    bucket = pattern_times[(pattern, k)] = []
                    for _ in range(args.repeat):
                        t = time.perf_counter()
                        ev.render_native(k, "GAUSSIAN", 0.01)
                        bucket.append(time.perf_counter() - t)
    for (pattern, k), bucket in pattern_times.items():
        ours, ref = statistics.median(bucket), statistics.median(pattern_times[(own, k)])
        records.append({"mode": f"cycles_native:{pattern}", "spp": k, "method": None, "ours_s": ours,
                        "native_s": ref, "ratio": ours / ref, "ours_ns_per_sample": ours / (pixels * k) * 1e9,
                        "native_ns_per_sample": ref / (pixels * k) * 1e9, "goal_ratio": None,
                        "baseline": f"cycles_native:{own}"})
    _cli.print_json(records)
    return 0


if __name__ == "__main__":
    p = _cli.parser(__doc__)
    p.add_argument("--size", type=int, default=256)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--threads", type=int, default=None, help="Cycles threads (0 = all cores; default: all, "
                                                             "one with --decompose)")
    p.add_argument("--decompose", action="store_true", help="where the per-pixel route's time goes over native")
    _cli.run(main, p)
