"""Every request to the page checked before it reaches a callback.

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
* :mod:`rotcyl.app.values` (in every callback): each input value against its control in
  the layout; a refused value is shown in the page as one line naming the control.
"""

from __future__ import annotations

import io
import ipaddress
import json
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

from rotcyl.config.text import quote

#: Largest request body [bytes]: a callback request of the page is a few kB.
MAX_REQUEST_BYTES = 1 << 20
#: Deepest nesting of a callback request's JSON [-] (the page's is four levels).
MAX_JSON_DEPTH = 32
#: The path of Dash's callback requests.
CALLBACK_PATH = "/_dash-update-component"
#: The fields of a callback request, as Dash's renderer sends them (a streamed callback's
#: ``streamConnection``, ``streamDownlink`` or ``streamCancel`` is no request of this page).
FIELDS = frozenset(
    {"output", "outputs", "inputs", "state", "changedPropIds", "parsedChangedPropsIds"}
)
#: Host names of this machine that are always answered.
LOCAL_NAMES = ("localhost",)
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
        stream = environ["wsgi.input"]
        if length:
            body = stream.read(length)  # exactly the body: the connection may stay open
        elif _chunked(environ) and environ.get("wsgi.input_terminated"):
            body = stream.read(MAX_REQUEST_BYTES + 1)  # the server ends a chunked body
        else:
            body = b""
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
        unknown = set(doc) - FIELDS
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
        for field in ("changedPropIds", "parsedChangedPropsIds"):
            changed = doc.get(field, [])
            if not isinstance(changed, list) or not all(isinstance(c, str) for c in changed):
                return f"{field} is not a list of names"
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
