"""``lift-scenario FILE.yaml``: run a scripted scenario on the pure emulator, one JSON object per scan on stdout.

Exit codes: 0 when the scenario ran with every safety invariant holding; 1 when an invariant broke
(the message names it and the scan); 2 on a malformed scenario or parameter file (one line naming
it); 3 on an internal error (one line: a bug to report, never a traceback).
"""

from __future__ import annotations

import json
import sys

from lift_hydraulics.invariants import InvariantError
from lift_hydraulics.scenario import load_scenario, params_from_file, run
from youbot_core.cli_args import ArgumentParser
from youbot_core.errors import YoubotError

PROG = "lift-scenario"


def main(argv: list[str] | None = None) -> int:
    parser = ArgumentParser(prog=PROG, description=__doc__)
    parser.add_argument("scenario", help="scenario YAML file")
    parser.add_argument("--params-file", help="ROS 2 params YAML; its 'lift_node' section is the base configuration")
    args = parser.parse_args(argv)
    try:
        base = params_from_file(args.params_file) if args.params_file else None
        scenario = load_scenario(args.scenario, base=base)
        out = sys.stdout
        for record in run(scenario):
            out.write(json.dumps(record.to_json_dict()) + "\n")
        out.flush()
    except YoubotError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    except InvariantError as exc:
        sys.stdout.flush()
        print(f"{PROG}: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # e.g. piped into `head`
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        return 130
    except Exception as exc:
        sys.stdout.flush()
        print(f"{PROG}: internal error (a bug, please report it): {type(exc).__name__}: {exc}", file=sys.stderr)
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
