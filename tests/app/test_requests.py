"""Malformed and hostile requests to every callback of the page (``rotcyl.app.requests``).

The callbacks and their inputs are enumerated from the Dash app's own registry
(``page.dash.callback_map``), so a callback added to the page is swept too. No request
here may reach the model: ``AppPage.view`` is replaced by a function that fails the test,
except in the one test that checks a valid request still runs. Each hostile value must be
answered 200 with the page's one-line refusal (or no change, for the reset of the
sliders); each malformed request 400, an oversized one 413, a foreign Host 421, never 500.
"""

from __future__ import annotations

import json
from typing import Any

import pytest

import rotcyl
from rotcyl.app.requests import MAX_JSON_DEPTH, MAX_REQUEST_BYTES, host_allowed

HOSTILE = (True, False, "paper", ["paper"], [50], {"a": 1}, 10**400, 1e308, -1e308, "1e-3", [[[]]])
PATH = "/_dash-update-component"


@pytest.fixture(scope="module")
def page() -> Any:
    return rotcyl.app_page("paper")


@pytest.fixture()
def client(page: Any, monkeypatch: pytest.MonkeyPatch) -> Any:
    def no_model(*_: Any) -> Any:
        raise AssertionError("a refused request reached the model")

    monkeypatch.setattr(page, "view", no_model)
    return page.dash.server.test_client()


def valid_value(page: Any, ident: str, prop: str) -> Any:
    """A value of ``ident.prop`` the page accepts (its start value)."""
    if (ident, prop) == ("base", "value"):
        return "paper"
    if prop == "style":
        return {"opacity": 1.0}
    if prop == "disabled":
        return False
    return None  # a slider switched off: accepted, and never run


def request(page: Any, output: str, values: dict[tuple[str, str], Any] | None = None) -> dict[str, Any]:
    spec = page.dash.callback_map[output]
    values = values or {}

    def items(declared: list[dict[str, str]]) -> list[dict[str, Any]]:
        return [
            {**d, "value": values.get((d["id"], d["property"]), valid_value(page, d["id"], d["property"]))}
            for d in declared
        ]

    return {
        "output": output,
        "outputs": [{"id": o.component_id, "property": o.component_property} for o in spec["output"]],
        "inputs": items(spec["inputs"]),
        "state": items(spec.get("state", [])),
        "changedPropIds": [f"{spec['inputs'][0]['id']}.{spec['inputs'][0]['property']}"],
    }


def post(client: Any, doc: Any = None, raw: bytes | str | None = None, **headers: str) -> Any:
    data = raw if raw is not None else json.dumps(doc)
    return client.post(PATH, data=data, content_type="application/json", headers=headers)


def dependencies(page: Any) -> list[tuple[str, str, str]]:
    return [
        (output, d["id"], d["property"])
        for output, spec in page.dash.callback_map.items()
        for d in [*spec["inputs"], *spec.get("state", [])]
    ]


def test_every_callback_is_a_checked_one(page: Any) -> None:
    assert len(page.dash.callback_map) >= 2
    for output, spec in page.dash.callback_map.items():
        assert getattr(spec["callback"], "rotcyl_checked", False) or getattr(
            getattr(spec["callback"], "__wrapped__", None), "rotcyl_checked", False
        ), f"the callback of {output[:60]} is not made by checked_callback"


@pytest.mark.slow
def test_hostile_values_of_every_input_are_refused_in_one_line(page: Any, client: Any) -> None:
    for output, ident, prop in dependencies(page):
        for value in HOSTILE:
            if (ident, prop) == ("base", "value") and value == "paper":
                continue  # a valid base
            if prop == "style" and isinstance(value, dict):
                continue  # a style is a table; {"a": 1} is one
            response = post(client, request(page, output, {(ident, prop): value}))
            assert response.status_code == 200, (ident, prop, value, response.data[:200])
            body = json.loads(response.data)
            shown = body.get("response", {}).get("error", {}).get("children")
            if shown is not None:  # the redraw: the page shows the refusal
                assert "\n" not in shown and ("refused" in shown or "wrong type" in shown), shown
                assert len(shown) < 300


def test_a_boolean_bore_is_not_a_one_millimetre_bore(page: Any, client: Any) -> None:
    """Issue 21 item 6: ``slider-geometry-bore = true`` ran as a 1 mm bore."""
    output = next(o for o in page.dash.callback_map if "graph-mechanism" in o)
    body = json.loads(post(client, request(page, output, {("slider-geometry-bore", "value"): True})).data)
    assert body["response"]["error"]["children"].startswith("bore [mm] has the wrong type (bool True)")


