"""The studies: each a package holding its computation, its frozen result object, its
files and its figures; a study opens no file until its result is saved.

``map``           the operating map over speed x pressure (``rotcyl map``)
``flywheel``      flywheel sizing and its verifying free run (``rotcyl flywheel``)
``modes``         Floquet modes and the Campbell diagram (``rotcyl modes``)
``design``        sweep, sensitivity and optimize over many designs
``tank``          running on a tank to depletion (``rotcyl tank``)
``starting``      static starting torque against angle (``rotcyl starting-torque``)
``compare``       rigid against multibody on one config (``rotcyl compare``)
``paper``         the paper case end to end (``rotcyl paper``)
``losses``        each friction couple's loss over a revolution (``rotcyl losses``)
``balancing``     counterweights against the shaking force (``rotcyl balance``)
``slider_crank``  the engine beside a slider-crank (``rotcyl slider-crank``)
``pv_compare``    measured indicator data against the model (``rotcyl pv-compare``)

A result's views (``plot``, ``write_into``) import their study's ``figures`` module when
called, never at import time.
"""
