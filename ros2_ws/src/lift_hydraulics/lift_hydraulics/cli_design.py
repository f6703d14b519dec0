"""``design-report``: print every sizing figure of the lift (and the design's stepper motor) as a table."""

from __future__ import annotations

import sys

from lift_hydraulics.design import design_rows, format_report
from youbot_core.cli_args import ArgumentParser


def main(argv: list[str] | None = None) -> int:
    parser = ArgumentParser(prog="design-report", description=__doc__)
    parser.parse_args(argv)
    print(format_report(design_rows()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
