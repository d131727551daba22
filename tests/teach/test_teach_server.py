"""The teaching page's server, driven over HTTP: the token, one driving tab, clean ends,
and the trace of a run that follows the oracle's suggestions being the oracle's own."""

from __future__ import annotations

import http.client
import urllib.error
import urllib.parse

import pytest
from teachrun import start, start_web

from hsl.demos.format import load_set
from hsl.interp import run_episode
from hsl.robot import open_robot
from hsl.check import check_file

REACH = "programs/examples/reach.hsl"


def _status(fn) -> int:
    try:
        return fn()[0]
    except urllib.error.HTTPError as e:
        return e.code


def test_following_the_suggestions_records_the_oracles_trace(tmp_path):
    run = start_web([REACH, "reach", "--teacher", "web", "--suggest", "oracle", "--seed", "3",
                     "--trace", str(tmp_path)])
    asked = 0
    while (st := run.until("ask", "over"))["phase"] == "ask":
        assert st["ask"]["skill"] == "Step" and st["stack"][-1]["skill"] == "Step"
        assert run.follow(st) == 204
        asked += 1
    assert st["result"]["success"] and st["result"]["path"]
    assert run.result() == 0
    (demo,) = load_set(tmp_path)
    assert demo.header.teacher == "web" and str(demo.path) == st["result"]["path"]
    robot = open_robot("toy")
    oracle = run_episode(check_file(REACH), "reach", robot, seed=3, teacher="oracle")
    assert demo.steps == oracle.steps and asked == sum(s.skill == "Step" for s in oracle.steps)


def test_a_wrong_token_or_host_gets_403_and_watchers_cannot_drive(tmp_path):
    run = start_web([REACH, "reach", "--teacher", "web", "--trace", str(tmp_path),
                     "--page-timeout", "3"])
    assert _status(lambda: run.get("/", token="not-the-token")) == 403
    assert _status(lambda: run.get("/state", token="")) == 403
    assert _status(lambda: run.get("/frame", token=run.token[:-1], camera="default")) == 403
    host = urllib.parse.urlsplit(run.base)
    conn = http.client.HTTPConnection(host.hostname, host.port, timeout=30)
    conn.request("GET", f"/?token={run.token}", headers={"Host": f"rebound.example:{host.port}"})
    assert conn.getresponse().status == 403  # a name rebound to 127.0.0.1 is refused
    conn.close()
    status, page = run.get("/")
    assert status == 200 and b"Content-Security-Policy" in page
    st = run.until("ask")  # tab1 connected first: it drives
    assert run.state(client="tab2")["role"] == "watch"
    move = {"v": st["ask_v"], "kind": "choose", "op": "Move", "args": [1.0]}
    assert run.send(move, client="tab2") == 403
    assert run.send({**move, "args": ["far"]}) == 204  # refused by the teacher: asked again
    again = run.until("ask")
    assert "dx must be a number" in again["ask"]["error"] and again["ask"]["cnt"] == 0
    assert run.send({**move, "v": again["ask_v"]}) == 204
    assert run.send({**move, "v": again["ask_v"]}) == 409  # a double click does not act twice
    st = run.until("ask")
    assert st["ask"]["prev"] == "Move" and st["ask"]["ret"][0]["value"] == pytest.approx(1.0)
    assert run.send({"v": st["ask_v"], "kind": "choose", "op": None, "args": [1.0, 2.0]}) == 204
    st = run.until("ask")  # Reach's loop calls Step again with what Step returned
    assert [c["skill"] for c in st["stack"]] == ["Reach", "Step"]
    assert [a["value"] for a in st["stack"][-1]["args"]] == [1.0, 2.0]
    assert run.result() == 1  # and then the page went away


