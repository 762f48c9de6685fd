"""The interactive page: ``rotcyl app`` (sliders in, live figures out, in a browser).

Three steps::

    import rotcyl
    page = rotcyl.app_page("shop-air")                      # or an EngineConfig
    page.serve(port=8050)                                   # http://127.0.0.1:8050/

The page moves the geometry (stroke, bore, centre-of-mass offset), the masses, the gear
ratio, the initial speed, the load and, with ``[pneumatics]``, the supply pressure and
the valve timing (cut-off, exhaust opening), and redraws from :func:`rotcyl.simulate`:
the mechanism to scale, animated through the run; the block speed; the piston-unit
velocities; the reduced inertia J(phi); and with air the p-V loops and the air torque
against angle of the last revolution, with the cycle's figures.

Why Dash. Of the well-kept Python page frameworks (Dash, Panel, Streamlit), Dash fits
this project best:

- testable: the page is plain HTML whose elements carry stable ids (each slider, each
  number, each graph), and each Plotly graph keeps its data on its DOM node, so a
  browser test reads exactly what is drawn; the callbacks are ordinary Python functions;
- no build step and pure Python: pip installs prebuilt JavaScript bundles; no Node, no
  compilation, no browser download;
- stateless callbacks: each request carries the slider values, so the server holds no
  session state (Streamlit re-runs a whole script per interaction and keeps a session;
  Panel keeps a live Bokeh document over a websocket per session);
- load time: the page is one Flask WSGI app, up in about a second; the figures are
  computed only when a slider moves, and the mechanism animation plays in the browser
  from Plotly frames without any further request.

Modules: :mod:`~rotcyl.app.controls` (sliders and their config keys),
:mod:`~rotcyl.app.view` (the run and its numbers), :mod:`~rotcyl.app.sketch` (the
mechanism's outlines), :mod:`~rotcyl.app.figures` (Plotly figures),
:mod:`~rotcyl.app.page` (the Dash page and its server).
"""

from __future__ import annotations

from rotcyl.extras import require

require("app")  # Dash and plotly come with rotcyl[app]: the one-line hint if not
require("app", "plotly")

from rotcyl.app.page import AppPage  # noqa: E402 - after the check of the extra

__all__ = ["AppPage"]
