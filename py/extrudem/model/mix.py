"""Concrete mixes: aggregate grading, proportions, rheology -> cores and shells of the DEM particles.

Assumptions (each a choice where the paper is silent, see docs/scenarios.md):

* **Grading.** The paper's Fig. 1 curves are not in its text; only the fineness modulus (FM) is. We use
  a power-law (Fuller-type) grading P(d) = (d / d_max)^n with d_max = 4.75 mm (the stated maximum
  aggregate size) and n fitted so that the standard FM — cumulative percentages retained on the
  4.75, 2.36, 1.18, 0.6, 0.3 and 0.15 mm sieves, divided by 100 — equals the stated value.
* **Cores and paste.** Aggregate coarser than the core cut size ``d_cut`` becomes DEM cores; the
  finer sand belongs to the mortar with binder and water. The particles (core + shell) fill the
  volume at the paper's porosity n = 0.1; the mortar in excess of that void volume coats every
  core with a shell of uniform thickness W (excess-paste picture), solved from
  sum_i 4/3 pi ((R_i + W)^3 - R_i^3) = V_mortar - n V.
* **Densities.** Binder: the paper's blend (50 % cement, 15 % fly ash, 30 % GGBS, 5 % silica fume)
  with typical specific gravities 3.15, 2.30, 2.90, 2.20; sand 2.65; water 1.00; no air.
"""
import dataclasses
import functools
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from extrudem.model.hcss import Rheology
from extrudem.model.packing import power
from extrudem.evidence.observables import RHEOMETER  # the rheometer rows a mix's rheology comes from
from extrudem.presets import D_MAX_MM
from extrudem.validate import require

SIEVES_MM = (4.75, 2.36, 1.18, 0.6, 0.3, 0.15)  # standard sieves below 4.75 mm (ASTM C136 / C33)
BINDER_BLEND = {"cement": (0.50, 3150.0), "fly ash": (0.15, 2300.0), "GGBS": (0.30, 2900.0),
                "silica fume": (0.05, 2200.0)}  # mass fraction (paper Sec. 2.1), density [kg/m3] (assumed)


def binder_density():
    """Density of the paper's binder blend [kg/m3] (mass-weighted specific volumes)."""
    return 1.0 / sum(frac / rho for frac, rho in BINDER_BLEND.values())


@dataclass(frozen=True)
class Grading:
    """Power-law grading P(d) = (d/d_max)^exponent (mass fraction passing), d in mm."""
    exponent: float
    d_max: float = D_MAX_MM

    @classmethod
    def from_fineness_modulus(cls, fm, d_max=D_MAX_MM):
        require("fineness_modulus", fm, 1.0 < fm < 4.5, "in (1, 4.5) for sand below 4.75 mm")
        exponent = brentq(lambda n: cls(n, d_max).fineness_modulus() - fm, 1e-3, 20.0, xtol=1e-12)
        return cls(exponent, d_max)

    def passing(self, d):
        """Mass fraction passing a sieve of d [mm]."""
        return power(np.clip(np.asarray(d, float) / self.d_max, 0.0, 1.0), self.exponent)

    def cumulative_retained_percent(self):
        return {s: 100.0 * (1.0 - float(self.passing(s))) for s in SIEVES_MM}

    def fineness_modulus(self):
        return sum(self.cumulative_retained_percent().values()) / 100.0


@dataclass(frozen=True)
class Mix:
    """A mix: name, fineness modulus, rheology, proportions by mass of binder (paper Sec. 2.1)."""
    name: str
    fineness_modulus: float
    rheology: Rheology
    water_binder: float = 0.35
    sand_binder: float = 1.25
    sand_density: float = 2650.0
    water_density: float = 1000.0
    provenance: str = ""

    @property
    def grading(self):
        return Grading.from_fineness_modulus(self.fineness_modulus)

    def volumes_per_kg_binder(self):
        """Volumes [m3] of binder, water and sand per kg of binder."""
        return {"binder": 1.0 / binder_density(), "water": self.water_binder / self.water_density,
                "sand": self.sand_binder / self.sand_density}

    @property
    def density(self):
        """Fresh concrete density [kg/m3], no air."""
        return (1.0 + self.water_binder + self.sand_binder) / sum(self.volumes_per_kg_binder().values())

    def sand_volume_fraction(self):
        v = self.volumes_per_kg_binder()
        return v["sand"] / sum(v.values())


def inputs_digest(data_dir):
    """A short digest of what the runs take from a dataset (mixes.csv, the rheometer rows): datasets with the
    same digest can share runs."""
    import hashlib
    from extrudem.evidence import data
    observations, _, mix_rows = data.load_dataset(data_dir)
    rows = sorted((o.experiment, o.mix, o.value) for o in observations if o.experiment in RHEOMETER)
    text = repr((rows, sorted((m, sorted((k, str(v)) for k, v in r.items() if k != "provenance"))
                              for m, r in mix_rows.items())))
    return hashlib.sha256(text.encode()).hexdigest()[:8]


