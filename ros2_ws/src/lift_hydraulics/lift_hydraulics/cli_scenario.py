"""``lift-scenario FILE.yaml``: run a scripted scenario on the pure emulator, one JSON object per scan on stdout.

Exit codes: 0 when the scenario ran with every safety invariant holding; 1 when an invariant broke
(the message names it and the scan); 2 on a malformed scenario or parameter file.
"""

from __future__ import annotations

import json
import sys

from youbot_core.cli_args import ArgumentParser
from youbot_core.errors import YoubotError
from youbot_core.declared_params import from_mapping, node_params, read_params_file

from lift_hydraulics.invariants import InvariantError
from lift_hydraulics.lift_params import LiftParams
from lift_hydraulics.scenario import load_scenario, run

PROG = "lift-scenario"


def main(argv: list[str] | None = None) -> int:
    parser = ArgumentParser(prog=PROG, description=__doc__)
    parser.add_argument("scenario", help="scenario YAML file")
    parser.add_argument("--params-file", help="ROS 2 params YAML; its 'lift_node' section is the base configuration")
    args = parser.parse_args(argv)
    try:
        base = None
        if args.params_file:
            base = from_mapping(LiftParams, node_params(read_params_file(args.params_file), "lift_node"))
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
    return 0


if __name__ == "__main__":
    sys.exit(main())
