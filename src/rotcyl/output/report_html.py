"""``report.html``: one self-contained page of an output folder, written with every folder.

:func:`write_report_html` reads what a command wrote into its folder (never computing
anything again) and writes ``report.html`` beside it, before the manifest, so the
manifest lists it like every file. The page holds:

- the provenance (command line, rotcyl version, commit, time, config source) and the
  command's one-line message;
- the summary table: every scalar of ``summary.json`` (and of the other JSON files, in
  folded sections), the signal metrics as one table with units;
- a markdown report of the folder (``report.md``, ``comparison.md``) as HTML;
- every figure (``*.png``, ``*.svg``) as a ``data:`` URI, click to zoom (wheel) and pan (drag);
- for a ``timeseries.csv``: an interactive waveform plot (choose the column, hover for
  the values, drag to zoom in time, double-click to reset) on at most
  :data:`WAVEFORM_POINTS` samples, every ``k``-th sample, the last one always kept;
- every CSV file's columns with unit and meaning, the resolved ``config.toml``, and the
  list of files.

Nothing is loaded from anywhere else: no external script, style, font or image; the
script and style are inline, so the file opens offline from a ``file://`` URL.
"""

from __future__ import annotations

import csv
import html
import json
import math
from pathlib import Path
from typing import Any

from rotcyl.columns import csv_columns_document, unit_of
from rotcyl.output.markdown_html import image_uri, markdown_html

#: The report's file name.
REPORT_NAME = "report.html"
#: Most samples of a timeseries the waveform plot embeds.
WAVEFORM_POINTS = 2000
#: A summary of more rows than this is shown folded.
_FOLD_ROWS = 60
#: Most rows of one JSON file's table.
_MAX_ROWS = 400

_STYLE = """
body{font-family:system-ui,sans-serif;margin:1.5em auto;max-width:1100px;padding:0 1em;color:#1d2733}
h1{font-size:1.5em} h2{font-size:1.2em;border-bottom:1px solid #ccd;margin-top:1.6em}
table{border-collapse:collapse;margin:.5em 0;font-size:.9em}
td,th{border:1px solid #ccd;padding:.2em .5em;text-align:left;vertical-align:top}
th{background:#eef2f7} td.num{text-align:right;font-variant-numeric:tabular-nums}
pre{background:#f5f7fa;padding:.6em;overflow:auto;font-size:.85em}
figure{display:inline-block;margin:.5em;vertical-align:top}
figure img{max-width:520px;width:100%;cursor:zoom-in;border:1px solid #dde}
figcaption{font-size:.8em;color:#556}
.markdown img{max-width:100%;cursor:zoom-in} .markdown table{display:block;overflow-x:auto}
#zoom{display:none;position:fixed;inset:0;background:rgba(20,25,35,.88);z-index:9;overflow:hidden}
#zoom img{position:absolute;left:0;top:0;transform-origin:0 0;cursor:grab;max-width:none}
#zoom p{position:absolute;right:1em;top:.2em;color:#fff;font-size:.9em}
#wave{border:1px solid #ccd;width:100%;height:360px;cursor:crosshair}
#wave-readout{font-family:monospace;font-size:.9em;min-height:1.3em}
"""

