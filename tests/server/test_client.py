"""The stdlib client and the CLI commands around the server, without a server where possible."""

from __future__ import annotations

import socket

import pytest

from hsl.cli.main import main
from hsl.server.client import Client, Reply, ServerError, fetch_policy, split_task_url
from hsl.errors import DataError, UsageError


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_policy_urls_name_server_and_task():
    assert split_task_url("http://127.0.0.1:8765/v1/tasks/reach/policy") == \
        ("http://127.0.0.1:8765", "reach")
    assert split_task_url("http://localhost:9/hsl/v1/tasks/set_table/") == \
        ("http://localhost:9/hsl", "set_table")
    for bad in ("http://127.0.0.1:8765", "ftp://x/v1/tasks/a", "reach.policy.json"):
        with pytest.raises(UsageError):
            split_task_url(bad)


def test_transient_failures_are_retried_with_growing_backoff_then_reported():
    slept = []
    c = Client(f"http://127.0.0.1:{free_port()}", "hsl_x", retries=3, timeout=2,
               sleep=slept.append)
    with pytest.raises(ServerError) as e:
        c.status("reach")
    assert "gave up after 4 attempts" in e.value.message
    assert len(slept) == 3 and slept[0] < slept[2] and all(d <= c.max_delay for d in slept)


class _PartlyLearned:
    """A client whose server serves a policy with holes that did not validate."""

    def policy_bytes(self, task):
        return Reply(200, {"x-hsl-all-learned": "false", "x-hsl-policy-version": "3"},
                     b"not a policy")


def test_a_partly_learned_policy_is_told_to_the_caller_not_printed(capsys):
    told: list[str] = []
    with pytest.raises(DataError) as e:  # the body is no policy: the load still checks it
        fetch_policy("http://127.0.0.1:9/v1/tasks/reach/policy", None,
                     client=_PartlyLearned(), warn=told.append)
    assert told == ["the policy of task 'reach' (version 3) has holes that did not "
                    "validate yet"]
    assert "policy from http://127.0.0.1:9/v1/tasks/reach/policy" in e.value.message
    assert capsys.readouterr().err == ""


def test_cli_usage_errors(monkeypatch, capsys):
    monkeypatch.delenv("HSL_TOKEN", raising=False)
    monkeypatch.delenv("HSL_SERVER", raising=False)
    assert main(["status", "--server", "http://127.0.0.1:1", "--task", "t"]) == 2
    err = capsys.readouterr().err
    assert "no API token" in err and "(--token TOKEN)" in err
    assert main(["status", "--task", "t", "--token", "hsl_x"]) == 2
    err = capsys.readouterr().err
    assert "no server" in err and "(--server URL)" in err
    assert main(["push", "nowhere", "--server", "http://127.0.0.1:1", "--task", "t",
                 "--token", "x", "--related", "a"]) == 2


def test_token_commands(tmp_path, capsys):
    dbp = str(tmp_path / "t.db")
    assert main(["token", "create", "--db", dbp, "--project", "lab", "--scope", "write",
                 "--label", "robot-1"]) == 0
    token = capsys.readouterr().out.strip()
    assert token.startswith("hsl_") and len(token) == 47
    assert main(["token", "list", "--db", dbp]) == 0
    out = capsys.readouterr().out
    assert "robot-1" in out and "active" in out and token not in out
    assert main(["token", "revoke", "1", "--db", dbp]) == 0
    assert main(["token", "revoke", "1", "--db", dbp]) == 2
    assert "already revoked" in capsys.readouterr().err
    assert main(["token", "create", "--db", dbp, "--project", "bad name"]) == 2
    assert main(["token", "list", "--db", str(tmp_path / "no" / "t.db")]) == 2
    (tmp_path / "junk.db").write_bytes(b"not a database at all" * 100)
    assert main(["token", "list", "--db", str(tmp_path / "junk.db")]) == 2


def test_the_client_imports_without_the_server_extra():
    import subprocess
    import sys
    code = ("import sys\n"
            "for m in ('fastapi', 'uvicorn', 'starlette', 'pydantic', 'anyio', 'h11'):\n"
            "    sys.modules[m] = None  # as if not installed: importing them fails\n"
            "import hsl.server.client, hsl.cli.client\n"
            "from hsl.cli.main import main\n"
            "assert main(['remove', '0', '--task', 't', '--server', 'http://127.0.0.1:1', "
            "'--token', 'hsl_x']) == 2\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr
