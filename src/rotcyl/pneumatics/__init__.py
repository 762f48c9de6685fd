"""Compressed-air drive of the engine: chambers, rotary valve, ISO 6358 flow, and its uses.

Modules, in the order the data flows:

* ``config``         — the ``[pneumatics]`` and ``[tank]`` sections (validated, frozen)
* ``flow``           — ISO 6358 mass flow with a C¹ laminar region, reverse flow
* ``gas``            — ideal-gas and CoolProp real-gas air (and CoolProp's gas region)
* ``exergy``         — flow and closed-system exergy of air relative to the ambient
* ``valve``          — open fraction of each port against block angle
* ``chamber``        — volumes, pneumatic torque, mass and energy balance of a chamber
* ``derive``         — the same equations with sympy (``rotcyl derive --model pneumatic``)
* ``drive``          — the air side shared by both engines: valve, flows, chambers, tank
* ``engine``         — the rigid engine's right-hand side and its integration (one segment)
* ``elastic_engine`` — the same drive on the elastic model (gas force on the piston unit)
* ``run``            — ``simulate_pneumatic``: start-up, stall, the result columns
* ``cycle``          — cycle metrics, cyclic steady state at a prescribed speed
* ``operating``      — the steady running speed under the load
* ``opmap``          — the operating map over speed × pressure (``rotcyl map``), in
  parallel; ``opmap_output`` and ``opmap_figures`` write it
* ``turning_moment`` — net torque and fluctuation energy of a steady revolution
* ``flywheel``       — flywheel sizing and its verifying free run (``rotcyl flywheel``);
  ``flywheel_output`` and ``flywheel_figures`` write it
* ``starting``       — static starting torque against angle (``rotcyl starting-torque``)
* ``tank_run``       — running on a tank to depletion (``rotcyl tank``)
* ``shop_air``       — the documented shop-air operating point
"""
