"""fivebar: symbolic derivation and generated code for planar five-bar parallel robots.

Subpackages: ``fivebar.derive`` (SymPy derivation and code generation, the build tool),
``fivebar.generated`` (its committed output), ``fivebar.runtime`` (load the generated model,
simulate, control). See README.md.
"""

__version__ = "0.1.0"
