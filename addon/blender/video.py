"""Videos of uint8 RGB frames: H.264 MP4 through Blender's own FFmpeg output (where the build has it)
and an animated GIF through Pillow.

Both loop anywhere: the GIF loops forever (its loop count 0), and the MP4 holds the clip MP4_LOOPS times over,
so a player that plays a file once (no loop button, a slide) still shows the motion repeat."""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import numpy as np

from ..core.render.exr_io import write_png
from .compat import has_media_type

MP4_LOOPS = 3  # the clip repeated in every MP4


def _even(frame: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """Pad to size, rounded up to even width and height (H.264 needs them), with the figure background."""
    h, w = frame.shape[:2]
    out = np.full((size[0] + size[0] % 2, size[1] + size[1] % 2, 3), 255, np.uint8)
    out[:h, :w] = frame[..., :3]
    return out


def write_gif(frames: list[np.ndarray], path: Path, fps: float) -> Path:
    from PIL import Image

    images = [Image.fromarray(f) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0,
                   optimize=False, disposal=1)
    return path


def ffmpeg_available() -> bool:
    """Whether this Blender (or bpy module) was built with FFmpeg (``bpy.app.build_options``)."""
    import bpy

    return bool(getattr(bpy.app.build_options, "codec_ffmpeg", False))


def write_mp4(frames: list[np.ndarray], path: Path, fps: int, loops: int = 1) -> Path:
    """An H.264 MP4 written by Blender's own FFmpeg output: the frames go in as an image strip
    of the sequencer of a scratch scene whose render output is FFMPEG / MPEG-4 / H.264; the clip
    repeated loops times (each frame's PNG written once, named again by the strip)."""
    import bpy

    if not ffmpeg_available():
        raise RuntimeError("video: this Blender build has no FFmpeg (bpy.app.build_options.codec_ffmpeg)")
    from .evaluator import quiet_stdout

    path = Path(path).resolve()
    tmp = Path(tempfile.mkdtemp(prefix="sampling_lab_frames_"))
    try:
        for i, frame in enumerate(frames):
            write_png(tmp / f"{i:05d}.png", srgb8=frame)
        scene = bpy.data.scenes.new("SamplingLab video")
        editor = scene.sequence_editor_create()
        strips = editor.strips if hasattr(editor, "strips") else editor.sequences  # 4.4+: strips
        strip = strips.new_image("frames", str(tmp / "00000.png"), 1, 1)
        total = len(frames) * loops
        for i in range(1, total):
            strip.elements.append(f"{i % len(frames):05d}.png")
        strip.colorspace_settings.name = "sRGB"
        r = scene.render
        h, w = frames[0].shape[:2]
        r.resolution_x, r.resolution_y, r.resolution_percentage = w, h, 100
        r.fps, r.fps_base = int(fps), 1.0
        scene.frame_start, scene.frame_end = 1, total
        scene.view_settings.view_transform = "Standard"
        scene.view_settings.look = "None"
        im = r.image_settings
        if has_media_type(im):  # 5.0 and later: the video media type first
            im.media_type = "VIDEO"
        im.file_format = "FFMPEG"
        r.ffmpeg.format = "MPEG4"
        r.ffmpeg.codec = "H264"
        r.ffmpeg.constant_rate_factor = "HIGH"
        r.ffmpeg.gopsize = max(1, int(fps))
        r.use_sequencer = True
        r.use_compositing = False
        r.use_file_extension = False
        r.filepath = str(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        with quiet_stdout(), bpy.context.temp_override(scene=scene):
            bpy.ops.render.render(animation=True)
        bpy.data.scenes.remove(scene)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if not path.is_file():
        raise RuntimeError(f"video: Blender's FFmpeg output wrote no {path}")
    return path


def write_videos(frames: list[np.ndarray], out: Path, name: str, fps: int) -> list[Path]:
    """name.mp4 (Blender's FFmpeg: the frames MP4_LOOPS times over) and name.gif (Pillow: once, looping
    forever) from uint8 RGB frames, one loop of the clip."""
    size = (max(f.shape[0] for f in frames), max(f.shape[1] for f in frames))
    frames = [_even(f, size) for f in frames]
    files = []
    if ffmpeg_available():
        files.append(write_mp4(frames, out / f"{name}.mp4", fps, loops=MP4_LOOPS))
    files.append(write_gif(frames, out / f"{name}.gif", fps))
    return files
