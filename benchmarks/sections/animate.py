"""A GIF of the mechanism: the time per frame of ``Animation.save("run.gif")``.

Side A: ``rotcyl.animate(run).save(path)`` as a user calls it (frames redrawn only where
they move, over a kept background; one palette for the GIF). Side B: the same frames drawn
whole, as before: a new ``plot_mechanism`` figure per frame and the side panel drawn
fully each frame, then Pillow's own palette per frame. Both at the default 80 dpi
(960 x 496 pixels) for the paper preset's and shop-air's runs (the latter with the
chamber pressures shaded), per frame [s]; both write the same number of frames.
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

from timing import Row, finish, interleave, print_row

from sections.common import Context

#: (preset, run length [s], real-time factor [-], frames per second) of each row.
CASES = (("paper", 0.5, 0.25, 25), ("shop-air", 0.3, 0.15, 25))
DPI = 80


def whole_frames_gif(anim: Any, path: Path) -> None:
    """The former way: every frame drawn whole, a palette per frame."""
    from PIL import Image

    from rotcyl.output.animation import RunPanel, _drawn_angle, _join, _pressures, render
    from rotcyl.output.mechanism import plot_mechanism

    panel = RunPanel(anim)
    images = []
    for k in range(anim.frame_count):
        fig = plot_mechanism(anim.config, _drawn_angle(anim, k), detail=False,
                             pressures=_pressures(anim, k))
        panel.blit = None  # a full draw of the panel
        images.append(Image.fromarray(_join(render(fig, DPI), panel.at(k, DPI))))
    images[0].save(path, format="GIF", save_all=True, append_images=images[1:],
                   duration=round(1000 / anim.fps), loop=0)


def run_animate(ctx: Context) -> None:
    """A row per case: seconds per frame, blitted against whole frames."""
    import rotcyl

    print("animate: a GIF of the mechanism, per frame", flush=True)
    folder = Path(tempfile.mkdtemp(prefix="rotcyl-bench-gif-"))
    for preset, t_end, speed, fps in CASES:
        run = rotcyl.simulate(rotcyl.preset(preset, [f"simulation.t_end={t_end}"]))
        anim = rotcyl.animate(run, speed=speed, fps=fps)
        frames = anim.frame_count
        repeats = max(1, min(ctx.repeats, 5))

        def ours(anim: Any = anim) -> None:
            anim.save(folder / "a.gif", overwrite=True, dpi=DPI)

        def whole(anim: Any = anim) -> None:
            whole_frames_gif(anim, folder / "b.gif")

        timings = interleave(ours, whole, repeats, warmup=False)
        row = Row("animate", f"GIF of a {preset} run, {frames} frames at {DPI} dpi, per frame",
                  "blitted frames, one palette", "whole frames, a palette each",
                  target="<= 50 ms a frame")
        row.a_times = [t / frames for t in timings.a]
        row.b_times = [t / frames for t in timings.b]
        row.met = row.a_median <= 0.05
        print_row(finish(row))
        ctx.rows.append(row)
