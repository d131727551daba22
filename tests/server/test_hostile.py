"""Hostile uploads and what the owner can do about a bad demonstration, on the real server."""

from __future__ import annotations

import json

import pytest
from live_server import raw, start_server

from hsl.server.client import ServerError

KINDS = ["integer 10**309 in args", "integer of 4301 digits", "depth 1e400", "cnt 10**4000",
         "args 1e308", "args NaN", "args -Infinity", "nested 100000 deep"]


@pytest.fixture(scope="module")
def api(tmp_path_factory):
    s = start_server(tmp_path_factory.mktemp("hostile"), "--train-workers", "0")
    yield s
    s.stop()


@pytest.fixture(scope="module")
def writer(api, reach_text):
    token = api.token("lab", "write")
    assert raw(api, "PUT", "/v1/tasks/reach", token, {"sketch": reach_text})[0] == 201
    return token


@pytest.mark.parametrize("kind", KINDS)
def test_hostile_numbers_get_the_documented_422_and_nothing_is_stored(api, writer, toy_demos,
                                                                       hostile_steps, kind):
    lines = toy_demos(0).splitlines()
    lines[1] = hostile_steps(lines[1])[kind]
    status, body, h = raw(api, "POST", "/v1/tasks/reach/demos", writer,
                          {"content": "\n".join(lines) + "\n"})
    assert status == 422, body
    assert h["content-type"] == "application/json"
    assert body["error"] == "invalid_demonstration" and ":2: " in body["message"]
    assert set(body) == {"error", "message", "diagnostics"}
    assert raw(api, "GET", "/v1/tasks/reach", writer)[1]["demos"] == 0


def test_the_owner_removes_a_demonstration_and_numbers_are_not_reused(api, writer, toy_demos,
                                                                      capsys):
    from hsl.cli.main import main
    c = api.client(writer)
    first, second = c.upload("reach", toy_demos(1)), c.upload("reach", toy_demos(2))
    reader = api.token("lab", "read")
    path = f"/v1/tasks/reach/demos/{second['number']}"
    assert raw(api, "DELETE", path, reader)[0] == 403
    assert raw(api, "DELETE", path, api.token("elsewhere", "write"))[0] == 404
    assert main(["remove", str(second["number"]), "--task", "reach", "--server", api.url,
                 "--token", writer]) == 0
    assert f"removed demonstration {second['number']}" in capsys.readouterr().out
    status, body, _ = raw(api, "DELETE", path, writer)
    assert status == 404 and body["error"] == "not_found"
    assert raw(api, "GET", path, writer)[0] == 404
    listing = raw(api, "GET", "/v1/tasks/reach/demos", writer)[1]
    assert [d["number"] for d in listing["demos"]] == [first["number"]]
    # The removed episode can be uploaded again; it gets a new number, never the old one.
    again = c.upload("reach", toy_demos(2))
    assert not again["duplicate"] and again["number"] == second["number"] + 1
    with pytest.raises(ServerError) as e:
        c.remove("reach", 10**6)
    assert e.value.status == 404
