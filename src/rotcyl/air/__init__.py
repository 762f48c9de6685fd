"""Air physics alone: the compressed-air drive's parts, with no mechanism in them.

``config``   the ``[pneumatics]`` and ``[tank]`` sections (validated, frozen)
``gas``      ideal-gas and CoolProp real-gas air (and CoolProp's gas region)
``helmholtz`` CoolProp's Helmholtz equation of air, evaluated in numba (coefficients from CoolProp)
``flow``     ISO 6358 mass flow with a C1 laminar region, reverse flow
``valve``    open fraction of each port against block angle
``chamber``  volumes, pneumatic torque, mass and energy balance of a chamber
``exergy``   flow and closed-system exergy of air relative to the ambient
``shop_air`` the documented shop-air operating point
``path_config`` the ``[leakage]``, ``[lines]`` and ``[heat]`` sections
``gap``      compressible gap leakage: Poiseuille with an ISO 6358 entrance limit
``lines``    exhaust and supply line volumes, the drooping regulator
``heat``     Annand's wall heat correlation, the lumped wall
``path``     the air path as a network: chambers, lines, gaps, heat, balanced together
"""
