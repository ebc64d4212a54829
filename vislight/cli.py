"""The ``vislight`` command line: one sub-command per module listed in COMMANDS."""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

__all__ = ["COMMANDS", "main"]

#: Sub-command -> (module with ``add_arguments(parser)`` and ``run(args)``, help).
COMMANDS: dict[str, tuple[str, str]] = {
    "demo": ("vislight.demo", "render the built-in default scene to a PNG"),
    "render": ("vislight.figure", "render a mesh file to a PNG report figure"),
    "study": ("vislight.study", "measure what accuracy costs in time"),
}


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``vislight`` command line; returns the exit status."""
    parser = argparse.ArgumentParser(prog="vislight", description="explicit, exact lighting")
    sub = parser.add_subparsers(dest="command", required=True)
    modules = {}
    for name, (module_name, help_text) in COMMANDS.items():
        module = importlib.import_module(module_name)
        modules[name] = module
        module.add_arguments(sub.add_parser(name, help=help_text, description=help_text))
    args = parser.parse_args(argv)
    try:
        return int(modules[args.command].run(args) or 0)
    except (ValueError, TypeError) as exc:
        print(f"vislight {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
