"""extrudem: fresh 3D-printable concrete as a two-phase (hard-core/soft-shell) discrete flow in YADE.

The contact law is C++ (``pkg/extrudem``, loaded by YADE at start-up); this package holds the Python side, one
subpackage per stage of the pipeline (docs/architecture.md): :mod:`extrudem.model` (what a specimen is),
:mod:`extrudem.experiments` (the virtual tests and their registry), :mod:`extrudem.runs` (running them for a
dataset), :mod:`extrudem.evidence` (measurements against predictions) and :mod:`extrudem.diagnosis` (which effect
is missing); beside them the shared :mod:`extrudem.presets`, :mod:`extrudem.validate`, :mod:`extrudem.results`
and :mod:`extrudem.runtime`, and the command line, :mod:`extrudem.cli`.
"""
__version__ = "0.1.0"
