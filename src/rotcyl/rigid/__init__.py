"""The rigid model: one degree of freedom, the block angle phi.

``derive``   sympy builds T, V and D from the body positions and forms Lagrange's equation
``numeric``  the derivation as cached numpy code (:class:`~rotcyl.rigid.numeric.RigidModel`)
``simulate`` solve_ivp of J phi'' + 1/2 J' phi'^2 + V' + c phi' = Q -> SimulationResult
"""
