"""The studies: each computes a frozen result object from a config and opens no file.

``compare``        rigid against multibody on one config (``rotcyl compare``)
``paper``          the paper case end to end (``rotcyl paper``); ``paper_data`` its numbers,
                   ``efficiency`` the paper's product formula
``modes``          Floquet modes and the Campbell diagram (``rotcyl modes``); ``linearise``
                   the linearisation, ``floquet`` the monodromy analysis, ``campbell`` the
                   diagram, ``modes_study`` the result object, ``modes_document`` modes.json
``operating``      the steady running speed under the load
``opmap``          the operating map over speed x pressure (``rotcyl map``); ``map_point``
                   one point's cyclic steady state and the pool workers
``turning_moment`` net torque and fluctuation energy of a steady revolution
``flywheel``       flywheel sizing and its verifying free run (``rotcyl flywheel``)
``starting``       static starting torque against angle (``rotcyl starting-torque``)
``tank``           running on a tank to depletion (``rotcyl tank``)

A result's views (``to_pandas``, ``plot``, ``write_into``, ``save``) import
:mod:`rotcyl.output` when called, never at import time.
"""
