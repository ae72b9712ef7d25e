"""The wheel-rail interface of every track model: variable names, units, layout.

One track FMU serves any vehicle of up to ``MAX_AXLES`` axles: it has a slot of inputs
and outputs for each, and the parameter ``n_axles`` says how many are in use (the others
read zero).  Frames and signs are those of ``docs/interfaces.md``: track-following frame,
x forward along the track, y to the left, z up; wheel ``left`` is at y = +e.
"""

from __future__ import annotations

from ..common.model import Parameter, Variable

MAX_AXLES = 6
SIDES = ("left", "right")


def axle_parameters(default_offsets: tuple[float, ...] = (1.28, -1.28)) -> tuple[Parameter, ...]:
    """``n_axles`` and the position of each axle relative to the vehicle reference point."""
    params = [Parameter("n_axles", len(default_offsets), "1",
                        "Number of axles in use (inputs and outputs of higher axles read zero)",
                        low=1, high=MAX_AXLES)]
    for i in range(1, MAX_AXLES + 1):
        off = default_offsets[i - 1] if i <= len(default_offsets) else 0.0
        params.append(Parameter(f"axle{i}.offset", off, "m",
                                f"Position of axle {i} ahead of the vehicle reference point "
                                "(leading axle positive)", low=-100.0, high=100.0))
    return tuple(params)


def vehicle_inputs() -> tuple[Variable, ...]:
    return (
        Variable("vehicle.speed", "m/s", "Running speed of the vehicle along the track"),
        Variable("vehicle.position", "m", "Track position of the vehicle reference point"),
    )


def wheel_force_inputs() -> tuple[Variable, ...]:
    """Per wheel: the force of the wheel on its rail, in the track frame."""
    out = []
    for i in range(1, MAX_AXLES + 1):
        for side in SIDES:
            out += [
                Variable(f"axle{i}.{side}.force_lateral", "N",
                         f"Lateral force of the {side} wheel of axle {i} on its rail (+y: left)"),
                Variable(f"axle{i}.{side}.force_vertical", "N",
                         f"Vertical force of the {side} wheel of axle {i} on its rail (+z: up; "
                         "a wheel load pressing down is negative)"),
            ]
    return tuple(out)


RAIL_OUTPUTS = (
    ("rail_lateral", "m", "lateral position of the {side} rail head under axle {i}, "
                          "irregularity included (+y: left)"),
    ("rail_vertical", "m", "vertical position of the {side} rail head under axle {i}, "
                           "irregularity included (+z: up)"),
    ("rail_lateral_velocity", "m/s", "lateral velocity of the {side} rail head under axle {i}"),
    ("rail_vertical_velocity", "m/s", "vertical velocity of the {side} rail head under axle {i}"),
    ("rail_lateral_acceleration", "m/s2", "lateral acceleration of the {side} rail head under "
                                          "axle {i} (elastic motion plus speed^2 times the "
                                          "irregularity's curvature)"),
)

AXLE_OUTPUTS = (
    ("position", "m", "track position of axle {i}"),
    ("curvature", "1/m", "design curvature of the track at axle {i} (+: curving left)"),
    ("cant", "rad", "design cant angle of the track at axle {i} (+: left rail higher)"),
    ("track_roll", "rad", "roll angle of the rails under axle {i} (+: left rail up)"),
    ("track_roll_rate", "rad/s", "roll rate of the rails under axle {i}"),
    ("irregularity_lateral", "m", "lateral (alignment) irregularity at axle {i}"),
    ("irregularity_vertical", "m", "vertical (level) irregularity at axle {i}"),
    ("curvature_rate", "1/(m.s)", "rate of change of the design curvature at axle {i}: "
                                  "d curvature/ds times the speed"),
    ("cant_rate", "rad/s", "rate of change of the design cant angle at axle {i}: "
                           "d cant/ds times the speed"),
)


def track_outputs() -> tuple[Variable, ...]:
    """Per axle and per wheel; ordered axle by axle (see ``output_layout``)."""
    out = []
    for i in range(1, MAX_AXLES + 1):
        for name, unit, text in AXLE_OUTPUTS:
            out.append(Variable(f"axle{i}.{name}", unit, text.format(i=i)[0].upper()
                                + text.format(i=i)[1:]))
        for side in SIDES:
            for name, unit, text in RAIL_OUTPUTS:
                t = text.format(i=i, side=side)
                out.append(Variable(f"axle{i}.{side}.{name}", unit, t[0].upper() + t[1:]))
    return tuple(out)


#: outputs per axle, in the order of ``track_outputs``
OUTPUTS_PER_AXLE = len(AXLE_OUTPUTS) + len(SIDES) * len(RAIL_OUTPUTS)