_SCRIPT = r"""
(function(){
  // figures: click to open, wheel to zoom, drag to pan, click outside or Esc to close
  var box=document.getElementById('zoom'), big=box.querySelector('img');
  var s=1,x=0,y=0,drag=null;
  function place(){big.style.transform='translate('+x+'px,'+y+'px) scale('+s+')';}
  document.querySelectorAll('figure img, .markdown img').forEach(function(img){
    img.addEventListener('click',function(){big.src=img.src;s=1;x=20;y=40;place();box.style.display='block';});
  });
  box.addEventListener('wheel',function(e){e.preventDefault();var f=e.deltaY<0?1.2:1/1.2;
    x=e.clientX-(e.clientX-x)*f;y=e.clientY-(e.clientY-y)*f;s*=f;place();},{passive:false});
  big.addEventListener('mousedown',function(e){e.preventDefault();drag=[e.clientX-x,e.clientY-y];});
  window.addEventListener('mousemove',function(e){if(drag){x=e.clientX-drag[0];y=e.clientY-drag[1];place();}});
  window.addEventListener('mouseup',function(){drag=null;});
  box.addEventListener('click',function(e){if(e.target===box){box.style.display='none';}});
  window.addEventListener('keydown',function(e){if(e.key==='Escape'){box.style.display='none';}});

  // waveforms: one column against t, hover values, drag to zoom in t, double-click resets
  var node=document.getElementById('wave-data'); if(!node){return;}
  var data=JSON.parse(node.textContent), cv=document.getElementById('wave'),
      pick=document.getElementById('wave-column'), out=document.getElementById('wave-readout');
  var ctx=cv.getContext('2d'), t=data.columns.t, lo=t[0], hi=t[t.length-1], sel=null, pad=[60,15,10,30];
  function ok(q){return q!==null&&isFinite(q);}
  function size(){cv.width=cv.clientWidth;cv.height=cv.clientHeight;}
  function col(){return data.columns[pick.value];}
  function range(){var v=col(),a=Infinity,b=-Infinity;for(var i=0;i<t.length;i++){if(t[i]>=lo&&t[i]<=hi&&ok(v[i])){a=Math.min(a,v[i]);b=Math.max(b,v[i]);}}
    if(!isFinite(a)){a=0;b=1;} if(a===b){a-=1;b+=1;} var m=0.05*(b-a); return [a-m,b+m];}
  function X(v){return pad[0]+(v-lo)/(hi-lo)*(cv.width-pad[0]-pad[1]);}
  function T(px){return lo+(px-pad[0])/(cv.width-pad[0]-pad[1])*(hi-lo);}
  function draw(mark){size();var v=col(),r=range(),H=cv.height-pad[2]-pad[3];
    function Y(q){return pad[2]+(r[1]-q)/(r[1]-r[0])*H;}
    ctx.clearRect(0,0,cv.width,cv.height);ctx.strokeStyle='#99a';ctx.strokeRect(pad[0],pad[2],cv.width-pad[0]-pad[1],H);
    ctx.fillStyle='#334';ctx.font='11px sans-serif';
    for(var k=0;k<=4;k++){var q=r[0]+k*(r[1]-r[0])/4;ctx.fillText(q.toPrecision(4),2,Y(q)+4);
      var tk=lo+k*(hi-lo)/4;ctx.fillText(tk.toPrecision(4),X(tk)-12,cv.height-8);}
    ctx.fillText('t [s]',cv.width-40,cv.height-20);
    ctx.strokeStyle='#1f77b4';ctx.beginPath();var first=true;
    for(var i=0;i<t.length;i++){if(t[i]<lo||t[i]>hi||!ok(v[i])){continue;}
      if(first){ctx.moveTo(X(t[i]),Y(v[i]));first=false;}else{ctx.lineTo(X(t[i]),Y(v[i]));}}
    ctx.stroke();
    if(sel){ctx.fillStyle='rgba(31,119,180,.15)';ctx.fillRect(Math.min(sel[0],sel[1]),pad[2],Math.abs(sel[1]-sel[0]),H);}
    if(mark!==undefined){ctx.fillStyle='#d62728';ctx.beginPath();ctx.arc(X(t[mark]),Y(v[mark]),4,0,6.3);ctx.fill();}}
  function nearest(px){var tt=T(px),b=0,d=Infinity;for(var i=0;i<t.length;i++){var e=Math.abs(t[i]-tt);if(e<d){d=e;b=i;}}return b;}
  cv.addEventListener('mousemove',function(e){var px=e.offsetX;if(sel){sel[1]=px;draw();return;}
    var i=nearest(px);draw(i);out.textContent='t = '+t[i].toPrecision(6)+' s   '+pick.value+' = '+(ok(col()[i])?col()[i].toPrecision(6):'nan')+' '+data.units[pick.value];});
  cv.addEventListener('mousedown',function(e){sel=[e.offsetX,e.offsetX];});
  cv.addEventListener('mouseup',function(){if(sel&&Math.abs(sel[1]-sel[0])>4){var a=T(Math.min(sel[0],sel[1])),b=T(Math.max(sel[0],sel[1]));lo=a;hi=b;}sel=null;draw();});
  cv.addEventListener('dblclick',function(){lo=t[0];hi=t[t.length-1];draw();});
  pick.addEventListener('change',function(){draw();});
  window.addEventListener('resize',function(){draw();});
  draw();
})();
"""


