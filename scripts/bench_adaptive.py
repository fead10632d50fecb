"""Adaptive refinement vs uniform jitter at equal total samples, on the twins; prints JSON.

  ./scripts/lab bench-adaptive [--spp 16]
"""

from __future__ import annotations

import _cli


def compare(scene: str, spp: int, seed: int = 0) -> dict:
    from addon.core.refine.adaptive import compare_with_uniform
    from addon.core.render.reference import reference_for
    from addon.core.scenes.scene_spec import load_scene
    from addon.core.scenes.twins import TwinEvaluator

    spec = load_scene(scene)
    twin = TwinEvaluator(spec)
    ref, how = reference_for(spec, twin)
    return dict(compare_with_uniform(spec, twin, ref, spp, seed).to_json(), reference=how["kind"])


def main(args) -> int:
    _cli.check_int(args.spp, "--spp", 1, 1024)
    _cli.print_json([compare(s, args.spp) for s in ("edge", "checkerboard", "zone_plate")])
    return 0


if __name__ == "__main__":
    p = _cli.parser(__doc__)
    p.add_argument("--spp", type=int, default=16, help="uniform spp; also sets the adaptive budget")
    _cli.run(main, p)
