"""The catalogue of physical effects: every YADE class derived from HcssEffect that our plugin holds.

An effect is named by its class name without ``Hcss``, in lower case with hyphens
(``HcssWallSlip`` -> ``wall-slip``); its *strength* is the first attribute the class declares
(``HcssWallSlip.yieldStress``). A new effect class in ``pkg/extrudem/effects/`` is in the catalogue
after the plugin's rebuild; nothing here needs changing. Specifications are written
``NAME=VALUE`` (the strength), ``NAME.attribute=VALUE`` (any attribute), several joined by commas.
"""
import re

from .validate import ParameterError


def _kebab(class_name):
    return re.sub(r"(?<!^)(?=[A-Z])", "-", class_name[len("Hcss"):]).lower()


def catalogue():
    """{name: (class name, strength attribute, its docstring)} of the effects YADE has loaded."""
    import yade
    from yade import system
    out = {}
    for cls in sorted(system.childClasses("HcssEffect")):
        obj = getattr(yade, cls)()
        strength = next(iter(obj.dict()))
        doc = getattr(type(obj), strength).__doc__ or ""
        out[_kebab(cls)] = (cls, strength, doc.strip())
    return out


def parse(text):
    """``"wall-slip=20,thixotropy.rate=0.5"`` -> {name: {attribute: value}} (checked against the catalogue)."""
    known = catalogue()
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
        spec.setdefault(name, {})[attribute or known[name][1]] = number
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
        cls = known[name][0]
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
