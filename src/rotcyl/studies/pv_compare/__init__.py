"""Measured indicator data against the model's p-V loop (``rotcyl pv-compare``).

``study``          ``pv_compare`` and ``PVComparison``
``indicator_file`` reading a measured indicator file
``figures``        the overlaid p-V loops (Matplotlib)
"""
