"""``motionid simulate``: a synthetic recording CSV made by a known standing controller."""

from __future__ import annotations

import argparse
import json

from motionid.cli import types
from motionid.cli.options import STANDING_LAWS, add_body_arguments, plant_from_args
from motionid.cli.outputs import check_output
from motionid.errors import MotionIdError


def _parameters(name: str, ctrl, items: list[str] | None) -> dict[str, float]:
    """The demo's true parameters of law ``name`` (controller ``ctrl``), with the ``--param
    NAME=VALUE`` items applied."""
    from motionid.demo import TRUE_PARAMETERS

    params = dict(TRUE_PARAMETERS[name])
    for item in items or []:
        if "=" not in item:
            raise MotionIdError(f"--param expects NAME=VALUE, got {item!r}")
        k, v = item.split("=", 1)
        if k not in ctrl.parameter_names:
            raise MotionIdError(f"--param: {ctrl.name} has no parameter {k!r}; "
                                f"it has {', '.join(ctrl.parameter_names)}")
        try:
            params[k] = float(v)
        except ValueError:
            raise MotionIdError(f"--param {k}: {v!r} is not a number") from None
    return params


def cmd_simulate(args) -> int:
    """``motionid simulate``: write the CSV, its comment carrying the truth, seed and segments."""
    from motionid.bundled import bundled_recording
    from motionid.controllers import make_controller
    from motionid.io import write_recording
    from motionid.io.recording_file import check_recording_name
    from motionid.standing.simulate import synthetic_recording

    check_recording_name(args.output)
    check_output(args.output, "--output", inputs=(args.segments,))
    ctrl = make_controller(args.controller)
    params = _parameters(args.controller, ctrl, args.param)
    plant = plant_from_args(args, bundled_recording())
    rec = synthetic_recording(plant, ctrl, params, duration=args.duration, seed=args.seed,
                              process_noise=args.process_noise, sensor_noise=args.sensor_noise,
                              measurement_noise=args.measurement_noise)
    comment = "synthetic: " + json.dumps({"true_parameters": params, "seed": args.seed,
                                          "segments": plant.segments.to_dict()})
    print(f"wrote {write_recording(rec, args.output, comment=comment)}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``simulate`` to the ``motionid`` parser."""

    s = sub.add_parser("simulate", help="write a synthetic recording CSV from a known controller",
                       description="Simulate a known controller under random platform pulses. "
                       "Body model: --segments or --mass/--height; default the bundled "
                       "participant 5.")
    s.add_argument("--controller", choices=STANDING_LAWS, default="pd")
    s.add_argument("--param", action="append", metavar="NAME=VALUE",
                   help="controller parameter (SI units); defaults: the demo's true values")
    add_body_arguments(s)
    s.add_argument("--duration", type=float, default=30.0, help="length [s] [30]")
    s.add_argument("--seed", type=types.seed, default=0, help="seed of perturbation and noise [0]")
    s.add_argument("--process-noise", type=float, default=0.25, help="torque noise std [N m]")
    s.add_argument("--sensor-noise", type=float, default=0.0005,
                   help="pink feedback noise RMS [rad]")
    s.add_argument("--measurement-noise", type=float, default=0.0,
                   help="noise std on recorded angles [rad]")
    s.add_argument("--output", required=True, help="recording to write (.csv, or .mot/.sto for OpenSim)")
    s.set_defaults(func=cmd_simulate)
