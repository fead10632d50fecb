"""A compare run into a results folder: one scene (its columns x spp, or exact (row, spp) pairs) or several scenes
(a board whose rows are the scenes, at one spp), the reference (reference_for), each result a run request
(core.study.comparison), then the board (board.py). scripts/compare.py parses, checks and prints; the UI can run the
same options. bpy is imported only for Cycles and the board."""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass, replace
from pathlib import Path


@dataclass(frozen=True)
class CompareOptions:
    """What compare runs (the CLI's options, parsed): scenes, columns, spps or pairs, and every column's options."""

    scenes: tuple[str, ...]
    methods: tuple[str, ...]
    spps: tuple[int, ...]
    out: Path
    pairs: tuple[tuple[str, int], ...] | None = None
    evaluator: str = "cycles"
    mode: str | None = None
    filter: str | None = None
    seed: int | None = None
    resolution: tuple[int, int] | None = None
    reference_spp: int = 4096
    magnify: int | None = None
    error_scale: str = "shared"
    board: bool = True
    quiet: bool = False

    @classmethod
    def parse(cls, scenes: str, methods: str, spps: str, pairs: str | None, **options) -> CompareOptions:
        """From the texts the CLI and the UI take ('a,b', 'jitter,points:mine.npy', '1,16', 'regular:1,...'), by
        the one list rule; point files made absolute; checked at the door."""
        from ..core.common.lists import parse_int_list, parse_list
        from ..core.runs.request import points_row
        from ..core.samplers.decorrelation import is_points

        def absolute(m: str) -> str:
            return points_row(m.partition(":")[2]) if is_points(m) else m

        plan = parse_pairs(pairs)
        rows = [m for m, _ in plan] if plan else parse_list(methods, "--methods")
        counts = [k for _, k in plan] if plan else parse_int_list(spps, "--spp")
        o = cls(tuple(parse_list(scenes, "--scene")), tuple(dict.fromkeys(map(absolute, rows))),
                tuple(dict.fromkeys(counts)), pairs=tuple((absolute(m), k) for m, k in plan) if plan else None,
                **options)
        o.check()
        return o

    @property
    def plan(self) -> list[tuple[str, int]]:
        return list(self.pairs) if self.pairs else [(m, k) for k in self.spps for m in self.methods]

    def check(self) -> None:
        """Everything checked before any work (core.study.comparison.check_comparison)."""
        from ..core.study.comparison import check_comparison

        check_comparison(list(self.scenes), self.plan, self.evaluator, mode=self.mode, filter_name=self.filter,
                         seed=self.seed, resolution=self.resolution, reference_spp=self.reference_spp,
                         magnify=self.magnify)


def parse_pairs(text: str | None) -> tuple[tuple[str, int], ...] | None:
    """'regular:1,jitter:256': exactly these (row, spp) results, in reading order."""
    from ..core.common.lists import parse_list

    if not text:
        return None
    pairs = []
    for item in parse_list(text, "pairs"):
        method, _, spp = item.rpartition(":")
        if not method or not spp.strip().isdigit():
            raise ValueError(f"pairs: expects METHOD:SPP items like regular:1,jitter:256, got {item!r}")
        pairs.append((method, int(spp)))
    return tuple(pairs)


def make_reference(spec, evaluator, out, reference_spp):
    """The one reference_for of the add-on, written into the results folder."""
    from ..core.render.reference import reference_for
    from ..core.study.comparison import write_reference

    image, how = reference_for(spec, evaluator, spp=reference_spp)
    write_reference(out, image, how)
    return image


def run_compare(o: CompareOptions, bar, say) -> list:
    """Renders, reference, board (into o.out, its lock held by the caller). bar(total, scene) is a progress bar
    (tqdm-like: n, refresh, write, a context); say(line) prints a line the user wants."""
    if len(o.scenes) > 1:
        records = []
        for scene in o.scenes:
            records += run_scene(replace(o, scenes=(scene,), out=Path(o.out) / scene, board=False), bar, say)
        from ..core.study.comparison import write_scenes_layout

        write_scenes_layout(Path(o.out), list(o.scenes), list(o.methods), o.spps[0])
        export(o, Path(o.out), say)
        return records
    return run_scene(o, bar, say)


def export(o: CompareOptions, out: Path, say) -> None:
    if not o.board:
        return
    from .board import build_board, export_board

    board, _, _ = build_board(out, magnify=o.magnify, error_scale=o.error_scale)
    export_board(board, out / "board.png", out / "board.blend")
    pages = len(json.loads(board.get("sampling_lab_pages", "[]")))  # one frame-sized board per page
    more = f" (and pages 2..{pages}: board_2.png ..., listed in board_layout.json)" if pages > 1 else ""
    say(f"==> wrote {out / 'board.png'}{more} and {out / 'board.blend'}")
    for page in json.loads(board["sampling_lab_board"]).get("pages", []):
        if page["faults"]:  # pictures too large for a frame at any integer magnification, said rather than hidden
            say(f"==> {page['png']} misses the frame rule: {'; '.join(page['faults'])}")


def run_scene(o: CompareOptions, bar, say) -> list:
    from ..core.render.run_folder import check_out_dir
    from ..core.scenes.scene_spec import load_scene
    from ..core.study.comparison import run_comparison
    from ..core.study.sweep import time_repeats
    from .evaluators import open_evaluator

    spec = load_scene(o.scenes[0])
    if o.resolution:
        spec.resolution = o.resolution
    out = check_out_dir(Path(o.out), "--out")
    evaluator, _ = open_evaluator(o.evaluator, spec)
    records = []
    renders = 1 + time_repeats()  # each result: the warm-up render that makes its image, then the timed ones
    progress = bar(renders * sum(k for _, k in o.plan), spec.name)  # every pass of every render, with ETA
    done = 0

    def step(state) -> None:
        progress.n = done + state.passes_done
        progress.refresh()

    with evaluator, progress:
        reference = make_reference(spec, evaluator, out, o.reference_spp)
        for result in run_comparison(spec.source or spec.name, list(o.methods), list(o.spps), out, evaluator,
                                     reference, mode=o.mode, filter_name=o.filter, seed=o.seed, width=spec.width,
                                     height=spec.height, pairs=list(o.pairs) if o.pairs else None,
                                     progress=None if o.quiet else step):
            records.append(result)
            done += renders * result.spec["spp"]
            progress.n = done
            progress.refresh()
            if not o.quiet:
                progress.write(f"  {spec.name}: {result.line()}", file=sys.stderr)
    export(o, out, say)
    return records
