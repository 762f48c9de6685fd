"""Crank counterweights against the shaking force, verified by a re-run (``rotcyl balance``).

``study``    ``balance`` and ``BalanceStudy``
``orders``   orders of the shaking force and moment over a revolution
``figures``  orders and loci (Matplotlib)
"""
