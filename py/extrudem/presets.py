"""The resolution presets and the constants several modules share, in one place.

A preset names a resolution; each experiment (extrudem.experiments) states what it means for its own
test (coarse-graining factor, container size, durations, settling tolerance) in its ``presets`` table,
which must hold exactly these names:

* ``test``: coarse, seconds to a minute per run, for pytest;
* ``quick``: coarser than the paper, minutes per run, for command 1 and the diagnosis;
* ``paper``: the paper's resolution (real particle sizes, the paper's containers and durations), hours.
"""
from extrudem.validate import require

NAMES = ("test", "quick", "paper")

D_MAX_MM = 4.75         # [mm] the paper's largest aggregate (sand below the 4.75 mm sieve): the nozzle ratio's unit
PISTON_SPEED = 0.015    # [m/s] the paper's simulated piston (its experiment: 0.020)
CONVEYOR_SPEED = 0.020  # [m/s] the paper's simulated conveyor (its experiment: 0.005)


def check(name, what="preset"):
    """ParameterError unless ``name`` is a preset."""
    require(what, name, name in NAMES, f"one of {', '.join(NAMES)}")
    return name
