"""Each value a callback of the page takes, checked against its control before the model.

:class:`ValueChecks` reads the page's layout: every control with an id gives the check of
its properties a callback may take (a slider's number between its ends, a dropdown's
option, a style a table of short values, ...); :func:`checked_callback` wraps a callback
so that its arguments pass those checks first, and a refused value becomes the page's
one-line refusal naming the control (``bore [mm] = True is refused: ...``). The server's
gate in front of the callbacks is :mod:`rotcyl.app.requests`.

Pure: no Dash import, no files.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import Any

from rotcyl.config.text import quote
from rotcyl.errors import ConfigError

#: Characters of a style value accepted [-].
STYLE_VALUE_LIMIT = 200

Check = Callable[[Any], None]


class Refused(ConfigError):
    """A value the page refuses (the one-line message names the control)."""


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


def _count(name: str) -> Check:
    def check(value: Any) -> None:
        if value is None:
            return
        if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= 2**53:
            raise Refused(f"{name} = {quote(value)} is refused: allowed is a count of clicks")

    return check


def _text(name: str, limit: int = 1000) -> Check:
    def check(value: Any) -> None:
        if value is not None and (not isinstance(value, str) or len(value) > limit):
            raise Refused(f"{name} = {quote(value)} is refused: allowed is a text of at most {limit} characters")

    return check


def _subset(name: str, options: Sequence[Any]) -> Check:
    one = _choice(name, options)

    def check(value: Any) -> None:
        if value is None:
            return
        if not isinstance(value, list) or len(value) > len(options):
            raise Refused(f"{name} = {quote(value)} is refused: allowed is a list of its options")
        for item in value:
            one(item)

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
        ``Dropdown`` or ``RadioItems`` its ``value`` (one of its options, a list of them
        for a multi-dropdown or a ``Checklist``); an ``Input`` of type number its ``value``
        (between its ``min`` and ``max``, if any), another ``Input`` a short text; every
        component its ``style`` and ``n_clicks``. A control is named by its label
        (``html.Label(htmlFor=id)``).
    names : mapping of str to str, optional
        Names of controls whose label is another's (a slider beside its number entry).
    """

    def __init__(self, layout: Any, names: Mapping[str, str] | None = None) -> None:
        parts = list(_walk(layout))
        labels = {
            getattr(c, "htmlFor", None): c.children
            for c in parts
            if type(c).__name__ == "Label" and isinstance(getattr(c, "children", None), str)
        }
        labels.update(names or {})
        self.checks: dict[tuple[str, str], Check] = {}
        for part in parts:
            ident = getattr(part, "id", None)
            if not isinstance(ident, str):
                continue
            name = str(labels.get(ident, ident))
            kind = type(part).__name__
            self.checks[(ident, "style")] = _style(f"{name} (style)")
            self.checks[(ident, "n_clicks")] = _count(f"{name} (clicks)")
            if kind in ("Slider", "RangeSlider"):
                self.checks[(ident, "value")] = _number(name, float(part.min), float(part.max), True)
                self.checks[(ident, "disabled")] = _boolean(f"{name} (disabled)")
            elif kind in ("Dropdown", "RadioItems"):
                options = _options(part.options)
                multi = getattr(part, "multi", False)
                self.checks[(ident, "value")] = (_subset if multi else _choice)(name, options)
            elif kind == "Checklist":
                self.checks[(ident, "value")] = _subset(name, _options(part.options))
            elif kind in ("Input", "Textarea") and getattr(part, "type", None) not in ("number", "range"):
                self.checks[(ident, "value")] = _text(name)
            elif kind == "Input":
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
