"""The engine beside a slider-crank of the same stroke, bore and masses (``rotcyl slider-crank``).

``study``    ``slider_crank_comparison`` and ``SliderCrankComparison``
``merits``   the merits both engines are compared on
``figures``  the side-by-side figures (Matplotlib)
"""
