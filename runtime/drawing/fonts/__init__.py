"""Font data of the drawing pipeline: ``futural.json``, the Hershey Roman Simplex single-stroke
font (see LICENSE.md for its origin and terms)."""
