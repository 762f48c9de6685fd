"""Compressed-air drive of the engine (issue 5): chambers, rotary valve, ISO 6358 flow.

Modules, in the order the data flows:

* ``config``  — the ``[pneumatics]`` and ``[tank]`` sections (validated, frozen)
* ``flow``    — ISO 6358 mass flow with a C¹ laminar region, reverse flow
* ``gas``     — ideal-gas and CoolProp real-gas air
* ``valve``   — open fraction of each port against block angle
* ``chamber`` — volumes, pneumatic torque, mass and energy balance of a chamber
* ``engine``  — the coupled right-hand side and its integration (one segment)
* ``run``     — ``simulate_pneumatic``: start-up, stall, the result columns
* ``cycle``   — cycle metrics, cyclic steady state at a prescribed speed
* ``starting``— static starting torque against angle, the dead centres
* ``tank_run``— running on a tank to depletion, exergy
* ``shop_air``— the documented shop-air operating point
"""
