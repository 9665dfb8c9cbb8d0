"""Tests of twin.game.speech: sentences for the queue, the speaker with and without espeak-ng."""

import pytest

from twin.game import speech
from twin.game.errors import GameError
from twin.game.speech import Speaker, sentences


@pytest.mark.parametrize("text, expected", [
    ("I played Nf3. It develops a piece.", ["I played Nf3.", "It develops a piece."]),
    ("Good pieces, e.g. the knight, come out first. Then castle.",
     ["Good pieces, e.g. the knight, come out first.", "Then castle."]),
    ("After 1. e4 e5 2. Nf3 Nc6 the game is open. Fine.",
     ["After 1. e4 e5 2. Nf3 Nc6 the game is open.", "Fine."]),
    ("Black answers 12... Nxf6+ at once!", ["Black answers 12... Nxf6+ at once!"]),
    ("The pawn reached rank 7. Then it promotes!", ["The pawn reached rank 7.",
                                                   "Then it promotes!"]),
    ("It is +0.35 for White. Why? The bishop.", ["It is +0.35 for White.", "Why?",
                                                  "The bishop."]),
    ("One paragraph\n\nand another", ["One paragraph", "and another"]),
    ("  no end mark  ", ["no end mark"]),
    ("   ", []),
])
def test_sentences_keep_abbreviations_move_numbers_and_decimals(text, expected):
    assert sentences(text) == expected


def test_without_espeak_ng_the_speaker_says_so_and_only_empties_the_queue(tmp_path,
                                                                          monkeypatch):
    monkeypatch.setattr(speech.shutil, "which", lambda name: None)
    speaker = Speaker(tmp_path / "speech")
    assert not speaker.available and "espeak-ng is not installed" in speaker.note
    assert speaker.say("I take. You take.") == ["I take.", "You take."]
    assert list(speaker.queue) == ["I take.", "You take."]
    assert speaker.flush() == [] and not speaker.queue
    assert not (tmp_path / "speech").exists()


def _fake_espeak(tmp_path, body):
    binary = tmp_path / "espeak-ng"
    binary.write_text("#!/bin/sh\n" + body + "\n")
    binary.chmod(0o755)
    return str(binary)


def test_with_espeak_ng_each_sentence_becomes_a_wav_in_order(tmp_path):
    # Stands in for espeak-ng: "-w FILE TEXT" writes TEXT into FILE.
    binary = _fake_espeak(tmp_path, 'printf "%s" "$3" > "$2"')
    speaker = Speaker(tmp_path / "speech", binary=binary)
    assert speaker.available and speaker.note == ""
    speaker.say("First. Second.")
    speaker.say("Third.")
    written = speaker.flush()
    assert [p.name for p in written] == ["0000.wav", "0001.wav", "0002.wav"]
    assert [p.read_text() for p in written] == ["First.", "Second.", "Third."]


def test_a_failing_espeak_ng_is_one_line_and_keeps_the_sentence(tmp_path):
    binary = _fake_espeak(tmp_path, 'echo "no voice" >&2; exit 1')
    speaker = Speaker(tmp_path / "speech", binary=binary)
    speaker.say("Kept.")
    with pytest.raises(GameError, match="no voice") as caught:
        speaker.flush()
    assert "\n" not in str(caught.value) and list(speaker.queue) == ["Kept."]
