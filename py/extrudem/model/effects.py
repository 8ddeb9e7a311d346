"""The catalogue of physical effects: every YADE class derived from HcssEffect that our plugin holds.

An effect is named by its class name without ``Hcss``, in lower case with hyphens
(``HcssWallSlip`` -> ``wall-slip``); its *strength* is the attribute the class names in its ``strength``
attribute (``HcssWallSlip.strength == "yieldStress"``), with its physical range in ``strengthRange`` and its
default the class's own value. A new effect class in ``pkg/extrudem/effects/`` is in the catalogue after the
plugin's rebuild; nothing here needs changing. Specifications are written ``NAME=VALUE`` (the strength),
``NAME.attribute=VALUE`` (any attribute), several joined by commas.

``catalogue()`` reads the classes inside YADE; outside it (the ``extrudem`` command, the diagnosis) the same
catalogue comes as data from a short YADE subprocess (``catalogue_via_yade``), which also checks a
specification against the classes, so bad input is refused before a campaign starts.
"""
import json
import re
import subprocess
from dataclasses import dataclass

from extrudem.validate import ParameterError


@dataclass(frozen=True)
class Candidate:
    """One effect of the catalogue: its name, YADE class, strength attribute, the class's default strength and
    the strength's physical range [low, high] (the class's ``strengthRange``)."""
    name: str
    cls: str
    attribute: str
    default: float
    low: float
    high: float


def _kebab(class_name):
    return re.sub(r"(?<!^)(?=[A-Z])", "-", class_name[len("Hcss"):]).lower()


def catalogue():
    """{name: Candidate} of the effects YADE has loaded (inside YADE's Python)."""
    import yade
    from yade import system
    out = {}
    for cls in sorted(system.childClasses("HcssEffect")):
        obj = getattr(yade, cls)()
        if not obj.strength or obj.strength not in obj.dict():
            raise TypeError(f"{cls}: its strength attribute {obj.strength!r} is not one of its attributes")
        out[_kebab(cls)] = Candidate(_kebab(cls), cls, obj.strength, float(getattr(obj, obj.strength)),
                                     float(obj.strengthRange[0]), float(obj.strengthRange[1]))
    return out


def catalogue_via_yade(spec_text=""):
    """The catalogue as {name: Candidate}, read by a YADE subprocess (for processes that do not import yade);
    ``spec_text`` is parsed there too, so a bad specification raises ParameterError here."""
    from extrudem import runtime
    script = ("import json, sys; from dataclasses import asdict; from extrudem.model import effects; "
              "from extrudem.validate import ParameterError\n"
              "try:\n    effects.parse(sys.argv[1])\nexcept ParameterError as e:\n    print(json.dumps({'error': str(e)})); sys.exit(0)\n"
              "print(json.dumps({n: asdict(c) for n, c in effects.catalogue().items()}))")
    done = subprocess.run([runtime.PYTHON, "-c", script, spec_text], env=runtime.yade_environment(),
                          capture_output=True, text=True)
    if done.returncode:
        raise RuntimeError(f"the effects catalogue could not be read from YADE: {done.stderr.strip()[-500:]}")
    found = json.loads(done.stdout.strip().splitlines()[-1])
    if "error" in found:
        raise ParameterError(found["error"])
    return {n: Candidate(**c) for n, c in found.items()}


def parse(text, known=None):
    """``"wall-slip=20,thixotropy.rate=0.5"`` -> {name: {attribute: value}} (checked against the catalogue:
    inside YADE by the classes themselves; with ``known``, a catalogue as data, by name and strength range)."""
    inside = known is None
    known = catalogue() if inside else known
    spec = {}
    for item in [t.strip() for t in (text or "").split(",") if t.strip()]:
        if "=" not in item:
            raise ParameterError(f"effect={item!r}: must be NAME=VALUE with NAME one of {sorted(known)}")
        key, value = item.split("=", 1)
        name, _, attribute = key.strip().partition(".")
        if name not in known:
            raise ParameterError(f"effect={name!r}: must be one of {sorted(known)}")
        try:
            number = float(value)
        except ValueError:
            raise ParameterError(f"effect {name}={value!r}: must be a number") from None
        c = known[name]
        if not inside and not attribute and not c.low <= number <= c.high:  # inside YADE the class checks it
            raise ParameterError(f"effect {name}: {c.cls}.{c.attribute}={number:g}: must be in [{c.low:g}, {c.high:g}]")
        spec.setdefault(name, {})[attribute or c.attribute] = number
    if inside:
        instances(spec)  # the classes check their own ranges now, before any simulation
    return spec


def text(spec):
    """The inverse of parse: a canonical, sorted specification string ('' for none)."""
    return ",".join(f"{name}.{attr}={value:.6g}" for name in sorted(spec) for attr, value in sorted(spec[name].items()))


def instances(spec):
    """YADE effect objects for ``spec``; a value out of range raises the class's ValueError."""
    import yade
    known = catalogue()
    out = []
    for name, attrs in sorted(spec.items()):
        cls = known[name].cls
        try:
            out.append(getattr(yade, cls)(**attrs))
        except (ValueError, RuntimeError) as e:
            raise ParameterError(f"effect {name}: {e}") from None
    return out


def install(omega, spec):
    """Put the effects of ``spec`` on the scene's hard-core/soft-shell law (replacing any)."""
    law = law_of(omega)
    law.effects = instances(spec)
    return law


def law_of(omega):
    import yade
    for engine in omega.engines:
        if isinstance(engine, yade.InteractionLoop):
            for functor in engine.lawDispatcher.functors:
                if isinstance(functor, yade.Law2_ScGeom_HcssPhys_HardCoreSoftShell):
                    return functor
    raise RuntimeError("no Law2_ScGeom_HcssPhys_HardCoreSoftShell in O.engines (build the scene first)")
