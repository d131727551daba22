"""The HTTP API against the real server on loopback: tasks, uploads, refusals, access rules."""

from __future__ import annotations

import json

import pytest
from live_server import raw, start_server

from hsl.server.client import ServerError
from hsl.server import auth, db


@pytest.fixture(scope="module")
def api(tmp_path_factory):
    # No training here (the loop test trains); a small body limit to test 413 cheaply.
    s = start_server(tmp_path_factory.mktemp("api"), "--train-workers", "0",
                     "--max-upload", "0.05")
    yield s
    s.stop()


@pytest.fixture(scope="module")
def writer(api):
    return api.token("lab", "write")


@pytest.fixture(scope="module")
def registered(api, writer, reach_text):
    status, body, _ = raw(api, "PUT", "/v1/tasks/reach", writer,
                          {"sketch": reach_text, "sketch_name": "reach.hsl"})
    assert status == 201, body
    return body


def _edit_header(text: str, change) -> str:
    first, _, rest = text.partition("\n")
    header = json.loads(first)
    change(header)
    return json.dumps(header) + "\n" + rest


def test_register_is_checked_and_idempotent(api, writer, registered, reach_text):
    assert registered["program"] == "reach" and registered["robot"] == "toy"
    assert {s["name"]: s["hole"] for s in registered["skills"]} == {"Reach": False, "Step": True}
    status, again, _ = raw(api, "PUT", "/v1/tasks/reach", writer,
                           {"sketch": reach_text, "sketch_name": "reach.hsl"})
    assert status == 200 and again["signature_hash"] == registered["signature_hash"]
    status, bad, _ = raw(api, "PUT", "/v1/tasks/broken", writer,
                         {"sketch": reach_text.replace("calls Move, Sense", "calls Mvoe")})
    assert status == 422 and bad["error"] == "invalid_sketch"
    assert any("Mvoe" in d for d in bad["diagnostics"])
    status, bad, _ = raw(api, "PUT", "/v1/tasks/other", writer, {"sketch": reach_text})
    assert status == 422 and "no task 'other'" in bad["message"]


def test_upload_stores_whole_and_dedupes_retries(api, writer, registered, toy_demos):
    c = api.client(writer)
    first = c.upload("reach", toy_demos(0))
    assert first["duplicate"] is False and first["steps"] > 0
    assert c.upload("reach", toy_demos(0)) == {**first, "duplicate": True}
    # A re-recording of the same episode differs only in timings and versions: a duplicate.
    rerun = _edit_header(toy_demos(0), lambda h: (h["outcome"].update(wall_time=123.0),
                                                  h["versions"].update(numpy="0")))
    assert c.upload("reach", rerun)["number"] == first["number"]
    second = c.upload("reach", toy_demos(1))
    assert second["number"] == first["number"] + 1 and not second["duplicate"]
    status, content, h = raw(api, "GET", f"/v1/tasks/reach/demos/{first['number']}", writer)
    assert status == 200 and h["content-type"].startswith("application/x-ndjson")
    assert content == toy_demos(0).encode()  # byte for byte as uploaded
    listing = raw(api, "GET", "/v1/tasks/reach/demos?limit=1", writer)[1]
    assert listing["total"] >= 2 and len(listing["demos"]) == 1


def test_demonstration_of_a_changed_sketch_is_refused_naming_the_skill(api, writer,
                                                                       registered, toy_demos):
    def drop_goal(h):  # recorded with a sketch whose Step returned only x
        h["signatures"]["Step"]["returns"] = h["signatures"]["Step"]["returns"][:1]
        h.pop("signature_hash")
    status, body, _ = raw(api, "POST", "/v1/tasks/reach/demos", writer,
                          {"content": _edit_header(toy_demos(2), drop_goal)})
    assert status == 422 and body["error"] == "invalid_demonstration"
    assert "skill Step changed: returns were (x: real m), now (x: real m, goal: real m)" \
        in body["message"]
    n = raw(api, "GET", "/v1/tasks/reach", writer)[1]["demos"]
    with pytest.raises(ServerError) as e:
        api.client(writer).upload("reach", _edit_header(toy_demos(2),
                                                        lambda h: h.update(task="count")))
    assert e.value.status == 422 and "task 'count'" in e.value.message
    assert raw(api, "GET", "/v1/tasks/reach", writer)[1]["demos"] == n  # nothing stored


