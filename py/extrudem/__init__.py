"""extrudem: fresh 3D-printable concrete as a two-phase (hard-core/soft-shell) discrete flow in YADE.

The contact law is C++ (``pkg/extrudem``, loaded by YADE at start-up); this package holds the
Python side: set-up and launch (:mod:`extrudem.runtime`), results (:mod:`extrudem.results`),
the command line (:mod:`extrudem.cli`).
"""
__version__ = "0.1.0"
