"""The configuration: TOML in, validated and frozen, SI floats inside.

``parameters``  loading, presets, overrides, ``to_toml``, the model symbols
``sections``    the sections of the mechanism and the solver, and ``EngineConfig``
``losses``      the ``[bearings]`` and ``[friction]`` sections
``air``         the ``[pneumatics]`` and ``[tank]`` sections
``air_path``    the ``[leakage]``, ``[lines]`` and ``[heat]`` sections
``checks``      the checks of a whole document: sections, keys, types, finiteness
``text``        reading the TOML text, and the wording of a bad key or value
"""