@pytest.mark.parametrize("content", ["", "not json\n", '{"hsl_demo": 7}\n', "[]\n",
                                     '{"hsl_demo": 1}\n'])
def test_malformed_demonstrations_get_422(api, writer, registered, content):
    status, body, _ = raw(api, "POST", "/v1/tasks/reach/demos", writer, {"content": content})
    assert status == 422, body


def test_malformed_steps_get_422_with_line_numbers(api, writer, registered, toy_demos):
    lines = toy_demos(3).splitlines()
    step = json.loads(lines[1])
    for bad in ({**step, "op": "Fly"}, {**step, "args": step["args"] + [1.0]},
                {**step, "cnt": -1}, {**step, "args": ["left"] * len(step["args"])}):
        text = "\n".join([lines[0], json.dumps(bad), *lines[2:]]) + "\n"
        status, body, _ = raw(api, "POST", "/v1/tasks/reach/demos", writer, {"content": text})
        assert status == 422 and ":2:" in body["message"], body


@pytest.mark.parametrize("change", [{"teacher": "\ud800"}, {"teacher": {"a": 1}},
                                    {"seed": 2**70}, {"seed": "7"}, {"robot": "hsr"}])
def test_malformed_headers_get_422(api, writer, registered, toy_demos, change):
    text = _edit_header(toy_demos(3), lambda h: h.update(change))
    status, body, _ = raw(api, "POST", "/v1/tasks/reach/demos", writer, {"content": text})
    assert status == 422 and (":1:" in body["message"] or "robot" in body["message"]), body


@pytest.mark.parametrize("data", [b"", b"{", b"\xff\xfe", b'{"content": 5}', b"[1]",
                                  b'{"content": "x", "extra": 1}', b"null"])
def test_malformed_bodies_get_4xx_not_500(api, writer, registered, data):
    status, body, _ = raw(api, "POST", "/v1/tasks/reach/demos", writer, data=data,
                          headers={"Content-Type": "application/json"})
    assert status == 422, body


def test_oversized_upload_gets_413(api, writer, registered):
    big = {"content": "x" * 60_000}  # the module's server allows 0.05 MB
    status, body, _ = raw(api, "POST", "/v1/tasks/reach/demos", writer, big)
    assert status == 413 and body["error"] == "too_large"
    # Much larger than the limit: still a clean 413 for a client that sends it all first.
    with pytest.raises(ServerError) as e:
        api.client(writer, retries=0).upload("reach", "x" * 3_000_000)
    assert e.value.status == 413 and "limit of 52428 bytes" in e.value.message


def test_every_request_without_a_valid_token_is_401(api, writer, registered):
    assert raw(api, "GET", "/v1/health")[0] == 200
    for token in (None, "nope", "hsl_" + "A" * 43, writer[:-1] + ("A" if writer[-1] != "A"
                                                                   else "B")):
        for method, path in (("GET", "/v1/tasks"), ("GET", "/v1/tasks/reach/policy"),
                             ("POST", "/v1/tasks/reach/demos"), ("GET", "/v1/nothing")):
            status, _, h = raw(api, method, path, token, data=b"{" if method == "POST"
                                  else None)
            assert status == 401 and h["www-authenticate"].startswith("Bearer"), (token, path)
    status, _, _ = raw(api, "GET", "/v1/tasks", None, headers={"Authorization": f"Basic {writer}"})
    assert status == 401


def test_revoked_token_is_refused(api):
    token = api.token("lab", "read")
    assert raw(api, "GET", "/v1/whoami", token)[1] == {"project": "lab", "scope": "read"}
    con = db.connect(api.db)
    try:
        auth.revoke(con, max(t.id for t in auth.listing(con)))
    finally:
        con.close()
    assert raw(api, "GET", "/v1/whoami", token)[0] == 401


