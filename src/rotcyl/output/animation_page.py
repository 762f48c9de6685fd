"""An :class:`rotcyl.output.animation_plan.Animation` as an HTML page or a player fragment.

The page has every frame as a PNG ``data:`` URI and a small inline player (play, pause,
step, a slider): no script, style or image from anywhere else. The frames are drawn by
:func:`rotcyl.output.animation.frames` (imported when a page is made: Matplotlib is not
loaded by importing this module).
"""

from __future__ import annotations

import base64
import io
from typing import TYPE_CHECKING

import numpy as np

from rotcyl.output.animation_plan import HTML_HEAD
from rotcyl.progress import ProgressFn

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.output.animation_plan import Animation



def _png(image: np.ndarray) -> bytes:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(image).save(buf, format="PNG", optimize=False)
    return buf.getvalue()


#: The inline player: frames from ``data-frames`` of its element, no external resource.
_PLAYER_JS = """
(function(){
  var box=document.getElementById('%(id)s');
  var frames=JSON.parse(box.getAttribute('data-frames'));
  var img=box.querySelector('img'), slider=box.querySelector('input'),
      label=box.querySelector('span'), button=box.querySelector('button.play');
  var k=0, timer=null, dt=1000/%(fps)d;
  function show(i){k=(i+frames.length)%%frames.length; img.src='data:image/png;base64,'+frames[k];
    slider.value=k; label.textContent='frame '+(k+1)+' / '+frames.length;}
  function play(){ if(timer){clearInterval(timer);timer=null;button.textContent='play';}
    else{timer=setInterval(function(){show(k+1);},dt);button.textContent='pause';} }
  button.onclick=play;
  box.querySelector('button.prev').onclick=function(){show(k-1);};
  box.querySelector('button.next').onclick=function(){show(k+1);};
  slider.oninput=function(){show(parseInt(slider.value,10));};
  show(0);
})();
"""


def animation_player(
    anim: Animation,
    dpi: int = 80,
    element_id: str | None = None,
    progress: ProgressFn | None = None,
) -> str:
    """An HTML fragment that plays ``anim`` (frames embedded as PNG, inline script); its
    element id is ``element_id`` or a new random one (several players on one page)."""
    import json
    import uuid

    from rotcyl.output.animation import frames

    element_id = element_id or f"rotcyl-animation-{uuid.uuid4().hex[:12]}"

    encoded = [base64.b64encode(_png(f)).decode("ascii") for f in frames(anim, dpi, progress)]
    data = json.dumps(encoded).replace("&", "&amp;").replace("'", "&#39;")
    first = encoded[0]
    script = _PLAYER_JS % {"id": element_id, "fps": anim.fps}
    return (
        f"<div id='{element_id}' class='rotcyl-animation' data-fps='{anim.fps}' "
        f"data-frame-count='{anim.frame_count}' data-frames='{data}'>"
        f"<img alt='animation frame' src='data:image/png;base64,{first}' "
        "style='max-width:100%'><br>"
        "<button class='prev' type='button'>&lt;</button>"
        "<button class='play' type='button'>play</button>"
        "<button class='next' type='button'>&gt;</button> "
        f"<input type='range' min='0' max='{anim.frame_count - 1}' value='0' "
        "style='width:50%'> <span></span>"
        f"<p>{_escape(anim.message)}</p></div><script>{script}</script>"
    )


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def animation_html(anim: Animation, dpi: int = 80, progress: ProgressFn | None = None) -> str:
    """``anim`` as one self-contained HTML page."""
    return (
        HTML_HEAD + "<title>rotcyl animation</title></head>"
        "<body style='font-family:sans-serif'>"
        f"{animation_player(anim, dpi, progress=progress)}</body></html>\n"
    )
