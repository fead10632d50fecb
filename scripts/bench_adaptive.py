"""Adaptive refinement vs uniform jitter at equal total samples, on the twins; prints JSON.

  .venv/bin/python scripts/bench_adaptive.py [--spp 16]
"""

from __future__ import annotations

import _cli


def reference(twin, spec):
    from addon.blender.reference import reference_for

    image, how = reference_for(spec, twin)
    return image, how["kind"]


def compare(scene: str, spp: int, seed: int = 0) -> dict:
    from addon.core.adaptive import AdaptiveSpec, adaptive_render
    from addon.core.metrics import rmse
    from addon.core.render_job import RenderSpec, finish, run_render
    from addon.core.scene_spec import load_scene
    from addon.core.twins import TwinEvaluator

    spec = load_scene(scene)
    twin = TwinEvaluator(spec)
    ref, how = reference(twin, spec)
    budget = spec.width * spec.height * spp
    uniform = finish(run_render(RenderSpec(scene=scene, method="jitter", spp=spp, mode="shift", seed=seed,
                                           width=spec.width, height=spec.height), twin))["image"]
    adaptive = finish(adaptive_render(AdaptiveSpec(base="sobol", initial=4, max_spp=16 * spp, budget=budget,
                                                   seed=seed), twin, spec.width, spec.height))
    a, u = rmse(adaptive["image"], ref), rmse(uniform, ref)
    return {"scene": scene, "total_samples": budget, "reference": how, "uniform_jitter_rmse": u,
            "adaptive_rmse": a, "adaptive_samples": adaptive["stats"]["total_samples"], "ratio": a / u}


def main(args) -> int:
    _cli.check_int(args.spp, "--spp", 1, 1024)
    _cli.print_json([compare(s, args.spp) for s in ("edge", "checkerboard", "zone_plate")])
    return 0


if __name__ == "__main__":
    p = _cli.parser("Adaptive vs uniform jitter at equal samples.", prog="bench_adaptive.py")
    p.add_argument("--spp", type=int, default=16, help="uniform spp; also sets the adaptive budget")
    _cli.run(main, p)