def _esc(value: object) -> str:
    return html.escape(str(value), quote=True)


def _number(value: object) -> str:
    if isinstance(value, bool) or value is None:
        return _esc(value)
    if isinstance(value, float):
        return _esc(f"{value:.6g}") if math.isfinite(value) else _esc(value)
    return _esc(value)


def _flatten(
    doc: Any, prefix: str = "", out: list[tuple[str, Any]] | None = None
) -> list[tuple[str, Any]]:
    """Dotted keys and scalar values of a JSON document (short lists kept whole)."""
    out = [] if out is None else out
    if isinstance(doc, dict):
        for key, value in doc.items():
            _flatten(value, f"{prefix}.{key}" if prefix else str(key), out)
    elif isinstance(doc, list) and not all(isinstance(v, int | float | str | None) for v in doc):
        for i, value in enumerate(doc[:20]):
            _flatten(value, f"{prefix}[{i}]", out)
        if len(doc) > 20:
            out.append((prefix, f"... {len(doc)} items"))
    elif isinstance(doc, list):
        shown = ", ".join(_number(v) for v in doc[:8])
        out.append((prefix, f"[{shown}{', ...' if len(doc) > 8 else ''}] ({len(doc)} values)"))
    else:
        out.append((prefix, doc))
    return out


def _table(rows: list[tuple[str, Any]]) -> str:
    body = []
    for key, value in rows[:_MAX_ROWS]:
        text = value if isinstance(value, str) and value.startswith("[") else _number(value)
        cls = (
            " class='num'" if isinstance(value, int | float) and not isinstance(value, bool) else ""
        )
        body.append(f"<tr><th>{_esc(key)}</th><td{cls}>{text}</td></tr>")
    if len(rows) > _MAX_ROWS:
        body.append(f"<tr><td colspan='2'>... {len(rows) - _MAX_ROWS} more rows</td></tr>")
    return "<table>" + "".join(body) + "</table>"


def _signals_table(signals: dict[str, Any]) -> str:
    keys = ("mean", "min", "max", "amplitude", "frequency_hz")
    head = "<tr><th>signal</th><th>unit</th>" + "".join(f"<th>{k}</th>" for k in keys) + "</tr>"
    rows = []
    for name, metrics in signals.items():
        if not isinstance(metrics, dict):
            continue
        cells = "".join(f"<td class='num'>{_number(metrics.get(k))}</td>" for k in keys)
        rows.append(f"<tr><th>{_esc(name)}</th><td>{_esc(unit_of(name))}</td>{cells}</tr>")
    return f"<table id='signals'>{head}{''.join(rows)}</table>"


def _summary_section(doc: dict[str, Any]) -> str:
    rest = {k: v for k, v in doc.items() if k not in ("signals", "parameters")}
    rows = _flatten(rest)
    table = f"<div id='summary'>{_table(rows)}</div>"
    if len(rows) > _FOLD_ROWS:  # a long summary (a study's) stays folded under its report
        table = f"<details><summary>{len(rows)} values of summary.json</summary>{table}</details>"
    parts = ["<h2>Summary</h2>", table]
    if isinstance(doc.get("signals"), dict):
        parts += ["<h3>Signals (over the run)</h3>", _signals_table(doc["signals"])]
    return "".join(parts)


_CHUNK = 1 << 20  #: bytes read at a time when counting a CSV file's lines [-]


def _plain_lines(path: Path) -> int | None:
    """Lines of a CSV file with no quote, CR or NUL (each a csv.reader row), else None."""
    lines, last = 0, b"\n"
    with open(path, "rb") as fh:
        while chunk := fh.read(_CHUNK):
            if b'"' in chunk or b"\r" in chunk or b"\0" in chunk:
                return None
            lines += chunk.count(b"\n")
            last = chunk[-1:]
    return lines + (last != b"\n")


