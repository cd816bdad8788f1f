"""Count the desired path's green pixels in a screenshot of an exported run (headless Chromium).

    python scripts/viewer_pixels.py RESULT_DIR [--png shot.png]

Writes the offline HTML of RESULT_DIR, opens it in Debian's chromium (playwright), seeks the
animation to its end and counts the green pixels (G exceeds both R and B by more than 40:
the desired path's colour, shaded or not) at 640 x 480: the issue-13 criterion.
"""

from __future__ import annotations

import argparse
import io
import tempfile
from pathlib import Path

import numpy as np

from pp_pin.visualization import load_replay, record_scene, static_html

ARGS = ["--no-sandbox", "--enable-unsafe-swiftshader", "--use-angle=swiftshader"]


def green_pixels(result: Path, png: Path | None = None) -> int:
    from PIL import Image
    from playwright.sync_api import sync_playwright

    html = Path(tempfile.mkdtemp()) / "replay.html"
    html.write_text(static_html(record_scene(load_replay(result)).commands))
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS)
        page = browser.new_page(viewport={"width": 640, "height": 480})
        page.goto(html.as_uri())
        page.wait_for_function("window.ppPinReady === true", timeout=120_000)
        page.evaluate("viewer.animator.pause(); viewer.animator.seek(1e9)")
        page.wait_for_timeout(1000)
        shot = page.screenshot()
        browser.close()
    if png is not None:
        png.write_bytes(shot)
    image = np.asarray(Image.open(io.BytesIO(shot)).convert("RGB")).astype(int)
    red, green, blue = image[..., 0], image[..., 1], image[..., 2]
    return int(((green - np.maximum(red, blue)) > 40).sum())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("result", type=Path)
    parser.add_argument("--png", type=Path)
    args = parser.parse_args()
    print(f"green pixels: {green_pixels(args.result, args.png)}")


if __name__ == "__main__":
    main()
