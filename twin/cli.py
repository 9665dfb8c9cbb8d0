"""The ``twin`` command line: one subcommand per job.

This module only assembles the parser from the subcommand modules and runs it; the commands
live beside what they drive (``twin/<package>/commands.py``) and take their argument helpers
from :mod:`twin.arguments`, never from here.

Every error a user can cause is a :class:`twin.errors.TwinError`; it is printed on one line,
``twin: error: ...``, and the command exits with status 2, without a traceback. A reader that
closes the pipe early (``twin datagen inspect DIR | head``) ends the command quietly with status
141, as a shell reports a tool that SIGPIPE ended (128 + 13), and no traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import select
import sys
from collections.abc import Callable, Sequence

from twin.errors import TwinError

#: Exit status of a command that failed on bad input.
EXIT_ERROR = 2
#: Exit status when the reader of standard output closed it early (128 + SIGPIPE, as a shell
#: reports ``seq 100000 | head -1`` under ``set -o pipefail``).
EXIT_BROKEN_PIPE = 141
#: Modules that add subcommands: each has ``register(subparsers)``, which adds its parsers with
#: ``set_defaults(func=...)``; a func takes the parsed args and returns the exit status. They
#: must import MuJoCo, torch and the like lazily, inside their funcs. A module whose package is
#: absent is skipped; one that fails to import for another reason fails loudly.
SUBCOMMAND_MODULES = (
    "twin.scenes.commands",
    "twin.assets.commands",
    "twin.perception.commands",
    "twin.robot.commands",
    "twin.closedloop.commands",
    "twin.game.commands",
    "twin.datagen.commands",
    "twin.train.commands",
    "twin.train.ship_commands",
)


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line, like every other error."""

    def error(self, message: str):  # noqa: D401 - argparse's signature
        sub = self.prog.partition(" ")[2]
        raise TwinError(f"{sub}: {message}" if sub else message)


def build_parser() -> argparse.ArgumentParser:
    """Return the parser of the ``twin`` command."""
    parser = _Parser(prog="twin", description="chess-twin: a MuJoCo twin of the OpenChessRobot")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for module_name in SUBCOMMAND_MODULES:
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name is None or not (module_name + ".").startswith(exc.name + "."):
                raise  # a missing dependency inside the module, not a missing module
            continue
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    try:
        try:
            return _run(argv)
        finally:
            sys.stdout.flush()  # a closed pipe shows here, not in the interpreter's exit
    except BrokenPipeError:
        if not _stdout_closed():
            raise  # a pipe of the work itself (a worker's, a subprocess's): not the reader's
        # The Python documentation's recipe (signal docs, "Note on SIGPIPE"): point stdout at
        # devnull, so that the interpreter's last flush of what is still buffered succeeds.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
        return EXIT_BROKEN_PIPE


def _stdout_closed() -> bool:
    """Whether standard output is a pipe whose reader has gone (poll reports an error on it)."""
    try:
        poller = select.poll()
        poller.register(sys.stdout.fileno(), 0)
        return any(event & (select.POLLERR | select.POLLHUP) for _, event in poller.poll(0))
    except (OSError, ValueError, AttributeError):  # no file descriptor (a test's capture)
        return True


def _run(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        func: Callable[[argparse.Namespace], int] = args.func
        return func(args)
    except TwinError as exc:
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"twin: error: {message}", file=sys.stderr)
        return EXIT_ERROR
    except BrokenPipeError:
        raise
    except OSError as exc:  # an I/O failure in the middle of the work (a full disk, say)
        where = f": {exc.filename}" if exc.filename else ""
        print(f"twin: error: {exc.strerror or exc}{where}", file=sys.stderr)
        return EXIT_ERROR
    except KeyboardInterrupt:
        print("twin: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