def _csv_shape(path: Path, lines: int | None = -1) -> tuple[list[str], int]:
    """The header and the number of data rows of a CSV file (streamed); ``lines`` its
    :func:`_plain_lines` where known (-1: not yet)."""
    lines = _plain_lines(path) if lines == -1 else lines
    with open(path, encoding="utf-8", errors="replace", newline="") as fh:
        if lines is not None:  # one row a line: only the header is split
            return next(csv.reader([fh.readline()]), []), max(lines - 1, 0)
        reader = csv.reader(fh)
        header = next(reader, [])
        return header, sum(1 for _ in reader)


def _picked_rows(path: Path) -> tuple[list[str], list[list[str]], int, int]:
    """Header, every ``step``-th row (and the last), the row count and ``step``.

    Two passes over the file, holding only the rows kept: a 600k-sample run's table is
    never in memory as a whole. A file of one row a line (:func:`_plain_lines`) is split
    only where a row is kept.
    """
    lines = _plain_lines(path)
    header, count = _csv_shape(path, lines)
    step = max(1, math.ceil(count / WAVEFORM_POINTS))
    plain = lines is not None
    picked: list[Any] = []
    last: Any = []
    # one row a line: the lines' bytes, decoded (each alone: a newline ends no character
    # of UTF-8) and split where kept
    with (
        open(path, "rb") if plain else open(path, encoding="utf-8", errors="replace", newline="")
    ) as fh:
        rows: Any = fh if plain else csv.reader(fh)
        next(rows, None)
        for k, row in enumerate(rows):
            if k % step == 0:
                picked.append(row)
            last = row
    if count and (count - 1) % step:
        picked.append(last)
    if plain:
        picked = list(csv.reader(line.decode("utf-8", errors="replace") for line in picked))
    return header, picked, count, step


def sampled_text(step: int, count: int, shown: int) -> str:
    """What the waveform plot shows of the file: ``All 1002 samples.`` or ``Every 3rd
    sample of 6001 (2001 shown, the last one always).``"""
    if step <= 1:
        return f"All {count} samples."
    suffix = "th" if 10 <= step % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(step % 10, "th")
    return f"Every {step}{suffix} sample of {count} ({shown} shown, the last one always)."


def _waveform_section(path: Path) -> str:
    header, picked, count, step = _picked_rows(path)
    if "t" not in header or not picked:
        return ""
    columns: dict[str, list[float | None]] = {}
    for j, name in enumerate(header):
        values: list[float | None] = []
        for row in picked:
            try:
                v = float(row[j])
            except (ValueError, IndexError):
                v = math.nan
            values.append(v if math.isfinite(v) else None)
        columns[name] = values
    data = {
        "file": path.name,
        "step": step,
        "columns": columns,
        "units": {n: unit_of(n) for n in header},
    }
    text = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")
    options = "".join(
        f"<option value='{_esc(n)}'{' selected' if n == 'omega_block' else ''}>"
        f"{_esc(n)} [{_esc(unit_of(n))}]</option>"
        for n in header
        if n != "t"
    )
    return (
        f"<h2>Waveforms ({_esc(path.name)})</h2>"
        f"<p>{sampled_text(step, count, len(picked))} Hover for values, "
        "drag to zoom in time, double-click to reset.</p>"
        f"<label>column <select id='wave-column'>{options}</select></label>"
        "<canvas id='wave'></canvas><div id='wave-readout'></div>"
        f"<script type='application/json' id='wave-data'>{text}</script>"
    )


def _csv_section(files: dict[str, Path]) -> str:
    parts = []
    for rel, path in files.items():
        if not rel.endswith(".csv"):
            continue
        header, n_rows = _csv_shape(path)
        doc = csv_columns_document(rel, header)
        body = "".join(
            f"<tr><th>{_esc(c)}</th><td>{_esc(d['unit'])}</td><td>{_esc(d['meaning'])}</td></tr>"
            for c, d in doc.items()
        )
        parts.append(
            f"<details><summary>{_esc(rel)}: {n_rows} rows, {len(header)} columns</summary>"
            f"<table><tr><th>column</th><th>unit</th><th>meaning</th></tr>{body}</table></details>"
        )
    return "<h2>Data files</h2>" + "".join(parts) if parts else ""


