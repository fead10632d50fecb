"""Make (or read from the cache) a reference image of a scene through the add-on's one
reference_for: Cycles' own BOX render at many samples, cached by the scene file's content,
resolution, spp, seed, frame and Blender version; with --evaluator twin the exact box integral
where the twin has one, else a cached twin jitter render.

  ./scripts/lab reference --scene checkerboard --spp 4096 --out out/ref.exr
"""

from __future__ import annotations

import json

import _cli


def main(args) -> int:
    from addon.blender.runs import reference_image
    from addon.core.render.exr_io import write_exr

    out = _cli.out_file(args.out, (".exr",))
    image, how = reference_image(args.scene, args.evaluator, args.spp, _cli.parse_resolution(args.resolution))
    write_exr(out, image, {"sampling_lab_reference": json.dumps(how, default=str)})
    print(json.dumps(dict(how, out=str(out)), default=str))
    return 0


if __name__ == "__main__":
    p = _cli.parser(__doc__)
    p.add_argument("--scene", required=True)
    p.add_argument("--spp", type=int, default=4096)
    p.add_argument("--resolution", default=None, help="WxH")
    p.add_argument("--evaluator", default="cycles", choices=("cycles", "twin"))
    p.add_argument("--out", required=True)
    _cli.run(main, p)
