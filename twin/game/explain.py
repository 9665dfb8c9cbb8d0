"""Explanations, in one import: the prompt wrapper, the explainers and the speech queue.

The paper's explanation path (SPEC, "Engine and interaction") has three ideas, each in its own
module: the prompt (:mod:`twin.game.prompt`: the system message and the dictionary of question,
fen, move, evaluation, future, history), who answers it (:mod:`twin.game.offline` without a
network, :mod:`twin.game.explainer` for an OpenAI-compatible service) and how the answer is said
(:mod:`twin.game.speech`: sentences, a queue, espeak-ng). The game loop imports them from here.
"""

from twin.game.explainer import Explainer, OpenAIExplainer, make_explainer
from twin.game.offline import OfflineExplainer
from twin.game.prompt import SYSTEM_MESSAGE, evaluation_text, messages, prompt
from twin.game.speech import Speaker, sentences

__all__ = ["SYSTEM_MESSAGE", "Explainer", "OfflineExplainer", "OpenAIExplainer", "Speaker",
           "evaluation_text", "make_explainer", "messages", "prompt", "sentences"]
