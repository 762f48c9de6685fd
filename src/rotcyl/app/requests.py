"""Every request to the page checked before it reaches a callback, and every value before
it reaches the model.

Two gates, both built from what the page declares, so a control or callback added to it is
covered without a line here:

* :class:`RequestGuard` (WSGI, in front of the Flask server): the ``Host`` header must be
  this machine's (``localhost``, an IP address, or the host the server was bound to;
  otherwise 421, so a DNS-rebinding page in the user's browser cannot drive the app); a
  body of at most :data:`MAX_REQUEST_BYTES` (413 beyond, refused from its
  ``Content-Length`` before it is read), not compressed (415); a callback request is
  JSON nested at most :data:`MAX_JSON_DEPTH` levels, naming a registered callback's outputs
  and exactly its inputs and states, by id and property (400 otherwise). A refusal is a
  one-line ``text/plain`` body; nothing reaches Dash's handler, so the server prints no
  traceback.
* :class:`ValueChecks` (in every callback, :func:`checked_callback`): each input value
  against its control in the layout (a slider's number between its ends, a dropdown's
  option, a style a mapping of names to short values). A refused value is shown in the
  page as one line naming the control (``bore [mm] = True is refused: ...``).
"""

from __future__ import annotations

import functools
import io
import ipaddress
import json
import math
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from typing import Any

from rotcyl.config.text import quote
from rotcyl.errors import ConfigError

#: Largest request body [bytes]: a callback request of the page is a few kB.
MAX_REQUEST_BYTES = 1 << 20
#: Deepest nesting of a callback request's JSON [-] (the page's is four levels).
MAX_JSON_DEPTH = 32
#: The path of Dash's callback requests.
CALLBACK_PATH = "/_dash-update-component"
#: Host names of this machine that are always answered.
LOCAL_NAMES = ("localhost",)
#: Characters of a style value accepted [-].
STYLE_VALUE_LIMIT = 200

Check = Callable[[Any], None]


class Refused(ConfigError):
    """A value the page refuses (the one-line message names the control)."""


# --------------------------------------------------------------------------- values


def _number(name: str, low: float, high: float, none: bool) -> Check:
    def check(value: Any) -> None:
        if value is None and none:
            return
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise Refused(
                f"{name} has the wrong type ({type(value).__name__} {quote(value)}): allowed "
                f"is a number from {low:g} to {high:g}"
            )
        finite = math.isfinite(value) if isinstance(value, float) else True
        if not (finite and low <= value <= high):
            raise Refused(f"{name} = {quote(value)} is refused: allowed is a number from {low:g} to {high:g}")

    return check


def _choice(name: str, options: Sequence[Any]) -> Check:
    def check(value: Any) -> None:
        if isinstance(value, bool) or not isinstance(value, str | int | float) or value not in options:
            shown = ", ".join(quote(o) for o in options[:12])
            raise Refused(f"{name} = {quote(value)} is refused: allowed are {shown}")

    return check


def _boolean(name: str) -> Check:
    def check(value: Any) -> None:
        if value is not None and not isinstance(value, bool):
            raise Refused(f"{name} = {quote(value)} is refused: allowed are true and false")

    return check


def _style(name: str) -> Check:
    def check(value: Any) -> None:
        if value is None:
            return
        if not isinstance(value, dict) or len(value) > 64:
            raise Refused(f"{name} = {quote(value)} is refused: allowed is a style, a table of names")
        for key, item in value.items():
            scalar = isinstance(item, str | int | float) and not isinstance(item, bool)
            if not scalar or (isinstance(item, str) and len(item) > STYLE_VALUE_LIMIT):
                raise Refused(f"{name}: {quote(key)} = {quote(item)} is refused: allowed are short values")
            if isinstance(item, float) and not math.isfinite(item):
                raise Refused(f"{name}: {quote(key)} = {quote(item)} is refused: allowed are finite numbers")

    return check


def _options(raw: Any) -> list[Any]:
    out = []
    for option in raw or ():
        out.append(option.get("value") if isinstance(option, Mapping) else option)
    return out


def _walk(component: Any) -> Iterator[Any]:
    yield component
    children = getattr(component, "children", None)
    if isinstance(children, list | tuple):
        for child in children:
            yield from _walk(child)
    elif children is not None and hasattr(children, "to_plotly_json"):
        yield from _walk(children)


