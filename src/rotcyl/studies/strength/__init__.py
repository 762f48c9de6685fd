"""The strength study: stresses, fatigue, buckling, contact and bearing life of the parts.

Modules, one idea each: ``revolution`` (the revolution at the operating point and its
reaction columns), ``stresses`` (each part's load path), ``checks`` (each part against its
material), ``fatigue``, ``buckling``, ``contact``, ``bearings`` (the criteria), ``parts``
(cross-sections), ``study`` (:func:`strength`), ``envelope`` (speed x pressure),
``trade`` (materials), ``materials`` (the table as a result), ``files`` and ``figures``.
The ``[parts]`` section and the materials table are in :mod:`rotcyl.config_parts` and
:mod:`rotcyl.config_materials` (the config reads them).
"""
