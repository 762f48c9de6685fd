"""Compressed-air drive of the engine (issue 5): chambers, rotary valve, ISO 6358 flow.

Modules, in the order the data flows:

* ``config``  — the ``[pneumatics]`` and ``[tank]`` sections (validated, frozen)
* ``flow``    — ISO 6358 mass flow with a C¹ laminar region, reverse flow
* ``gas``     — ideal-gas and CoolProp real-gas air
* ``valve``   — open fraction of each port against block angle
* ``chamber`` — volumes, pneumatic torque, mass and energy balance of a chamber
* ``engine``  — the coupled right-hand side and ``simulate_pneumatic``
* ``cycle``   — steady-cycle metrics, cyclic steady state, static starting torque
* ``shop_air``— the documented shop-air operating point
"""
