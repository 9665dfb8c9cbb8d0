"""Speaking an answer: cut into short sentences, queued, each spoken into a WAV file.

The real robot cuts the LLM's streamed answer into short sentences and queues them for speech
(SPEC, "Engine and interaction"), so that it starts talking before the whole answer is said. The
twin keeps the cut and the queue; speech is optional: ``espeak-ng`` writes one WAV per sentence
when it is installed, and without it the speaker says once that it is silent and only empties
the queue (the explanations are kept as text by the game either way).

A chess answer is full of dots that end no sentence: abbreviations ("e.g.", "i.e."), move
numbers ("1. e4", "12... Nf6"), decimals ("+0.35"); :func:`sentences` keeps them whole.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from collections import deque
from pathlib import Path

from twin.game.errors import GameError

#: Words whose final dot ends no sentence (lower case, without that dot).
ABBREVIATIONS = frozenset({"e.g", "i.e", "etc", "vs", "cf", "approx", "mr", "mrs", "ms", "dr",
                           "st", "no", "nr", "fig"})
#: A sentence end: closing punctuation, optional quotes or brackets, then white space; or a
#: blank line (a paragraph ends its sentence even without a dot).
_END = re.compile(r"[.!?]+[\"')\]]*\s+|\n\s*\n")
#: A token that reads as a move, as after a move number ("1. e4", "12... Nxf6+", "3. O-O").
_MOVE = re.compile(r"(?:[KQRBN]?[a-h]?[1-8]?x?[a-h][1-8](?:=?[QRBN])?|O-O(?:-O)?)[+#!?]*$")
#: Seconds espeak-ng has to write one sentence.
SPEAK_TIMEOUT_S = 30


def _ends_sentence(text: str, end: re.Match) -> bool:
    mark = end.group()
    if mark.count("\n") >= 2 or "!" in mark or "?" in mark:
        return True
    word = text[:end.start()].rsplit(None, 1)[-1] if text[:end.start()].strip() else ""
    word = word.lstrip("(\"'")
    if word.isdigit():  # a move number ("1. e4", "12... Nf6"), or a number ending a sentence
        following = text[end.end():].split(None, 1)
        return not (following and _MOVE.match(following[0].rstrip(".,;:")))
    return word.lower() not in ABBREVIATIONS


def sentences(text: str) -> list[str]:
    """Cut ``text`` into sentences, stripped, none empty."""
    cut, start = [], 0
    for end in _END.finditer(text):
        if _ends_sentence(text, end):
            cut.append(text[start:end.end()].strip())
            start = end.end()
    cut.append(text[start:].strip())
    return [" ".join(s.split()) for s in cut if s]


class Speaker:
    """A queue of sentences, spoken by espeak-ng into ``folder`` as 0000.wav, 0001.wav, ...

    Args:
        folder: Where the WAV files go (created when the first is written).
        binary: The espeak-ng binary; default: ``espeak-ng`` on PATH, if any.
    """

    def __init__(self, folder: str | Path, binary: str | None = None):
        self.folder = Path(folder)
        self.binary = binary or shutil.which("espeak-ng")
        self.queue: deque[str] = deque()
        self.spoken = 0
        self.note = ("" if self.binary else
                     "espeak-ng is not installed: explanations are not spoken "
                     "(apt-get install espeak-ng to hear them)")

    @property
    def available(self) -> bool:
        """Whether sentences become sound."""
        return self.binary is not None

    def say(self, text: str) -> list[str]:
        """Queue the sentences of ``text``; return them."""
        cut = sentences(text)
        self.queue.extend(cut)
        return cut

    def flush(self) -> list[Path]:
        """Speak every queued sentence, in order; return the WAV files written (none without
        espeak-ng, the queue is emptied all the same).

        Raises:
            GameError: espeak-ng failed on a sentence (the sentence stays queued).
        """
        written = []
        while self.queue:
            sentence = self.queue[0]
            if self.available:
                written.append(self._speak(sentence))
            self.queue.popleft()
        return written

    def _speak(self, sentence: str) -> Path:
        self.folder.mkdir(parents=True, exist_ok=True)
        path = self.folder / f"{self.spoken:04d}.wav"
        try:
            subprocess.run([self.binary, "-w", str(path), sentence], check=True,
                           capture_output=True, timeout=SPEAK_TIMEOUT_S)
        except (OSError, subprocess.SubprocessError) as error:
            detail = (getattr(error, "stderr", None) or b"").decode(errors="replace").strip()
            detail = detail.splitlines()[0] if detail else type(error).__name__
            raise GameError(f"{self.binary} could not speak into {path}: {detail}") from None
        self.spoken += 1
        return path