def report_html(
    folder: Path, provenance: dict[str, Any], files: dict[str, Path], figures: bool = True
) -> str:
    """The report page of ``folder`` (its files by relative path) and its provenance.

    ``figures`` False (a folder written with ``--no-figures``) puts a note where the
    figures would be.
    """
    summary: dict[str, Any] = {}
    if "summary.json" in files:
        try:
            summary = json.loads(files["summary.json"].read_text(encoding="utf-8"))
        except ValueError:
            summary = {}
    command = str(provenance.get("command_line") or "rotcyl")
    title = f"rotcyl report: {command}"
    parts = [
        "<!DOCTYPE html>",
        "<html lang='en'><head><meta charset='utf-8'>",
        "<meta name='generator' content='written by rotcyl'>",
        f"<title>{_esc(title)}</title><style>{_STYLE}</style></head><body>",
        f"<h1>{_esc(title)}</h1>",
    ]
    message = summary.get("message") if isinstance(summary, dict) else None
    if message:
        parts.append(f"<p id='message'><b>{_esc(message)}</b></p>")
    parts += [
        "<h2>Provenance</h2>",
        f"<div id='provenance'>{_table(list(provenance.items()))}</div>",
    ]
    used: set[str] = set()
    for name in ("report.md", "comparison.md"):
        if name in files:
            text = files[name].read_text(encoding="utf-8", errors="replace")
            parts += [
                f"<h2>{_esc(name)}</h2>",
                f"<div class='markdown'>{markdown_html(text, folder, used)}</div>",
            ]
    if isinstance(summary, dict) and summary:
        parts.append(_summary_section(summary))
    if not figures:
        parts.append(
            "<h2>Figures</h2><p id='no-figures'>Figures were not drawn: this folder was "
            "written with --no-figures (figures=False).</p>"
        )
    pictures = [rel for rel in files if rel.endswith((".png", ".svg")) and rel not in used]
    if pictures:
        parts.append("<h2>Figures</h2><div id='figures'>")
        for rel in pictures:
            parts.append(
                f"<figure><img alt='{_esc(rel)}' data-file='{_esc(rel)}' "
                f"src='{image_uri(files[rel])}'><figcaption>{_esc(rel)}</figcaption></figure>"
            )
        parts.append("</div>")
    if "timeseries.csv" in files:
        parts.append(_waveform_section(files["timeseries.csv"]))
    for rel, path in files.items():
        if rel.endswith(".json") and rel != "summary.json":
            try:
                doc = json.loads(path.read_text(encoding="utf-8"))
            except ValueError:
                continue
            parts.append(
                f"<details><summary>{_esc(rel)}</summary>{_table(_flatten(doc))}</details>"
            )
    parts.append(_csv_section(files))
    if "config.toml" in files:
        config = files["config.toml"].read_text(encoding="utf-8", errors="replace")
        parts += ["<h2>Configuration (config.toml)</h2>", f"<pre id='config'>{_esc(config)}</pre>"]
    listing = "".join(
        f"<tr><td>{_esc(rel)}</td><td class='num'>{path.stat().st_size}</td></tr>"
        for rel, path in files.items()
    )
    parts += [
        "<h2>Files</h2>",
        f"<table id='files'><tr><th>file</th><th>bytes</th></tr>{listing}"
        f"<tr><td>{REPORT_NAME}</td><td>this page</td></tr>"
        "<tr><td>rotcyl.json</td><td>the manifest</td></tr></table>",
        "<div id='zoom'><p>wheel: zoom, drag: pan, Esc: close</p><img alt='zoomed figure'></div>",
        f"<script>{_SCRIPT}</script></body></html>\n",
    ]
    return "\n".join(p for p in parts if p)


def write_report_html(
    folder: Path, provenance: dict[str, Any], files: dict[str, Path], figures: bool = True
) -> None:
    """Write :data:`REPORT_NAME` into ``folder`` atomically (see the module docstring)."""
    from rotcyl.output.writers import write_text_atomic

    shown = {rel: p for rel, p in sorted(files.items()) if rel != REPORT_NAME}
    write_text_atomic(folder / REPORT_NAME, report_html(folder, provenance, shown, figures))