class ValueChecks:
    """The check of each ``(component id, property)`` of a layout a callback may take.

    Parameters
    ----------
    layout : dash component
        The page's layout. A ``Slider`` (or ``RangeSlider``) gives its ``value`` (a
        number from ``min`` to ``max``, None where a slider is off) and ``disabled``; a
        ``Dropdown`` its ``value`` (one of its options); an ``Input`` of type number its
        ``value`` (between its ``min`` and ``max``, if any); every component its
        ``style``. A control is named by its label (``html.Label(htmlFor=id)``).
    """

    def __init__(self, layout: Any) -> None:
        parts = list(_walk(layout))
        labels = {
            getattr(c, "htmlFor", None): c.children
            for c in parts
            if type(c).__name__ == "Label" and isinstance(getattr(c, "children", None), str)
        }
        self.checks: dict[tuple[str, str], Check] = {}
        for part in parts:
            ident = getattr(part, "id", None)
            if not isinstance(ident, str):
                continue
            name = str(labels.get(ident, ident))
            kind = type(part).__name__
            self.checks[(ident, "style")] = _style(f"{name} (style)")
            if kind in ("Slider", "RangeSlider"):
                self.checks[(ident, "value")] = _number(name, float(part.min), float(part.max), True)
                self.checks[(ident, "disabled")] = _boolean(f"{name} (disabled)")
            elif kind == "Dropdown":
                self.checks[(ident, "value")] = _choice(name, _options(part.options))
            elif kind == "Input" and getattr(part, "type", None) == "number":
                low = getattr(part, "min", None)
                high = getattr(part, "max", None)
                self.checks[(ident, "value")] = _number(
                    name,
                    -math.inf if low is None else float(low),
                    math.inf if high is None else float(high),
                    True,
                )

    def covers(self, ident: Any, prop: str) -> bool:
        """True when a check exists for this input or state."""
        return isinstance(ident, str) and (ident, prop) in self.checks

    def check(self, ident: str, prop: str, value: Any) -> None:
        """Refuse ``value`` of ``ident.prop`` unless its control allows it.

        Raises
        ------
        Refused
            One line naming the control and what it allows.
        """
        self.checks[(ident, prop)](value)


def checked_callback(
    checks: ValueChecks,
    dependencies: Sequence[Any],
    refusal: Callable[[str], Any],
) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """A callback whose arguments are checked first, as one request checker for them all.

    Parameters
    ----------
    checks : ValueChecks
        The page's value checks.
    dependencies : sequence of dash.Input or dash.State
        The callback's inputs, then states, in the order Dash passes their values.
    refusal : callable
        ``refusal(message) -> outputs``: what the callback returns for a refused value
        (the page shows the one-line message).

    Raises
    ------
    ValueError
        When a dependency has no check (a control the page declares without one).
    """
    keys = [(d.component_id, d.component_property) for d in dependencies]
    missing = [k for k in keys if not checks.covers(*k)]
    if missing:
        raise ValueError(f"no value check for the callback inputs {missing}")

    def decorate(function: Callable[..., Any]) -> Callable[..., Any]:
        @functools.wraps(function)
        def run(*values: Any) -> Any:
            try:
                if len(values) != len(keys):
                    raise Refused(f"the request has {len(values)} values: allowed are {len(keys)}")
                for (ident, prop), value in zip(keys, values, strict=True):
                    checks.check(ident, prop, value)
            except Refused as exc:
                return refusal(str(exc))
            return function(*values)

        run.rotcyl_checked = True  # type: ignore[attr-defined]
        return run

    return decorate


# --------------------------------------------------------------------------- HTTP


def _depth_ok(text: str, limit: int) -> bool:
    """True when JSON ``text`` nests at most ``limit`` levels (brackets outside strings)."""
    depth, in_string, escaped = 0, False, False
    for ch in text:
        if in_string:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_string = False
        elif ch == '"':
            in_string = True
        elif ch in "[{":
            depth += 1
            if depth > limit:
                return False
        elif ch in "]}":
            depth -= 1
    return True


def _host_name(header: str) -> str:
    """The host of a ``Host`` header without its port (``[::1]:8050`` -> ``::1``)."""
    host = header.strip().lower()
    if host.startswith("["):
        return host[1 : host.find("]")] if "]" in host else host
    return host.rsplit(":", 1)[0] if host.count(":") == 1 else host


def host_allowed(header: str | None, bound: Iterable[str] = ()) -> bool:
    """True for this machine's names: ``localhost`` (``*.localhost``), any IP address (a
    literal address is no DNS-rebinding risk) and the ``bound`` host names."""
    if not header:
        return False
    host = _host_name(header)
    if host in LOCAL_NAMES or host.endswith(".localhost") or host in {b.lower() for b in bound}:
        return True
    try:
        ipaddress.ip_address(host)
    except ValueError:
        return False
    return True


