"""Floquet modes and the Campbell diagram of the elastic model (``rotcyl modes``).

``modal``      ``modes`` (the entry), ``ModalAnalysis`` at one speed
``linearise``  the linearisation about the rigid trajectory
``floquet``    the monodromy analysis of the periodic system
``campbell``   the Campbell diagram over speeds
``study``      the result object ``ModesStudy``
``document``   modes.json and its tables
``figures``    mode shapes and the Campbell diagram (Matplotlib)
"""
