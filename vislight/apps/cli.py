"""The ``vislight`` command line: one sub-command per module listed in COMMANDS.

Errors are one line on stderr, ``vislight CMD: error: ...``, and the exit status says
whose fault it was: 2 for bad input (an option, a file, an output path: anything refused
before the work starts, and every ``ValueError``/``TypeError`` naming a field), 1 for a
failure during the work (a write that fails, an error inside VTK). ``--debug`` adds the
traceback. Warnings are one line too: ``vislight CMD: warning: ...``. See
docs/reliability.md.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import traceback
import warnings
from collections.abc import Sequence
from typing import Any, NoReturn

__all__ = ["COMMANDS", "EXIT_BAD_INPUT", "EXIT_FAILURE", "main"]

#: Sub-command -> (module with ``add_arguments(parser)`` and ``run(args)``, help).
COMMANDS: dict[str, tuple[str, str]] = {
    "demo": ("vislight.apps.demo", "render the built-in default scene to a PNG"),
    "lab": ("vislight.apps.lab.app", "serve the lighting lab: every formula live in the browser"),
    "render": ("vislight.apps.batch", "render mesh or scene files, series and sweeps to PNGs"),
    "study": ("vislight.apps.study", "measure what accuracy costs in time"),
}

#: Exit status for input refused (options, files, paths, values).
EXIT_BAD_INPUT = 2
#: Exit status for a failure while doing the work (writing, rendering).
EXIT_FAILURE = 1


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line (exit status 2)."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _status(exc: BaseException) -> int:
    from vislight.io.output import OutputPathError

    if isinstance(exc, OutputPathError | ValueError | TypeError | FileNotFoundError):
        return EXIT_BAD_INPUT
    return EXIT_FAILURE  # OutputError at write time, RuntimeError, MemoryError, ...


def _message(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) if str(exc) else ""
    if isinstance(exc, ValueError | TypeError | OSError) and text:
        return text
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``vislight`` command line; returns the exit status.

    Examples
    --------
    >>> from vislight.apps.cli import main
    >>> main(["demo", "--size", "0x10"])
    2
    """
    parser = _Parser(prog="vislight", description="explicit, exact lighting")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    modules = {}
    for name, (module_name, help_text) in COMMANDS.items():
        module = importlib.import_module(module_name)
        modules[name] = module
        sp = sub.add_parser(name, help=help_text, description=help_text)
        sp.add_argument(
            "--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS
        )
        module.add_arguments(sp)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help (0) or a usage error (2), already printed
        return int(exc.code or 0) if isinstance(exc.code, int) else EXIT_BAD_INPUT
    prog = f"vislight {args.command}"
    debug = bool(getattr(args, "debug", False))

    def one_line_warning(message: Any, category: Any, *_: Any, **__: Any) -> None:
        text = " ".join(str(message).split())
        print(f"{prog}: warning: {category.__name__}: {text}", file=sys.stderr)

    with warnings.catch_warnings():
        if not debug:
            warnings.showwarning = one_line_warning
        try:
            return int(modules[args.command].run(args) or 0)
        except KeyboardInterrupt:
            print(f"{prog}: interrupted", file=sys.stderr)
            return 130
        except Exception as exc:  # noqa: BLE001 - the one place every error is reported
            if debug:
                traceback.print_exc()
            print(f"{prog}: error: {_message(exc)}", file=sys.stderr)
            return _status(exc)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
