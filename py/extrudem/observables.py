"""What a dataset can hold: each observable with its test, units and physical range, and the test rigs'
dimensions those ranges come from (the paper's, Secs. 2.2 and 2.4). Pure Python: the loader
(extrudem.data) checks every row against these before a campaign starts, and the scenarios build the same
rigs from the same numbers.

A range is what the quantity can be on the rig, not what we expect of a mix: a slump between nothing
and the cone's height, a spread no narrower than the cone's base, a force that pushes. Every value must
be finite.
"""
import math
from dataclasses import dataclass

# ASTM C143 slump cone [m] (Sec. 2.2)
CONE = {"top_diameter": 0.100, "bottom_diameter": 0.200, "height": 0.300}
CONE_VOLUME = math.pi * CONE["height"] / 12 * (CONE["top_diameter"] ** 2 + CONE["top_diameter"] * CONE["bottom_diameter"]
                                               + CONE["bottom_diameter"] ** 2)  # [m3], 5.50 L
THINNEST_LAYER = 0.001  # [m]: no concrete spreads thinner; bounds the slump flow by the cone's volume
SLUMP_TEST_TIME = 150.0  # [s] after the lift starts: ASTM C143 completes the test within 2 1/2 minutes

# Piston extruder (Sec. 2.4)
BARREL_DIAMETER = 0.050  # [m]
BARREL_LENGTH = 0.300    # [m]
BELT_WIDTH = 0.200       # [m], the roller band the filament is laid on
EXTRUSION_RECORD = 60.0  # [s] of force data per test
SMALLEST_NOZZLE = 0.005  # [m]: the narrowest outlet the extrusion scenario builds (below the barrel's 50 mm)
DENSEST_INGREDIENT = 3150.0  # [kg/m3], cement: no mix is denser, so the barrel holds at most this much per m3


@dataclass(frozen=True)
class Observable:
    """One measurable quantity: ``units`` maps each accepted unit to its factor to SI; the value in SI lies
    in [low, high] (``open_low``: low itself excluded); ``nozzle``: the row names an outlet diameter
    (required) or none (must be empty); ``times``: the [s] range of the row's time, or None (must be empty).
    ``why`` says where the range comes from, for the error message."""
    name: str
    test: str
    units: dict
    low: float
    high: float
    why: str
    open_low: bool = False
    nozzle: bool = False
    times: tuple = None
    flag: bool = False

    def allowed(self, factor=1.0):
        """The allowed range as text, in the unit whose factor to SI is ``factor``."""
        if self.flag:
            return "0 or 1"
        close = ")" if math.isinf(self.high) else "]"
        return f"{'(' if self.open_low else '['}{_g(self.low / factor)}, {_g(self.high / factor)}{close}"

    def holds(self, value):
        if self.flag:
            return value in (0.0, 1.0)
        return math.isfinite(value) and (value > self.low if self.open_low else value >= self.low) and value <= self.high


def _g(x):
    return "inf" if math.isinf(x) else f"{x:.6g}"


LENGTH = {"mm": 1e-3, "m": 1.0}
STRESS = {"Pa": 1.0, "kPa": 1e3}
NOZZLE_RANGE = (SMALLEST_NOZZLE, BARREL_DIAMETER)  # [m] outlet diameters: the barrel's own excluded
SLUMP_TIMES = (0.0, SLUMP_TEST_TIME)  # [s] a timed slump row is a reading during the test, from the lift's start
_RECORD = (0.0, EXTRUSION_RECORD)
_spread_max = math.sqrt(4 * CONE_VOLUME / (math.pi * THINNEST_LAYER))
_barrel_mass = DENSEST_INGREDIENT * math.pi * BARREL_DIAMETER ** 2 / 4 * BARREL_LENGTH

OBSERVABLES = {o.name: o for o in (
    Observable("slump", "slump", LENGTH, 0.0, CONE["height"], "from nothing to the cone's height",
               times=SLUMP_TIMES),
    Observable("slump_flow", "slump", LENGTH, CONE["bottom_diameter"], _spread_max,
               "from the cone's base to its 5.5 L spread 1 mm thin", times=SLUMP_TIMES),
    Observable("extrusion_force", "extrusion", {"N": 1.0, "kN": 1e3}, 0.0, math.inf, "a piston pushes",
               nozzle=True, times=_RECORD),
    Observable("extruded_mass", "extrusion", {"kg": 1.0, "g": 1e-3}, 0.0, _barrel_mass,
               "from nothing to a full 50 x 300 mm barrel of the densest ingredient", nozzle=True, times=_RECORD),
    Observable("clogging", "extrusion", {"flag": 1.0}, 0.0, 1.0, "clogged: 1, not: 0", nozzle=True, flag=True),
    Observable("filament_width", "extrusion", LENGTH, 0.0, BELT_WIDTH, "above nothing, at most the 200 mm belt",
               open_low=True, nozzle=True),
    Observable("static_yield_stress", "rheometer", STRESS, 0.0, math.inf, "a yield stress is positive", open_low=True),
    Observable("dynamic_yield_stress", "rheometer", STRESS, 0.0, math.inf, "a yield stress is positive", open_low=True),
    Observable("plastic_viscosity", "rheometer", {"Pa s": 1.0, "Pa·s": 1.0}, 0.0, math.inf, "a viscosity is >= 0"),
)}
# the rheometer's quantities, in hcss.Rheology's order: the model's inputs
RHEOMETER = tuple(name for name, o in OBSERVABLES.items() if o.test == "rheometer")

# mixes.csv: column -> (low, high, why), both open
MIX_RANGES = {
    "fineness_modulus": (1.0, 4.5, "sand below 4.75 mm, the range the grading fit covers"),
    "water_binder": (0.0, math.inf, "a mix holds water"),
    "sand_binder": (0.0, math.inf, "the model's cores are sand"),
    "max_aggregate_mm": (0.0, math.inf, "a grain has a size"),
}
