"""Each friction couple's loss over a revolution (``rotcyl losses``).

``study``       ``losses`` and ``LossBreakdown``
``efficiency``  the paper's product formula of the mechanical efficiency
``figures``     the loss figures (Matplotlib)
"""