def test_a_closed_page_ends_the_run_keeping_finished_demonstrations(tmp_path, capsys):
    run = start_web([REACH, "reach", "--teacher", "web", "--suggest", "oracle",
                     "--episodes", "2", "--page-timeout", "3", "--trace", str(tmp_path)])
    while (st := run.until("ask", "end"))["phase"] == "ask":
        run.follow(st)
    assert run.send({"v": st["ask_v"], "kind": "next"}) == 204
    assert run.until("ask")["seed"] == 1  # episode 2 asks; the page now goes away
    assert run.result() == 1
    assert len(load_set(tmp_path)) == 1
    err = capsys.readouterr().err
    assert "page was closed during episode 2" in err and "the 1 finished before it" in err


def test_the_library_leaves_keeping_and_telling_to_its_caller(tmp_path, capsys):
    from hsl.teach.run import Kept, TeachOptions, teach
    program = check_file(REACH)
    kept = []

    def keep(done):
        kept.append(done)
        return Kept(tmp_path / "kept.jsonl", "pushed nowhere")

    def run_on_toy(on_ready):
        robot = open_robot("toy")
        try:
            return teach(program, robot, TeachOptions("reach", seed=3, suggest="oracle",
                                                      page_timeout=3), keep, on_ready)
        finally:
            robot.close()
    run = start(run_on_toy)
    while (st := run.until("ask", "over"))["phase"] == "ask":
        assert run.follow(st) == 204
    assert st["result"]["path"] == str(tmp_path / "kept.jsonl")
    assert st["result"]["pushed"] == "pushed nowhere" and st["result"]["reason"] == ""
    assert run.result() == 1  # episodes that succeeded
    assert [(d.episode, d.seed, d.ep.success) for d in kept] == [(0, 3, True)]
    assert capsys.readouterr() == ("", "")  # printing is the command line's
    assert not list(tmp_path.iterdir())  # and so is saving


def test_usage_errors_before_anything_is_served(capsys):
    import socket
    from hsl.cli.main import main
    assert main(["run", REACH, "reach", "--teacher", "web", "--suggest", "keyboard"]) == 2
    assert "robot toy has no such teacher to ask (it has: oracle)" in capsys.readouterr().err
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        busy = s.getsockname()[1]
        assert main(["run", REACH, "reach", "--teacher", "web", "--port", str(busy)]) == 2
    assert f"cannot serve the page on port {busy}" in capsys.readouterr().err
    assert main(["run", REACH, "reach", "--teacher", "web", "--render", "x.gif"]) == 2


def test_jogs_are_undone_and_recorded_as_one_call_already_made(tmp_path):
    run = start_web([REACH, "reach", "--teacher", "web", "--seed", "3", "--trace",
                     str(tmp_path), "--page-timeout", "3"])
    st = run.until("ask")
    (move,) = [c for c in st["ask"]["calls"] if c["name"] == "Move"]
    assert move["jog"][0]["step"] == 0.01 and not move["jogged"]
    for steps in (5, 1, 1):
        assert run.send({"v": st["ask_v"], "kind": "jog", "callee": "Move", "axis": 0,
                         "steps": steps}) == 204
    assert run.send({"v": st["ask_v"], "kind": "undo", "callee": "Move"}) == 204
    for _ in range(50):  # until the four messages are handled (states may be skipped)
        st = run.until("ask")
        (move,) = [c for c in st["ask"]["calls"] if c["name"] == "Move"]
        if move["params"][0]["value"] == pytest.approx(0.06):
            break
    assert move["jogged"] and move["params"][0]["value"] == pytest.approx(0.06)
    assert dict((n, v) for n, v, _ in st["ask"]["readings"])["cart x"] == pytest.approx(0.06)
    assert run.send({"v": st["ask_v"], "kind": "choose", "op": "Move", "args": [],
                     "jogged": True}) == 204
    st = run.until("ask")
    assert st["ask"]["prev"] == "Move" and st["ask"]["ret"][0]["value"] == pytest.approx(0.06)
    assert run.result() == 1  # the page then went away
