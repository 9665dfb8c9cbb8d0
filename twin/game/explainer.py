"""Who answers a question: the explainer interface and the OpenAI-compatible HTTP client.

The paper's robot sends its prompt (:mod:`twin.game.prompt`) to GPT-4-0613. The twin speaks to
any service with OpenAI's ``/v1/chat/completions`` interface (OpenAI itself, a local llama.cpp or
vLLM server), through the standard library's urllib, so that no client library becomes a
dependency. It is used only when the user gives an endpoint and a key; the default is
:class:`twin.game.offline.OfflineExplainer`. Any network or HTTP failure is one
:class:`GameError` line that names the address and never the key. The answer is fetched whole,
not streamed: the sentences are queued for speech after it arrives (:mod:`twin.game.speech`).
"""

from __future__ import annotations

import http.client
import json
import urllib.error
import urllib.parse
import urllib.request
from typing import Protocol

from twin.game.errors import GameError
from twin.game.offline import OfflineExplainer
from twin.game.prompt import messages

#: The paper's model (SPEC).
PAPER_MODEL = "gpt-4-0613"
#: The chat-completions route under an OpenAI-compatible base address.
ROUTE = "/v1/chat/completions"


class Explainer(Protocol):
    """Anything that turns a prompt dictionary into an answer."""

    def explain(self, prompt_dict: dict) -> str:
        ...


def completions_url(endpoint: str) -> str:
    """The chat-completions URL of ``endpoint``: a base address ("http://host:8000"), its
    ``/v1``, or the full route, all accepted.

    Raises:
        GameError: ``endpoint`` is no http(s) address.
    """
    parts = urllib.parse.urlsplit(endpoint.strip())
    if parts.scheme not in ("http", "https") or not parts.netloc:
        raise GameError(f"the explanation endpoint {endpoint!r} is not an http(s) address")
    path = parts.path.rstrip("/")
    if not path.endswith(ROUTE):
        path = path[:-len("/v1")] + ROUTE if path.endswith("/v1") else path + ROUTE
    return urllib.parse.urlunsplit((parts.scheme, parts.netloc, path, "", ""))


class OpenAIExplainer:
    """Asks an OpenAI-compatible chat service.

    Args:
        endpoint: Base address of the service (see :func:`completions_url`).
        key: The API key, sent as a bearer token.
        model: The model name (the paper's GPT-4-0613 by default).
        timeout_s: Seconds to wait for the answer.
    """

    def __init__(self, endpoint: str, key: str, model: str = PAPER_MODEL,
                 timeout_s: float = 30):
        if not key:
            raise GameError("an explanation endpoint needs an API key")
        self.url = completions_url(endpoint)
        self.model = model
        self.timeout_s = timeout_s
        self._key = key

    def explain(self, prompt_dict: dict) -> str:
        body = json.dumps({"model": self.model, "messages": messages(prompt_dict),
                           "temperature": 0}).encode()
        request = urllib.request.Request(
            self.url, data=body, method="POST",
            headers={"Content-Type": "application/json", "Authorization": f"Bearer {self._key}"})
        try:
            with urllib.request.urlopen(request, timeout=self.timeout_s) as response:
                raw = response.read()
        except urllib.error.HTTPError as error:
            raise GameError(f"the explanation service at {self.url} answered HTTP "
                            f"{error.code} {error.reason}") from None
        except (urllib.error.URLError, OSError, http.client.HTTPException) as error:
            reason = getattr(error, "reason", error)
            raise GameError(f"the explanation service at {self.url} could not be reached: "
                            f"{reason}") from None
        try:
            answer = json.loads(raw)["choices"][0]["message"]["content"]
        except (ValueError, KeyError, IndexError, TypeError):
            raise GameError(f"the explanation service at {self.url} sent no chat answer "
                            f"(first bytes: {raw[:60]!r})") from None
        if not isinstance(answer, str) or not answer.strip():
            raise GameError(f"the explanation service at {self.url} sent an empty answer")
        return answer.strip()


def make_explainer(endpoint: str | None = None, key: str | None = None,
                   model: str = PAPER_MODEL, timeout_s: float = 30) -> Explainer:
    """The HTTP client when both ``endpoint`` and ``key`` are given, else the offline one.

    Raises:
        GameError: Only one of ``endpoint`` and ``key`` is given.
    """
    if endpoint and key:
        return OpenAIExplainer(endpoint, key, model=model, timeout_s=timeout_s)
    if endpoint or key:
        raise GameError("explanations by a service need both an endpoint and a key")
    return OfflineExplainer()