def mixes_from(observations, mixes):
    """Mixes of a dataset (data.load_observations, data.load_mixes): fineness modulus and proportions
    from its mixes file, the rheology from its rheometer rows. A mix without all three rheology values
    raises a ParameterError naming what is missing."""
    value = {(o.experiment, o.mix): o.value for o in observations if o.experiment in RHEOMETER}
    out = {}
    for name, m in mixes.items():
        missing = [q for q in RHEOMETER if (q, name) not in value]
        require(f"rheology of mix {name}", missing, not missing, "all of " + ", ".join(RHEOMETER) + " in the observations")
        out[name] = Mix(name, m["fineness_modulus"], Rheology(*(value[q, name] for q in RHEOMETER)),
                        water_binder=m["water_binder"], sand_binder=m["sand_binder"],
                        provenance=f"{m['provenance']}; rheology from the observations")
    return out


@functools.cache
def paper_mixes():
    """The paper's mixes from the bundled data (data/paper): FM and proportions (Sec. 2.1, Table 1),
    rheology (Table 2); read when first needed, not at import."""
    from extrudem.evidence import data
    observations, _, mixes = data.bundled()
    return mixes_from(observations, mixes)




def get_mix(name, rheology=None, data_dir=None):
    """A mix by name: the paper's, or of the dataset in ``data_dir`` (observations.csv + mixes.csv);
    a Mix passes through. ``rheology`` (a hcss.Rheology) replaces its own."""
    if isinstance(name, Mix):
        found = name
    else:
        known = paper_mixes()
        if data_dir is not None:
            from extrudem.evidence import data
            known = mixes_from(*data.load_dataset(data_dir)[::2])
        require("mix", name, name in known, f"one of {sorted(known)}")
        found = known[name]
    return found if rheology is None else dataclasses.replace(found, rheology=rheology)


@dataclass
class CoreSizes:
    """Core diameters of a DEM sample and the shell thickness that goes with them."""
    diameters: np.ndarray          # core diameters [m], largest first
    shell_thickness: float         # W [m]
    core_fraction: float           # core volume / sample volume
    porosity: float                # 1 - particle volume / sample volume (PFC's definition: overlaps not removed)
    scale: float = 1.0             # coarse-graining factor applied to the sizes
    notes: list = field(default_factory=list)

    @property
    def outer_radii(self):
        return 0.5 * self.diameters + self.shell_thickness


def core_sizes(mix, volume, d_cut_mm=2.36, porosity=0.1, scale=1.0, max_particles=200000, seed=1):
    """Cores for a sample of ``volume`` [m3]: sizes sampled from the grading above ``d_cut_mm``, by mass.

    ``scale`` > 1 coarse-grains: every size (cores and shells) is multiplied by it, so a sample has
    scale^3 fewer particles with the same volume fractions; stresses are kept by the area scaling of
    the contact parameters. Returns CoreSizes; the shell thickness follows from the excess mortar.
    """
    require("volume", volume, volume > 0, "> 0 m^3")
    require("d_cut_mm", d_cut_mm, 0.15 <= d_cut_mm < D_MAX_MM, f"in [0.15, {D_MAX_MM}) mm")
    require("porosity", porosity, 0 <= porosity < 0.5, "in [0, 0.5)")
    require("scale", scale, scale >= 1, ">= 1")
    g = mix.grading
    coarse = 1.0 - float(g.passing(d_cut_mm))       # mass (= volume) share of sand that becomes cores
    core_fraction = mix.sand_volume_fraction() * coarse
    shell_fraction = (1.0 - porosity) - core_fraction
    require("d_cut_mm", d_cut_mm, shell_fraction > 0, "small enough that the cores fit below 1 - porosity")
    # Sizes by inverse transform of the mass distribution restricted to [d_cut, d_max], then by number:
    # a core of diameter d carries mass ~ d^3, so the number density is mass density / d^3.
    rng = np.random.default_rng(seed)
    target = core_fraction * volume
    diameters, total = [], 0.0
    lo, hi = float(g.passing(d_cut_mm)), 1.0
    while total < target:
        u = rng.uniform(lo, hi)
        d = scale * g.d_max * 1e-3 * u ** (1.0 / g.exponent)
        # accept with probability ~ (d_cut/d)^3 to turn a mass-weighted draw into a number-weighted one
        if rng.uniform() <= (scale * d_cut_mm * 1e-3 / d) ** 3:
            diameters.append(d)
            total += math.pi / 6 * d ** 3
        require("max_particles", max_particles, len(diameters) <= max_particles,
                f">= the {len(diameters)}+ cores this sample needs: raise scale or d_cut_mm")
    d = np.sort(np.array(diameters))[::-1]
    radii = d / 2
    shell_volume = shell_fraction * volume
    W = brentq(lambda w: np.sum(4 / 3 * math.pi * (power(radii + w, 3) - power(radii, 3))) - shell_volume, 0.0,
               radii.max() * 10)
    return CoreSizes(d, W, core_fraction, porosity, scale,
                     notes=[f"grading exponent {g.exponent:.3f} fitted to FM {mix.fineness_modulus}",
                            f"cores: aggregate above {d_cut_mm} mm, {100 * coarse:.1f} % of the sand"])
