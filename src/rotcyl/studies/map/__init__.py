"""The operating map over block speed x supply pressure (``rotcyl map``).

``study``      ``operating_map`` and its result ``OperatingMap``
``point``      one point's cyclic steady state, and the pool workers
``operating``  the steady running speed under the load (shared by flywheel, tank, slider-crank)
``files``      map.csv and summary.json of a map
``figures``    the map's figures (Matplotlib)
"""
