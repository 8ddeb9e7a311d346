"""What a dataset can hold: the Observable record (units, physical range, whether a row names a nozzle or
a time), the rheometer's quantities (the model's inputs) and the mixes file's ranges. Pure Python: the loader
(extrudem.evidence.data) checks every row against these before a campaign starts. Each experiment declares its own
observables, and the rig dimensions their ranges come from, in its module (extrudem.experiments);
``extrudem.experiments.OBSERVABLES`` holds them all.

A range is what the quantity can be on the rig, not what we expect of a mix: a slump between nothing
and the cone's height, a spread no narrower than the cone's base, a force that pushes. Every value must
be finite.
"""
import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Observable:
    """One measurable quantity: ``units`` maps each accepted unit to its factor to SI; the value in SI lies
    in [low, high] (``open_low``: low itself excluded); ``nozzle``: the [m] range [low, high) of the outlet
    diameter the row must name, or None (must be empty); ``times``: the [s] range of the row's time, or None
    (must be empty); ``flag``: 0 or 1. ``why`` says where the range comes from, for the error message;
    ``written``: the unit and decimals a synthetic dataset writes it in."""
    name: str
    test: str
    units: dict
    low: float
    high: float
    why: str
    open_low: bool = False
    nozzle: tuple = None
    times: tuple = None
    flag: bool = False
    written: tuple = None

    def allowed(self, factor=1.0):
        """The allowed range as text, in the unit whose factor to SI is ``factor``."""
        if self.flag:
            return "0 or 1"
        close = ")" if math.isinf(self.high) else "]"
        return f"{'(' if self.open_low else '['}{_g(self.low / factor)}, {_g(self.high / factor)}{close}"

    def read(self, value):
        """The reading an instrument gives of a specimen whose value is ``value`` (SI): the value inside [low, high],
        the nearer end outside it. The model's particles still inside the cone early in the lift span less than the
        cone's base, but the material on the base plate covers it all: a tape reads the base's 200 mm. A flag, or a
        value that is not a finite number, is returned as it is."""
        if self.flag or not isinstance(value, (int, float)) or not math.isfinite(value):
            return value
        return min(max(float(value), self.low), self.high)

    def holds(self, value):
        if self.flag:
            return value in (0.0, 1.0)
        return math.isfinite(value) and (value > self.low if self.open_low else value >= self.low) and value <= self.high


def _g(x):
    return "inf" if math.isinf(x) else f"{x:.6g}"


LENGTH = {"mm": 1e-3, "m": 1.0}
STRESS = {"Pa": 1.0, "kPa": 1e3}

# The rheometer's quantities (the paper's Table 2), in hcss.Rheology's order: the model's inputs, not a test
# the model runs.
RHEOMETER_OBSERVABLES = (
    Observable("static_yield_stress", "rheometer", STRESS, 0.0, math.inf, "a yield stress is positive", open_low=True),
    Observable("dynamic_yield_stress", "rheometer", STRESS, 0.0, math.inf, "a yield stress is positive", open_low=True),
    Observable("plastic_viscosity", "rheometer", {"Pa s": 1.0, "Pa·s": 1.0}, 0.0, math.inf, "a viscosity is >= 0"),
)
RHEOMETER = tuple(o.name for o in RHEOMETER_OBSERVABLES)

# mixes.csv: column -> (low, high, why), both open
MIX_RANGES = {
    "fineness_modulus": (1.0, 4.5, "sand below 4.75 mm, the range the grading fit covers"),
    "water_binder": (0.0, math.inf, "a mix holds water"),
    "sand_binder": (0.0, math.inf, "the model's cores are sand"),
    "max_aggregate_mm": (0.0, math.inf, "a grain has a size"),
}
