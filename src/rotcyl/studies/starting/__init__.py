"""Static starting torque of the air against block angle (``rotcyl starting-torque``).

``study``    ``starting_torque`` and ``StartingTorque``
``figures``  the starting-torque figure (Matplotlib)
"""
