"""The classroom presets as data: one per figure of the lecture (bpy-free).

A preset names its kind of figure (``comparison``: variants of one scene side by side; ``frames``:
rows of consecutive frames, as a video and a strip; ``points``: a point set and its periodogram;
``same_spp``: the same variants on several scenes, one row per scene (methods at the same sample count);
``mitchell``, ``adaptive``, ``whitted``: the lecture's special figures), the scene and the
variants it renders (RenderSpec settings), its caption, and the settings of its live Blender scene.
addon/blender/classroom.py draws each kind; addon/blender/classroom_live.py opens the live scenes.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..samplers.registry import METHODS

KINDS = ("comparison", "same_spp", "frames", "points", "mitchell", "adaptive", "whitted")
PERIODOGRAM_DRAWS = 16  # independent draws averaged in a point-set figure's periodogram
ADAPTIVE_SPP = 9  # the adaptive budget in samples per pixel, and uniform jitter's spp (3 x 3) at the same total


@dataclass(frozen=True)
class Preset:
    name: str
    title: str
    kind: str
    caption: str = ""  # what the lecture says the figure shows
    scene: str | None = None  # the alias scene it renders
    variants: tuple[tuple[str, dict], ...] = ()  # (label, RenderSpec settings): tiles, or rows of frames
    frames: tuple[int, ...] = ()  # kind "frames": the frames rendered (small_frames for tests)
    small_frames: tuple[int, ...] = ()
    strip: tuple[int, ...] = ()  # the frames shown in the PNG strip
    fps: int = 24
    there_and_back: bool = False  # the video plays its frames forward, then back: a motion that does not
    # return to its start loops without a jump (every step, the loop's too, one frame's step)
    method: str | None = None  # kind "points": the registry method
    live: dict | None = None  # scene + sampling settings of the live scene (None: a point-set scene)
    scenes: tuple[str, ...] = ()  # kind "same_spp": the scenes, one row each (scene is the first)
    domain: str = "square"  # kind "points": where the points live (samplers.domain: square or disc)

    def frames_for(self, small: bool) -> tuple[int, ...]:
        return self.small_frames if small else self.frames

    def steps(self, small: bool) -> int:
        """Units of progress while the preset runs: one a frame, one a rendered tile, else one."""
        if self.kind == "frames":
            return len(self.frames_for(small))
        if self.kind == "same_spp":
            return len(self.variants) * len(self.scenes)
        return len(self.variants) if self.kind == "comparison" else 1

    def command(self, small: bool = False) -> str:
        """The command line that writes this figure, as printed in the handout."""
        return f"./scripts/lab classroom {self.name} --out DIR" + (" --small" if small else "")


def preset(name: str) -> Preset:
    if name not in PRESETS:
        raise ValueError(f"preset: unknown {name!r}; allowed: {', '.join(PRESETS)}")
    return PRESETS[name]


ONE_SPP = ("1 spp", {"method": "regular", "spp": 1, "mode": "shared"})


def _jitter(spp: int, **more) -> dict:
    return {"method": "jitter", "spp": spp, "mode": "shift", **more}


def _comparison(name, title, scene, variants, caption, live: int = 1) -> Preset:
    """Variants of one scene side by side; the live scene opens with variants[live]."""
    return Preset(name, title, "comparison", caption, scene, tuple(variants),
                  live={"scene": scene, **variants[live][1]})


DISC_METHOD = "poisson"  # the disc figure's method: Poisson disk, native in the disc (samplers.domain)
SAME_SPP = 4  # the equal-sample-count figure's spp: a 2 x 2 grid, past whose Nyquist the scenes' corners are
SAME_SPP_VARIANTS = (("regular grid", {"method": "regular", "mode": "shared"}),
                     ("jitter", {"method": "jitter", "mode": "shift"}),
                     ("random", {"method": "random", "mode": "independent"}),
                     ("Poisson disk", {"method": "poisson", "mode": "rotate_shift"}))

# The wagon wheel turns 23/24 of a spoke spacing a frame (scenes/wagon_wheel.toml): 24 frames are one
# seamless loop (frame 25 looks like frame 1), one second at 24 fps.
WHEEL_LOOP = tuple(range(1, 25))

_PRESETS = [
    _comparison("checkerboard", "Checkerboard: 1 spp vs 256 spp jittering", "checkerboard",
                [("1 spp (pixel centre)", ONE_SPP[1]), ("256 spp jittering", _jitter(256))],
                "One sample at each pixel centre turns the receding checkerboard into false patterns (aliasing) "
                "near the horizon; 256 jittered samples per pixel turn that alias into fine noise."),
    _comparison("jaggies", "Jaggies: a slanted edge and thin lines", "edge",
                [ONE_SPP, ("16 spp jitter", _jitter(16)), ("256 spp jitter", _jitter(256))],
                "A slanted edge and thin lines at one sample per pixel show staircases and broken lines "
                "(jaggies); more jittered samples give the edge its true partial coverage."),
    _comparison("moire", "Moire of a dense line grid", "moire", [ONE_SPP, ("64 spp jitter", _jitter(64))],
                "A line grid near the pixel pitch beats against the regular sample grid: at 1 spp, large bands that "
                "are not in the scene. 64 jittered samples per pixel remove those and add fine noise, but a faint "
                "moire lattice is left, and the reference (the exact box-filtered image) shows it too: a one-pixel "
                "box is a poor low-pass filter and passes part of the grid's frequencies past Nyquist, so more "
                "samples cannot remove it; a smoother filter (Gaussian, Mitchell) would."),
    _comparison("fence", "Picket fence in perspective", "fence", [ONE_SPP, ("64 spp jitter", _jitter(64))],
                "Pickets shrinking with distance fall below the pixel spacing: at 1 spp some vanish and the rest "
                "make a false slow rhythm; 64 jittered samples per pixel blend the far planks into the sky as the "
                "reference does."),
    _comparison("zone_plate", "Zone plate past Nyquist", "zone_plate",
                [ONE_SPP, ("64 spp Poisson disk", {"method": "poisson", "spp": 64, "mode": "rotate_shift"})],
                "Rings of rising frequency: past the Nyquist limit one sample at each pixel centre shows phantom ring "
                "centres. 64 Poisson-disk samples per pixel (blue noise) turn most of them into fine noise, but faint "
                "phantom centres are left at the sides, and the reference (the exact box-filtered image) has them "
                "too: the box filter passes residual aliasing, which no sample pattern removes."),
    Preset("same_spp", f"Same sample count: regular, jitter, random and Poisson disk at {SAME_SPP} spp",
           "same_spp",
           f"Four ways to place the same {SAME_SPP} samples in every pixel, on the zone plate and the moire grid, "
           "each with its RMSE and alias energy (the low-passed error: wrong rings or bands, and the noise that "
           "is coarse enough to be seen as blotches) against the exact box-filtered reference. The reference "
           "itself keeps phantom ring centres at the zone plate's sides and a lattice on the moire grid: the box "
           "filter passes that residual aliasing, whatever the samples.",
           "zone_plate", tuple((label, dict(v, spp=SAME_SPP)) for label, v in SAME_SPP_VARIANTS),
           scenes=("zone_plate", "moire"), live={"scene": "zone_plate", **dict(SAME_SPP_VARIANTS[3][1], spp=SAME_SPP)}),
    Preset("flicker", "Slow motion: small objects flicker at 1 spp", "frames",
           "Objects smaller than a pixel moving 0.13 px per frame, in slow motion (6 frames/s): at 1 spp they "
           "blink on and off as they cross sample positions; with 16 samples in space and time they glide. "
           "The video plays forward and back, so its loop has no jump.",
           "small_objects", (ONE_SPP, ("16 spp + 16 times", _jitter(16, time_samples=16))),
           frames=tuple(range(1, 49)), small_frames=(1, 2, 3, 4, 5, 6), strip=(1, 2, 3, 4, 5, 6), fps=6,
           there_and_back=True,
           live={"scene": "small_objects", **ONE_SPP[1]}),
    Preset("wagon_wheel", "Wagon wheel: one time sample per frame vs 16", "frames",
           "The wheel turns forwards 23/24 of the spoke spacing per frame (0.753 rad): with one time sample per "
           "frame it seems to turn slowly backwards, 1/24 of a spacing a frame (temporal aliasing), and the "
           "24-frame loop plays without a seam; 16 time samples blur it into a disc.",
           "wagon_wheel", (("1 time sample", _jitter(16)), ("16 time samples", _jitter(64, time_samples=16))),
           frames=WHEEL_LOOP, small_frames=tuple(range(10, 16)), strip=tuple(range(10, 18)), fps=24,
           live={"scene": "wagon_wheel", **_jitter(16)}),
    *(Preset(f"points_{n}", f"Point set: {m.label}, with its periodogram", "points",
             f"{m.caption()} (Left: the points of one pixel, one draw, coloured by generation order; right: the "
             f"periodogram averaged over {PERIODOGRAM_DRAWS} independent draws, log power, frequency 0 at the "
             "centre.)", method=n)
      for n, m in METHODS.items() if m.min_dim <= 2 <= m.max_dim),  # every method with 2-D points
    Preset("disc_poisson", f"Point set in the disc: {METHODS[DISC_METHOD].label}, with its periodogram", "points",
           f"{METHODS[DISC_METHOD].label} run natively in the disc of radius 1/2 (distances measured in the disc), "
           "as a lens or an area light samples it. Left: the points of one draw, coloured by generation order; "
           f"right: the periodogram averaged over {PERIODOGRAM_DRAWS} independent draws of the disc set itself, as "
           "the points lie in the square: its bright innermost ring is the disc's outline (the Fourier transform of "
           "a disc), not the pattern, so the pattern's spectrum is measured on the square preimage (the inverse "
           "concentric map, which keeps areas) and its spacing in the disc.",
           method=DISC_METHOD, domain="disc"),
    Preset("mitchell_incremental", "Mitchell's incremental demo: 10, 40, 160, 640, 2560 samples", "mitchell",
           "Mitchell's best candidate adds one point at a time, always far from the others: every prefix (10, 40, "
           "160, 640, 2560) is itself well spread, so sampling can stop at any count."),
    Preset("adaptive", "Adaptive refinement against uniform jitter at the same total samples", "adaptive",
           "Adaptive refinement starts with 2 samples per pixel and adds samples only where they disagree "
           "(contrast, gradient), so the samples go to the edges and thin lines (the map shows where). Compare it "
           f"with uniform jitter at the same total ({ADAPTIVE_SPP} samples per pixel on average): the edges are "
           "smoother and the thin lines whole for the same cost. The '1 spp' panel samples every pixel centre "
           "once. The lecture's '1/2 spp' panel is half of that: one sample at every other pixel (a "
           "checkerboard), each missing pixel filled with the mean of its four sampled neighbours, so the thin "
           "lines break into dashes.", "edge", live={"scene": "edge", "method": "sobol", "spp": 4, "mode": "shift"}),
    Preset("whitted", "Whitted's recursive refinement: phases I, II, III", "whitted",
           "Whitted's recursive subdivision: corners and centre first, then only the quadrants whose samples "
           "differ (phases I, II, III), so far fewer samples than the full grid. Its known failure is visible "
           "here: a line thinner than the sample spacing that passes between the corners and the centre is not "
           "hit, so no quadrant looks different and that stretch of line is missing, however deep the recursion "
           "may go. The outline shows where the true edge and lines run; the image keeps a line only where a "
           "sample landed on it.",
           "edge", live={"scene": "edge", **ONE_SPP[1]}),
]
PRESETS: dict[str, Preset] = {p.name: p for p in _PRESETS}
