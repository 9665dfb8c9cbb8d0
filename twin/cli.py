"""The ``twin`` command line: one subcommand per job.

This module only assembles the parser from the subcommand modules and runs it; the commands
live beside what they drive (``twin/<package>/commands.py``) and take their argument helpers
from :mod:`twin.arguments`, never from here.

Every error a user can cause is a :class:`twin.errors.TwinError`; it is printed on one line,
``twin: error: ...``, and the command exits with status 2, without a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable, Sequence

from twin.errors import TwinError

#: Exit status of a command that failed on bad input.
EXIT_ERROR = 2
#: Modules that add subcommands: each has ``register(subparsers)``, which adds its parsers with
#: ``set_defaults(func=...)``; a func takes the parsed args and returns the exit status. They
#: must import MuJoCo, torch and the like lazily, inside their funcs. A module whose package is
#: absent is skipped; one that fails to import for another reason fails loudly.
SUBCOMMAND_MODULES = (
    "twin.scenes.commands",
    "twin.assets.commands",
    "twin.perception.commands",
    "twin.robot.commands",
    "twin.datagen.commands",
    "twin.train.commands",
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
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        func: Callable[[argparse.Namespace], int] = args.func
        return func(args)
    except TwinError as exc:
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"twin: error: {message}", file=sys.stderr)
        return EXIT_ERROR
    except KeyboardInterrupt:
        print("twin: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
