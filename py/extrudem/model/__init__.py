"""What a specimen is: the mix (grading, proportions, rheology), the packing, the contact law's parameters
(hcss), the scene's building blocks, the walls, the catalogue of effects, and the two-body law tester.

Imports none of experiments, runs, evidence or diagnosis (docs/architecture.md)."""
