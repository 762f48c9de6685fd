"""Flywheel sizing for a speed-fluctuation coefficient, verified by a free run (``rotcyl flywheel``).

``study``           ``flywheel_study``, ``FlywheelDesign``, ``FreeRun``, ``FlywheelStudy``
``turning_moment``  net torque and fluctuation energy of a steady revolution
``files``           the study's tables and summary
``figures``         its figures (Matplotlib)
"""
