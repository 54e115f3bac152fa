"""The ``chamferless`` command line.

Each sub-command lives in its own module ``planner.cli.<name>`` exposing
``register(subparsers)``, which adds its parser and sets ``func``.  Bad input
(a spec, an option, an impossible state) ends with one line on stderr and
exit code 2; nothing else is ever printed as a traceback to the user.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from contacts.errors import InputError, MechanicsError
from planner.cli.verbose import verbose_logging

# Sub-command modules, in the order ``--help`` lists them.
COMMAND_MODULES = (
    "planner.cli.plan",
    "planner.cli.study",
    "planner.cli.state",
    "planner.cli.enumerate",
    "planner.cli.check",
    "planner.cli.simulate",
    "planner.cli.sweep",
    "planner.cli.configs",
    "planner.cli.export",
)


# --help is read in a terminal: plain text, not the module docstring's reStructuredText
DESCRIPTION = ("Plan force-controlled insertion of chamferless rectangular parts (after Caine, "
               "1985):\nspecs in YAML, strategies, evidence and simulated trials out.")
EPILOG = ("exit codes: 0 a working strategy or a complete answer; 2 bad input (one line on "
          "stderr);\n3 a complete run that answers no (the report says why); 141 the reader "
          "of stdout left.\n'chamferless COMMAND --help' for a command; docs/guide.md for "
          "everything.")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, no usage dump
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    from planner import __version__

    parser = _Parser(prog="chamferless", description=DESCRIPTION, epilog=EPILOG,
                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"chamferless {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    from planner.output import Terminated

    parser = build_parser()
    args = parser.parse_args(argv)
    from planner.cli.summary import JSON_COMMANDS

    as_json = getattr(args, "format", None) == "json" and args.command in JSON_COMMANDS
    try:
        with verbose_logging(bool(getattr(args, "verbose", False))):
            rc = _run(args, as_json)
        sys.stdout.flush()
    except (InputError, MechanicsError) as exc:
        print(f"chamferless: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("chamferless: interrupted", file=sys.stderr)
        return 130
    except Terminated as exc:
        print(f"chamferless: terminated by signal {exc.signum}; nothing was written",
              file=sys.stderr)
        return 128 + exc.signum
    except BrokenPipeError:
        # The reader went away (``chamferless enumerate | head -1``): stop quietly, as a
        # program killed by SIGPIPE would; further writes go nowhere.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
        return 141
    return int(rc or 0)


def _run(args, as_json: bool) -> int:
    if not as_json:
        return int(args.func(args) or 0)
    # the text summary is replaced by one JSON object built from the files
    import contextlib
    import io

    from planner.cli.stdout import write_stdout
    from planner.cli.summary import dumps, summary

    with contextlib.redirect_stdout(io.StringIO()):
        rc = int(args.func(args) or 0)
    write_stdout(dumps(summary(args.command, args, rc)) + "\n")
    return rc


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
