"""Measurement: what a mesh is like, never changing it.

- :mod:`.quality` the Verdict quad metrics, their summary and histogram
  (documented as ``quadmesh.quality``, which stays importable).
"""
