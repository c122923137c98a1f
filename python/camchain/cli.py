"""Command line: parse, call the API, print."""

import sys


def main(argv: list[str] | None = None) -> int:
    print("camchain", file=sys.stderr)
    return 0