def test_read_scope_cannot_write(api, registered, reach_text, toy_demos):
    reader = api.token("lab", "read")
    assert raw(api, "GET", "/v1/tasks/reach/status", reader)[0] == 200
    for method, path, body in (("PUT", "/v1/tasks/x", {"sketch": reach_text}),
                               ("POST", "/v1/tasks/reach/demos", {"content": toy_demos(4)}),
                               ("POST", "/v1/tasks/reach/train", None),
                               ("PUT", "/v1/tasks/reach/related/x", None)):
        status, out, _ = raw(api, method, path, reader, body)
        assert status == 403 and out["error"] == "forbidden", path


def test_other_projects_see_nothing(api, writer, registered, reach_text, toy_demos):
    stranger = api.token("elsewhere", "write")
    assert raw(api, "GET", "/v1/tasks", stranger)[1] == {"tasks": []}
    missing = raw(api, "GET", "/v1/tasks/no-such-task", stranger)[1]
    for method, path, body in (("GET", "/v1/tasks/reach", None),
                               ("GET", "/v1/tasks/reach/demos/1", None),
                               ("GET", "/v1/tasks/reach/policy", None),
                               ("POST", "/v1/tasks/reach/demos", {"content": toy_demos(0)}),
                               ("POST", "/v1/tasks/reach/train", None)):
        status, out, _ = raw(api, method, path, stranger, body)
        assert status == 404, path
        # The same answer as for a name that exists nowhere: existence does not leak.
        assert out["message"] == missing["message"].replace("no-such-task", "reach")
    # Its own task of the same name is a different task.
    assert raw(api, "PUT", "/v1/tasks/reach", stranger, {"sketch": reach_text})[0] == 201
    assert raw(api, "GET", "/v1/tasks/reach", stranger)[1]["demos"] == 0


def test_related_tasks_and_sketch_changes(api, writer, registered, reach_text, toy_demos):
    status, t2, _ = raw(api, "PUT", "/v1/tasks/reach2", writer,
                        {"sketch": reach_text, "program_task": "reach", "related": ["reach"]})
    assert status == 201 and t2["related"] == ["reach"]
    links = raw(api, "GET", "/v1/tasks/reach2/related", writer)[1]["links"]
    assert links == [{"task": "reach2", "related": "reach", "shared_skills": ["Reach", "Step"],
                      "differing_skills": []}]
    assert raw(api, "PUT", "/v1/tasks/reach2/related/reach", writer)[0] == 200
    assert raw(api, "PUT", "/v1/tasks/reach2/related/reach2", writer)[0] == 422
    assert raw(api, "PUT", "/v1/tasks/reach2/related/ghost", writer)[0] == 422
    assert raw(api, "DELETE", "/v1/tasks/reach2/related/reach", writer)[0] == 204
    assert raw(api, "DELETE", "/v1/tasks/reach2/related/reach", writer)[0] == 404
    # A sketch that changes a signature cannot replace one that has demonstrations.
    api.client(writer).upload("reach", toy_demos(5))
    changed = reach_text.replace("calls Move, Sense\n", "calls Move, Sense, Look\n")
    status, body, _ = raw(api, "PUT", "/v1/tasks/reach", writer, {"sketch": changed})
    assert status == 409 and "skill Step changed" in body["message"], body
    # Changing only a tolerance keeps the signatures: accepted, and a retraining is queued.
    tighter = reach_text.replace("tolerance Move (1 cm)", "tolerance Move (5 mm)")
    status, body, _ = raw(api, "PUT", "/v1/tasks/reach", writer,
                          {"sketch": tighter, "sketch_name": "reach.hsl"})
    assert status == 200
    assert raw(api, "GET", "/v1/tasks/reach/status", writer)[1]["state"] == "queued"


def test_unknown_methods_and_paths(api, writer):
    status, _, h = raw(api, "PATCH", "/v1/tasks/reach", writer, data=b"{}")
    assert status == 405 and h["allow"] == "GET, PUT"
    assert raw(api, "GET", "/v1/tasks/" + "x" * 100, writer)[0] == 422
    assert raw(api, "GET", "/v1/tasks/reach/demos/0", writer)[0] == 422
    assert raw(api, "GET", "/v1/tasks/reach/demos?limit=100000", writer)[0] == 422