class RequestGuard:
    """WSGI middleware in front of the page (see the module docstring).

    Parameters
    ----------
    app : WSGI callable
        The Flask server's ``wsgi_app``.
    callbacks : callable
        ``callbacks() -> mapping``: Dash's callback map (output id -> its ``inputs`` and
        ``state``), read per request so callbacks registered later are known.
    """

    def __init__(self, app: Callable[..., Any], callbacks: Callable[[], Mapping[str, Any]]) -> None:
        self.app = app
        self.callbacks = callbacks
        self.hosts: set[str] = set()

    def allow_host(self, host: str) -> None:
        """Answer requests naming ``host`` too (the address the server is bound to)."""
        self.hosts.add(host)

    def __call__(self, environ: dict[str, Any], start_response: Callable[..., Any]) -> Iterable[bytes]:
        refusal = self.refusal(environ)
        if refusal is not None:
            status, message = refusal
            body = (message + "\n").encode("utf-8")
            start_response(
                status,
                [("Content-Type", "text/plain; charset=utf-8"), ("Content-Length", str(len(body)))],
            )
            return [body]
        return self.app(environ, start_response)

    def refusal(self, environ: dict[str, Any]) -> tuple[str, str] | None:
        """``(HTTP status, one-line message)`` of a refused request, or None."""
        if not host_allowed(environ.get("HTTP_HOST"), self.hosts):
            return "421 Misdirected Request", (
                f"rotcyl app: Host {quote(environ.get('HTTP_HOST'))} is refused: allowed are "
                "localhost, this machine's addresses and the host the app was started on"
            )
        try:
            length = int(environ.get("CONTENT_LENGTH") or 0)
        except ValueError:
            return "400 Bad Request", "rotcyl app: Content-Length is not a number"
        if length > MAX_REQUEST_BYTES or length < 0:
            return "413 Content Too Large", (
                f"rotcyl app: a request of {length} bytes is refused: allowed are at most "
                f"{MAX_REQUEST_BYTES} bytes"
            )
        encoding = environ.get("HTTP_CONTENT_ENCODING", "identity").strip().lower()
        if encoding not in ("", "identity"):
            return "415 Unsupported Media Type", (
                f"rotcyl app: Content-Encoding {quote(encoding)} is refused: allowed is identity"
            )
        if environ.get("PATH_INFO") != CALLBACK_PATH or environ.get("REQUEST_METHOD") != "POST":
            return None
        body = environ["wsgi.input"].read(MAX_REQUEST_BYTES + 1) if length or _chunked(environ) else b""
        if len(body) > MAX_REQUEST_BYTES:
            return "413 Content Too Large", (
                f"rotcyl app: a request of more than {MAX_REQUEST_BYTES} bytes is refused"
            )
        environ["wsgi.input"] = io.BytesIO(body)  # read again by Dash
        environ["CONTENT_LENGTH"] = str(len(body))
        environ.pop("HTTP_TRANSFER_ENCODING", None)
        why = self.callback_defect(body)
        return None if why is None else ("400 Bad Request", f"rotcyl app: a callback request is refused: {why}")

    def callback_defect(self, body: bytes) -> str | None:
        """Why ``body`` is not a request of a registered callback, or None."""
        try:
            text = body.decode("utf-8")
        except UnicodeDecodeError:
            return "the body is not UTF-8"
        if not _depth_ok(text, MAX_JSON_DEPTH):
            return f"the JSON is nested more than {MAX_JSON_DEPTH} levels"
        try:
            doc = json.loads(text)
        except (ValueError, RecursionError):
            return "the body is not JSON"
        if not isinstance(doc, dict):
            return f"the body is a JSON {type(doc).__name__}, not an object"
        unknown = set(doc) - {"output", "outputs", "inputs", "state", "changedPropIds"}
        if unknown:
            return f"unknown fields {', '.join(sorted(map(quote, unknown)))}"
        output = doc.get("output")
        spec = self.callbacks().get(output) if isinstance(output, str) else None
        if spec is None:
            return f"output {quote(output)} is no callback of the page"
        for field, declared in (("inputs", spec.get("inputs", [])), ("state", spec.get("state", []))):
            given = doc.get(field, [])
            why = _items_defect(field, given, declared)
            if why is not None:
                return why
        declared = spec.get("output", [])
        declared = declared if isinstance(declared, list | tuple) else [declared]
        wanted = [
            {"id": getattr(o, "component_id", None), "property": getattr(o, "component_property", None)}
            for o in declared
        ]
        outputs = doc.get("outputs")
        why = _items_defect("outputs", [outputs] if isinstance(outputs, dict) else outputs, wanted)
        if why is not None:
            return why
        changed = doc.get("changedPropIds", [])
        if not isinstance(changed, list) or not all(isinstance(c, str) for c in changed):
            return "changedPropIds is not a list of names"
        return None


def _chunked(environ: Mapping[str, Any]) -> bool:
    return "chunked" in str(environ.get("HTTP_TRANSFER_ENCODING", "")).lower()


def _items_defect(field: str, given: Any, declared: Sequence[Mapping[str, Any]]) -> str | None:
    """Why the request's ``inputs`` (or ``state``) are not the callback's, or None."""
    if not isinstance(given, list):
        return f"{field} is not a list"
    if len(given) != len(declared):
        return f"{field} has {len(given)} items: the callback takes {len(declared)}"
    for k, (item, want) in enumerate(zip(given, declared, strict=True)):
        if not isinstance(item, dict):
            return f"{field}[{k}] is not an item of id, property and value"
        if item.get("id") != want.get("id") or item.get("property") != want.get("property"):
            return (
                f"{field}[{k}] is {quote(item.get('id'))}.{quote(item.get('property'))}: the "
                f"callback takes {quote(want.get('id'))}.{quote(want.get('property'))}"
            )
    return None
