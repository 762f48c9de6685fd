"""Rigid against multibody on one config (``rotcyl compare``).

``study``    ``compare``, ``compare_results`` and ``Comparison``
``figures``  overlay and difference figures (Matplotlib)
"""
