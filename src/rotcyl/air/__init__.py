"""Air physics alone: the compressed-air drive's parts, with no mechanism in them.

``config``   the ``[pneumatics]`` and ``[tank]`` sections (validated, frozen)
``gas``      ideal-gas and CoolProp real-gas air (and CoolProp's gas region)
``flow``     ISO 6358 mass flow with a C1 laminar region, reverse flow
``valve``    open fraction of each port against block angle
``chamber``  volumes, pneumatic torque, mass and energy balance of a chamber
``exergy``   flow and closed-system exergy of air relative to the ambient
``shop_air`` the documented shop-air operating point
"""
