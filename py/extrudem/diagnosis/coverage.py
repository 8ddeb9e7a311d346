"""Intervals whose coverage is measured: split conformal calibration of the diagnosis's profile-likelihood
intervals on hidden datasets of known strength (statistics only; never imports yade).

A fit's c-interval is the connected range of strengths around the best where the deviance rises by at most
q × inflation × F(c; 1, ν) (extrudem.diagnosis.statistics.fit_one; q = 1 uncalibrated). On data made with a known strength the
*score* of a dataset is the least q whose interval holds that strength (∞ when the strength lies outside the probed
span). Over n calibration datasets the ⌈(n + 1) c⌉-th smallest score is a q whose intervals hold the truth of one
more dataset of the same kind with probability at least c, whatever the cause of the likelihood's misstatement
(split conformal prediction: Vovk, Gammerman & Shafer, Algorithmic Learning in a Random World, 2005; Angelopoulos &
Bates, Found. Trends Mach. Learn. 16 (2023) 494). "The same kind" is the design (the observations), the preset and
the way the hidden data are made; :meth:`IntervalCalibration.applies_to` checks the first two, and the factor is
never below 1 (the likelihood's own interval is the narrowest one stated).
"""
import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from extrudem.diagnosis.statistics import ONE_SIGMA
from extrudem.validate import ParameterError

LEVELS = (ONE_SIGMA, 0.95)


def conformal_factor(scores, coverage):
    """The ⌈(n + 1) coverage⌉-th smallest of ``scores`` (∞ when n is too small for that coverage), at least 1."""
    s = np.sort(np.asarray(scores, float))
    if not 0 < coverage < 1:
        raise ValueError(f"coverage {coverage!r}: allowed (0, 1)")
    if np.any(np.isnan(s)) or np.any(s < 0):
        raise ValueError("scores: each a factor >= 0 (or inf), no NaN")
    rank = math.ceil((len(s) + 1) * coverage)
    return math.inf if rank > len(s) else max(float(s[rank - 1]), 1.0)


@dataclass
class IntervalCalibration:
    """Factors on the 68 and 95 % intervals' deviance rise, with what they were calibrated on."""
    q68: float = 1.0
    q95: float = 1.0
    datasets: int = 0
    preset: str = ""
    design: list = field(default_factory=list)   # extrudem.diagnosis.diagnose.design_key of every observation in use
    source: str = ""                             # how the calibration set was made (free text)
    settings: dict = field(default_factory=dict)  # the diagnosis's: refine, packings, probe_seeds
    scores68: list = field(default_factory=list)
    scores95: list = field(default_factory=list)
    packings: list = field(default_factory=list)  # the hidden datasets' packing seeds ([]: not recorded)

    @classmethod
    def from_scores(cls, scores68, scores95, preset, design, source="", settings=None, packings=()):
        s68, s95 = [float(s) for s in scores68], [float(s) for s in scores95]
        if len(s68) != len(s95) or not s68:
            raise ValueError(f"scores: as many at 68 as at 95 %, at least one (got {len(s68)} and {len(s95)})")
        return cls(conformal_factor(s68, LEVELS[0]), conformal_factor(s95, LEVELS[1]), len(s68), preset,
                   sorted(design), source, settings=dict(settings or {}), scores68=s68, scores95=s95,
                   packings=[int(p) for p in packings])

    def held(self, scores68, scores95):
        """These factors judged on other datasets scored so: how many of their truths the 68 / 95 % intervals
        hold, beside the central 95 % range of that count for intervals that hold it as often as they say
        (binomial; the conformal factor promises at least the level, so a count below the range fails)."""
        from scipy import stats
        n = len(scores68)
        if n != len(scores95) or not n:
            raise ValueError(f"scores: as many at 68 as at 95 %, at least one (got {n} and {len(scores95)})")
        out = {"datasets": n, "q68": self.q68, "q95": self.q95}
        for name, level, q, scores in (("68", LEVELS[0], self.q68, scores68), ("95", LEVELS[1], self.q95, scores95)):
            out["held" + name] = int(sum(float(s) <= q for s in scores))
            out["range" + name] = [int(k) for k in stats.binom.interval(0.95, n, level)]
        return out

    def factor(self, coverage):
        return self.q68 if coverage == LEVELS[0] else self.q95

    def applies_to(self, design, preset):
        """'' when these factors were calibrated on this design and preset, else why not."""
        if preset != self.preset:
            return f"calibrated at preset {self.preset!r}, not {preset!r}"
        missing, extra = set(design) - set(self.design), set(self.design) - set(design)
        if missing or extra:
            return (f"calibrated on another design ({len(missing)} observations not in it, {len(extra)} of it "
                    f"missing here)")
        return ""

    def unlike(self, settings):
        """'' when the diagnosis ran as the calibration's did, else how it differs (the factor is applied, its
        coverage there is not measured)."""
        differ = [f"{k} {self.settings[k]} here {settings[k]}" for k in sorted(self.settings)
                  if k in settings and settings[k] != self.settings[k]]
        return "; ".join(differ)

    def to_json(self):
        d = asdict(self)
        for k in ("q68", "q95"):
            d[k] = None if math.isinf(d[k]) else d[k]
        d["scores68"] = [None if math.isinf(s) else s for s in self.scores68]
        d["scores95"] = [None if math.isinf(s) else s for s in self.scores95]
        return json.dumps(d, indent=1, sort_keys=True) + "\n"

    @classmethod
    def read(cls, path):
        try:
            d = json.loads(Path(path).read_text())
        except (OSError, ValueError) as e:
            raise ParameterError(f"interval calibration {path}: not readable as JSON ({e})") from None
        known = set(cls.__dataclass_fields__)
        if not isinstance(d, dict) or not {"q68", "q95", "preset", "design"} <= set(d) or set(d) - known:
            raise ParameterError(f"interval calibration {path}: keys {sorted(d) if isinstance(d, dict) else d!r}; "
                                 f"expected {sorted(known)}")
        try:
            inf = (lambda v: math.inf if v is None else float(v))
            d["q68"], d["q95"] = inf(d["q68"]), inf(d["q95"])
            d["scores68"] = [inf(s) for s in d.get("scores68", [])]
            d["scores95"] = [inf(s) for s in d.get("scores95", [])]
        except (TypeError, ValueError):
            raise ParameterError(f"interval calibration {path}: q68, q95 and the scores must be numbers (or null: ∞)") \
                from None
        for k in ("q68", "q95"):
            if not d[k] >= 1:
                raise ParameterError(f"interval calibration {path}: {k}={d[k]!r}: must be >= 1")
        if not (isinstance(d["preset"], str) and isinstance(d["design"], list) and isinstance(d.get("settings", {}), dict)):
            raise ParameterError(f"interval calibration {path}: preset a string, design a list, settings a mapping")
        return cls(**d)
