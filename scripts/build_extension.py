"""Build dist/sampling_lab-<version>.zip with Blender's own extension builder.

Stages the manifest, addon/ contents, scenes/ and the bundled wheels (OpenEXR,
colour-science and its non-numpy dependencies: Blender ships numpy), then runs
blender_ext.py build and validate from the bpy wheel.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import _cli

ROOT = _cli.ROOT
WHEEL_REQUIREMENTS = ["OpenEXR", "colour-science", "scipy", "ImageIO", "pillow", "typing_extensions"]
PIP_PLATFORM = {  # Blender platform -> pip --platform tag
    "linux-x64": "manylinux_2_28_x86_64",
    "windows-x64": "win_amd64",
    "macos-arm64": "macosx_14_0_arm64",
}


def blender_ext_cli() -> Path:
    import sysconfig

    # The bpy wheel ships Blender's own extension builder and validator.
    cli = Path(sysconfig.get_paths()["platlib"]) / "bpy/5.0/scripts/addons_core/bl_pkg/cli/blender_ext.py"
    if not cli.exists():
        raise FileNotFoundError(f"Blender's extension CLI not found at {cli}")
    return cli


def pinned_versions() -> dict[str, str]:
    pins = {}
    for line in (ROOT / "requirements.txt").read_text().splitlines():
        line = line.split("#")[0].strip()
        if "==" in line:
            name, ver = line.split("==")
            pins[name.lower().replace("_", "-")] = ver
    return pins


def download_wheels(platform: str, cache: Path) -> list[Path]:
    pins = pinned_versions()
    target = cache / platform
    target.mkdir(parents=True, exist_ok=True)
    specs = [f"{name}=={pins[name.lower().replace('_', '-')]}" for name in WHEEL_REQUIREMENTS]
    have = list(target.glob("*.whl"))
    if len(have) < len(specs):
        print(f"==> downloading wheels for {platform}", flush=True)
        subprocess.run(
            [sys.executable, "-m", "pip", "download", "--quiet", "--no-deps", "--only-binary=:all:",
             "--python-version", "3.11", "--platform", PIP_PLATFORM[platform], "-d", str(target), *specs],
            check=True,
        )
    return sorted(target.glob("*.whl"))


def manifest_text(platforms: list[str], wheels: list[str]) -> str:
    text = (ROOT / "blender_manifest.toml").read_text()
    wheel_block = "wheels = [\n" + "".join(f'  "./wheels/{w}",\n' for w in wheels) + "]"
    text = re.sub(r"wheels = \[.*?\]", lambda _: wheel_block, text, count=1, flags=re.S)
    plat_line = "platforms = [" + ", ".join(f'"{p}"' for p in platforms) + "]"
    return re.sub(r"^platforms = \[.*?\]", lambda _: plat_line, text, count=1, flags=re.M)


def build(platforms: list[str], out_dir: Path, write_manifest: bool = False) -> Path:
    manifest = tomllib.loads((ROOT / "blender_manifest.toml").read_text())
    unknown = [p for p in platforms if p not in PIP_PLATFORM]
    if unknown:
        raise ValueError(f"--platforms: unknown {unknown}; allowed {sorted(PIP_PLATFORM)}")
    cache = ROOT / "build" / "wheels"
    stage = ROOT / "build" / "stage"
    if stage.exists():
        shutil.rmtree(stage)
    shutil.copytree(ROOT / "addon", stage, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    shutil.copytree(ROOT / "scenes", stage / "scenes")
    (stage / "wheels").mkdir()
    names: list[str] = []
    for platform in platforms:
        for whl in download_wheels(platform, cache):
            if whl.name not in names:
                shutil.copy2(whl, stage / "wheels" / whl.name)
                names.append(whl.name)
    names.sort(key=lambda n: (not n.endswith("none-any.whl"), n))
    (stage / "blender_manifest.toml").write_text(manifest_text(platforms, names))
    if write_manifest:
        (ROOT / "blender_manifest.toml").write_text(manifest_text(manifest["platforms"], names))
    out_dir.mkdir(parents=True, exist_ok=True)
    zip_path = out_dir / f"{manifest['id']}-{manifest['version']}.zip"
    cli = blender_ext_cli()
    subprocess.run([sys.executable, str(cli), "build", "--source-dir", str(stage),
                    "--output-filepath", str(zip_path)], check=True, stdout=subprocess.DEVNULL)
    subprocess.run([sys.executable, str(cli), "validate", str(zip_path)], check=True)
    print(f"==> built {zip_path.relative_to(ROOT) if zip_path.is_relative_to(ROOT) else zip_path}")
    return zip_path


def main(args) -> int:
    manifest = tomllib.loads((ROOT / "blender_manifest.toml").read_text())
    platforms = manifest["platforms"] if args.all_platforms else args.platforms.split(",")
    build(platforms, Path(args.out_dir).resolve(), write_manifest=args.write_manifest)
    return 0


if __name__ == "__main__":
    p = _cli.parser("Build the Sampling Lab extension zip.", prog="build_extension")
    p.add_argument("--platforms", default="linux-x64", help="comma-separated Blender platforms")
    p.add_argument("--all-platforms", action="store_true", help="every platform in the manifest")
    p.add_argument("--out-dir", default=str(ROOT / "dist"))
    p.add_argument("--write-manifest", action="store_true",
                   help="rewrite the top-level manifest's wheel list (use with --all-platforms)")
    _cli.run(main, p)
