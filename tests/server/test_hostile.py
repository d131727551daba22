"""Hostile uploads and what the owner can do about a bad demonstration, on the real server."""

from __future__ import annotations

import json

import pytest
from live_server import raw, server_fixture

from hsl.server.client import ServerError

KINDS = ["integer 10**309 in args", "integer of 4301 digits", "depth 1e400", "cnt 10**4000",
         "args 1e308", "args NaN", "args -Infinity", "nested 100000 deep"]


api = server_fixture("--train-workers", "0")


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


def test_a_bug_answers_the_documented_body_not_plain_text(tmp_path):
    import anyio

    from hsl.server import auth, create_app, db
    db.init(tmp_path / "s.db")
    con = db.connect(tmp_path / "s.db")
    token = auth.create(con, "lab", "read")[0]
    con.close()
    app = create_app(tmp_path / "s.db", train=False)

    @app.get("/v1/boom")
    def boom():
        raise RuntimeError("a bug")

    sent = []

    async def receive():
        return {"type": "http.request", "body": b"", "more_body": False}

    async def send(message):
        sent.append(message)

    scope = {"type": "http", "asgi": {"version": "3.0"}, "http_version": "1.1",
             "method": "GET", "path": "/v1/boom", "raw_path": b"/v1/boom", "root_path": "",
             "scheme": "http", "query_string": b"", "server": ("127.0.0.1", 1),
             "client": ("127.0.0.1", 2),
             "headers": [(b"authorization", f"Bearer {token}".encode())]}
    with pytest.raises(RuntimeError):  # re-raised after answering, for the server's log
        anyio.run(app, scope, receive, send)
    assert sent[0]["status"] == 500
    assert (b"content-type", b"application/json") in sent[0]["headers"]
    assert json.loads(sent[1]["body"]) == {"error": "internal", "message": "internal server "
                                           "error", "diagnostics": []}
