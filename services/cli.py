"""The ``rotoropt`` command line.

Each subcommand lives in its own module under :mod:`services.commands` and
exposes ``add_parser(subparsers)``, which registers the parser and sets
``func`` (called with the parsed arguments, returning the exit code).
Bad input of any kind ends with one line on stderr and exit code 2.
"""

import argparse
import importlib
import sys

from simulator.errors import InputError

COMMANDS = [
    "simulate", "modes", "serve", "optimizer", "worker", "run", "report", "reproduce", "airfoil",
]


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr and exit code 2."""

    def error(self, message):
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        sys.exit(2)


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The parser of every subcommand, or of ``only`` (start-up imports just that module)."""
    parser = _Parser(
        prog="rotoropt",
        description="Active/passive rotor blade optimization: simulator, optimizer, service.",
    )
    subparsers = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name in [only] if only else COMMANDS:
        importlib.import_module(f"services.commands.{name}").add_parser(subparsers)
    return parser


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    command = argv[0] if argv and argv[0] in COMMANDS else None
    args = build_parser(command).parse_args(argv)
    try:
        code = args.func(args)
    except InputError as err:
        sys.stderr.write(f"rotoropt {args.command}: error: {err}\n")
        return 2
    except OSError as err:
        sys.stderr.write(f"rotoropt {args.command}: error: {err}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("interrupted\n")
        return 130
    return int(code or 0)


if __name__ == "__main__":
    sys.exit(main())
