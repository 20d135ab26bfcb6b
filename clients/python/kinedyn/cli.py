"""`kinedyn` command line: one module per command group, each with register(subparsers).

Errors from bad input print one line naming the file and the reason, and exit with 2.
"""

import argparse
import importlib
import sys

# Command groups, each a module kinedyn.cli_<name> with register(subparsers).
COMMAND_MODULES = [
    "kinedyn.cli_model",
    "kinedyn.cli_dynamics",
    "kinedyn.cli_motion",
    "kinedyn.cli_cloth",
    "kinedyn.cli_scenario",
    "kinedyn.cli_render",
    "kinedyn.cli_client",
    "kinedyn.cli_fight",
    "kinedyn.cli_loadtest",
    "kinedyn.cli_actions",
    "kinedyn.cli_view",
    "kinedyn.cli_replay",
]


class CliError(Exception):
    """A user-facing error: printed as one line, exit status 2."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="kinedyn", description="kinedyn command line")
    sub = parser.add_subparsers(dest="command", required=True)
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        result = args.func(args)
    except CliError as exc:
        print(f"kinedyn: error: {exc}", file=sys.stderr)
        return 2
    except Exception as exc:  # errors from the core carry file, line and reason
        if type(exc).__name__ == "KinedynError" or isinstance(exc, (OSError, ValueError)):
            print(f"kinedyn: error: {exc}", file=sys.stderr)
            return 2
        raise
    return int(result or 0)


if __name__ == "__main__":
    sys.exit(main())
