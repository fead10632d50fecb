"""Make (or read from the cache) a reference image of a scene: Cycles' own BOX render at many
samples, cached by scene file, resolution, spp, frame and Blender version; or with
--evaluator twin the exact box integral where the twin has one.

  .venv/bin/python scripts/reference.py --scene checkerboard --spp 4096 --out out/ref.exr
"""

from __future__ import annotations

import json
from pathlib import Path

import _cli


def main(args) -> int:
    from compare import scene_key
    from render import parse_resolution

    from addon.core.exr_io import write_exr
    from addon.core.scene_spec import load_scene

    spec = load_scene(args.scene)
    if args.resolution:
        spec.resolution = parse_resolution(args.resolution)
    if not 1 <= args.spp <= 1 << 20:
        raise _cli.UsageError(f"--spp: must be in [1, {1 << 20}], got {args.spp}")
    out = Path(args.out)
    if out.suffix != ".exr":
        raise _cli.UsageError(f"--out: must end in .exr, got {out.name}")
    if args.evaluator == "twin":
        from addon.core.twins import TwinEvaluator

        image = TwinEvaluator(spec).box_integral()
        if image is None:
            raise _cli.UsageError(f"--evaluator twin: {spec.name} has no exact box integral; use cycles")
        how = {"kind": "exact_box_integral"}
    else:
        from addon.blender.evaluator import CyclesEvaluator
        from addon.blender.reference import native_reference
        from addon.blender.scene_builder import build_scene

        with CyclesEvaluator(build_scene(spec)) as ev:
            image, how = native_reference(ev, scene_key(spec), args.spp)
    write_exr(out, image, {"sampling_lab_reference": json.dumps(how)})
    print(json.dumps(dict(how, out=str(out))))
    return 0


if __name__ == "__main__":
    p = _cli.parser("Make or fetch a cached reference image.", prog="reference.py")
    p.add_argument("--scene", required=True)
    p.add_argument("--spp", type=int, default=4096)
    p.add_argument("--resolution", default=None, help="WxH")
    p.add_argument("--evaluator", default="cycles", choices=("cycles", "twin"))
    p.add_argument("--out", required=True)
    _cli.run(main, p)
