"""Tests of twin.game.explainer: the OpenAI-compatible client against a local server.

The server is Python's own ``http.server`` on 127.0.0.1, on a port the system picks, in a thread
that is shut down after each test: nothing leaves the machine.
"""

import json
import socket
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import chess
import pytest

from twin.game.errors import GameError
from twin.game.explainer import (OpenAIExplainer, PAPER_MODEL, completions_url,
                                 make_explainer)
from twin.game.offline import OfflineExplainer
from twin.game.prompt import SYSTEM_MESSAGE, prompt

PROMPT = prompt("explain the last move", chess.Board(), chess.Move.from_uci("e2e4"), None, [], [])


class _Service(BaseHTTPRequestHandler):
    """Answers like a chat-completions service; ``server.mode`` picks the answer."""

    def do_POST(self):  # noqa: N802 (http.server's name)
        length = int(self.headers["Content-Length"])
        self.server.seen.append({"path": self.path, "auth": self.headers["Authorization"],
                                 "body": json.loads(self.rfile.read(length))})
        mode = self.server.mode
        if mode == "slow":
            time.sleep(1.0)
        if mode == "500":
            self.send_error(500, "Internal Server Error")
            return
        payload = (b"<html>not json</html>" if mode == "garbage" else json.dumps(
            {"choices": [{"message": {"role": "assistant",
                                      "content": " I opened with e4. It frees my bishop. "}}]}
        ).encode())
        self.send_response(200)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(payload)))
        self.end_headers()
        self.wfile.write(payload)

    def log_message(self, *args):  # keep the test output clean
        pass


@pytest.fixture
def service():
    server = ThreadingHTTPServer(("127.0.0.1", 0), _Service)
    server.mode, server.seen = "ok", []
    server.daemon_threads = True
    thread = threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.05},
                              daemon=True)
    thread.start()
    try:
        yield server
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=5)


def _base(server):
    return f"http://127.0.0.1:{server.server_address[1]}"


def test_the_client_posts_the_prompt_and_returns_the_answer(service):
    answer = OpenAIExplainer(_base(service), "sk-test").explain(PROMPT)
    assert answer == "I opened with e4. It frees my bishop."
    (request,) = service.seen
    assert request["path"] == "/v1/chat/completions"
    assert request["auth"] == "Bearer sk-test"
    assert request["body"]["model"] == PAPER_MODEL == "gpt-4-0613"
    system, user = request["body"]["messages"]
    assert system["content"] == SYSTEM_MESSAGE and json.loads(user["content"]) == PROMPT


@pytest.mark.parametrize("mode, words", [("500", "HTTP 500"), ("garbage", "no chat answer")])
def test_a_failing_service_is_one_line_without_the_key(service, mode, words):
    service.mode = mode
    with pytest.raises(GameError, match=words) as caught:
        OpenAIExplainer(_base(service), "sk-secret").explain(PROMPT)
    message = str(caught.value)
    assert "\n" not in message and "sk-secret" not in message and _base(service) in message


def test_a_service_that_does_not_answer_in_time_is_one_line(service):
    service.mode = "slow"
    with pytest.raises(GameError, match="could not be reached"):
        OpenAIExplainer(_base(service), "k", timeout_s=0.2).explain(PROMPT)


def test_nobody_listening_is_one_line():
    with socket.socket() as probe:  # a port that was free a moment ago and is closed now
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    with pytest.raises(GameError, match="could not be reached"):
        OpenAIExplainer(f"http://127.0.0.1:{port}", "k", timeout_s=2).explain(PROMPT)


@pytest.mark.parametrize("endpoint", ["http://h:8000", "http://h:8000/", "http://h:8000/v1",
                                      "http://h:8000/v1/chat/completions"])
def test_a_base_address_or_the_full_route_are_the_same_url(endpoint):
    assert completions_url(endpoint) == "http://h:8000/v1/chat/completions"


def test_no_http_address_is_refused():
    with pytest.raises(GameError, match="not an http"):
        completions_url("ftp://h/v1")


def test_the_service_is_used_only_with_an_endpoint_and_a_key():
    assert isinstance(make_explainer(), OfflineExplainer)
    assert isinstance(make_explainer("http://127.0.0.1:9", "k"), OpenAIExplainer)
    with pytest.raises(GameError, match="both an endpoint and a key"):
        make_explainer("http://127.0.0.1:9", None)