@pytest.mark.parametrize(
    ("mangle", "says"),
    [
        (lambda d: {k: v for k, v in d.items() if k != "inputs"}, "inputs"),
        (lambda d: [d], "JSON list"),
        (lambda d: {**d, "inputs": d["inputs"][:-1]}, "items: the callback takes"),
        (lambda d: {**d, "output": "graph-nope.figure"}, "no callback"),
        (lambda d: {**d, "outputs": d["outputs"][:1]}, "outputs has 1 items"),
        (lambda d: {**d, "inputs": [{"id": "x", "property": "value", "value": 1}] * len(d["inputs"])}, "the callback takes"),
        (lambda d: {**d, "streamCancel": {"id": 1}}, "unknown fields"),
        (lambda d: {**d, "changedPropIds": [1]}, "changedPropIds"),
        (lambda d: "x", "JSON str"),
    ],
)
def test_malformed_requests_are_400(page: Any, client: Any, mangle: Any, says: str) -> None:
    for output in page.dash.callback_map:
        doc = request(page, output)
        if says == "outputs has 1 items" and len(doc["outputs"]) == 1:
            continue  # a download's one output: the request is whole
        response = post(client, mangle(doc))
        assert response.status_code == 400, response.data[:200]
        text = response.data.decode()
        assert says in text and text.count("\n") == 1, text


def test_deep_huge_compressed_and_broken_bodies(page: Any, client: Any) -> None:
    deep = "[" * 100_000 + "]" * 100_000
    assert post(client, raw=deep).status_code == 400
    assert post(client, raw="[" * (MAX_JSON_DEPTH + 1) + "]" * (MAX_JSON_DEPTH + 1)).status_code == 400
    assert post(client, raw=b"\xff\xfe{").status_code == 400
    assert post(client, raw="{").status_code == 400
    assert post(client, raw='{"output": ' + "9" * 5000 + "}").status_code == 400
    big = post(client, raw="x" * (MAX_REQUEST_BYTES + 1))
    assert big.status_code == 413 and b"refused" in big.data
    zipped = post(client, raw=b"\x1f\x8b", **{"Content-Encoding": "gzip"})
    assert zipped.status_code == 415


def test_only_this_machine_is_answered(page: Any, client: Any) -> None:
    """A DNS-rebinding page names its own host: refused (421); localhost and addresses not."""
    assert client.get("/", headers={"Host": "evil.example:8050"}).status_code == 421
    assert client.get("/_dash-layout", headers={"Host": "attacker.test"}).status_code == 421
    assert client.get("/", headers={"Host": "localhost:8050"}).status_code == 200
    assert client.get("/", headers={"Host": "127.0.0.1:8050"}).status_code == 200
    assert client.get("/", headers={"Host": "[::1]:8050"}).status_code == 200
    assert host_allowed("myhost:8050", ["myhost"]) and not host_allowed("myhost.evil:1", ["myhost"])
    assert not host_allowed(None) and not host_allowed("")


def test_a_valid_request_still_runs_the_model(page: Any) -> None:
    """The gate lets the page's own requests through: the base config runs, no refusal."""
    output = next(o for o in page.dash.callback_map if "graph-mechanism" in o)
    response = post(page.dash.server.test_client(), request(page, output))
    body = json.loads(response.data)
    assert response.status_code == 200 and body["response"]["error"]["children"] == ""
    assert body["response"]["status"]["children"].startswith("rigid run of")


def test_the_real_server_answers_on_a_kept_alive_connection(page: Any) -> None:
    """Through the threaded server the CLI runs (a browser keeps its connection open, so
    the gate must read exactly the body, never wait for more): refusals come at once."""
    import http.client
    import threading
    import time

    urls: list[str] = []
    server = threading.Thread(target=page.serve, kwargs={"port": 0, "ready": urls.append}, daemon=True)
    server.start()
    deadline = time.monotonic() + 60
    while not urls and time.monotonic() < deadline:
        time.sleep(0.05)
    port = int(urls[0].rstrip("/").rsplit(":", 1)[1])
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    output = next(o for o in page.dash.callback_map if "graph-mechanism" in o)
    cases = [
        (json.dumps([1]), {}, 400),
        (json.dumps(request(page, output, {("slider-geometry-bore", "value"): True})), {}, 200),
        ("{}", {"Host": "rebind.example"}, 421),
    ]
    for body, headers, status in cases:
        start = time.monotonic()
        connection.request("POST", PATH, body=body, headers={"Content-Type": "application/json", **headers})
        response = connection.getresponse()
        response.read()
        assert response.status == status
        assert time.monotonic() - start < 10.0  # a refusal is immediate; a wait would be 30 s
    connection.request("POST", PATH, body="", headers={"Content-Length": str(MAX_REQUEST_BYTES + 1)})
    assert connection.getresponse().status == 413
