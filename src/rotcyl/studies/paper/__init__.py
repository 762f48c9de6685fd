"""The paper case end to end (``rotcyl paper``).

``study``  ``paper`` and ``PaperCase``
``data``   the paper's published numbers
"""
