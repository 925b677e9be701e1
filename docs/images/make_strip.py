"""Draw docs/images/push-strip.png: the shipped stepping controller pushed, stepping, standing.

    .venv/bin/python docs/images/make_strip.py            # about a minute (two renders)

Top row: hierarchies/trained/stepping, a 400 N, 0.1 s push backward on the thorax at 2 s
(40 N·s): the closed-loop stepper steps back and stands. Bottom row: the same push on
hierarchies/trained/recovery-cma (the same networks without the stepper): it falls. Each frame
is drawn by the project's own `ontogeny render` (the headless harness, then mujoco.Renderer);
this script only crops the frames and lays them side by side with Pillow.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

from PIL import Image, ImageDraw

REPO = Path(__file__).resolve().parents[2]
ONTOGENY = Path(sys.executable).parent / "ontogeny"  # the console script of this venv
PUSH = "thorax:400:-1,0,0:2:0.1"  # BODY:FORCE:DX,DY,DZ:START:DURATION (N, world direction, s)
FPS = 20
TIMES = (1.9, 2.1, 2.3, 2.5, 2.7, 2.9, 3.2, 4.0, 5.0)  # s; the push acts for 2.0 <= t < 2.1
SIZE = (320, 400)  # what ontogeny render draws
CROP = (50, 20, 270, 400)  # the tracking camera keeps the pelvis in the middle
ROWS = (("stepping", "stepping: steps back, stands"),
        ("recovery-cma", "recovery-cma (no stepper): falls"))


def render(name: str, out: Path) -> None:
    cmd = [str(ONTOGENY), "render", str(REPO / "hierarchies" / "trained" / name), "--out", str(out),
           "--fps", str(FPS), "--size", f"{SIZE[0]}x{SIZE[1]}",
           "--duration", str(max(TIMES) + 0.1), "--push", PUSH]
    subprocess.run(cmd, check=True)


def main() -> int:
    out_file = Path(sys.argv[1]) if len(sys.argv) > 1 else REPO / "docs" / "images" / "push-strip.png"
    w, h = CROP[2] - CROP[0], CROP[3] - CROP[1]
    label_h = 22
    sheet = Image.new("RGB", (w * len(TIMES), (h + label_h) * len(ROWS)), "white")
    draw = ImageDraw.Draw(sheet)
    with tempfile.TemporaryDirectory() as tmp:
        for r, (name, title) in enumerate(ROWS):
            frames = Path(tmp) / name
            render(name, frames)
            y = r * (h + label_h)
            draw.text((4, y + 4), title, fill="black")
            for c, t in enumerate(TIMES):
                frame = Image.open(frames / f"frame_{round(t * FPS):05d}.png").convert("RGB").crop(CROP)
                sheet.paste(frame, (c * w, y + label_h))
                draw.text((c * w + 6, y + label_h + 6), f"t = {t:.1f} s", fill="white")
    out_file.parent.mkdir(parents=True, exist_ok=True)
    sheet.quantize(colors=128, dither=Image.Dither.NONE).save(out_file, optimize=True)  # a palette: a third the bytes
    print(f"make_strip: {out_file} ({sheet.width}x{sheet.height})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
