"""The engines that join a mechanism model and the air drive.

``drive``          the air side both engines share: valve, flows, chambers, tank
``engine``         the rigid engine's right-hand side and its integration (one segment)
``elastic_engine`` the same drive on the elastic model (gas force on the piston unit)
``run``            ``simulate_pneumatic``: start-up, stall, the result columns
``cycle``          metrics of a revolution, cyclic steady state at a prescribed speed
``derive``         the drive's equations with sympy (``rotcyl derive --model pneumatic``)
"""
