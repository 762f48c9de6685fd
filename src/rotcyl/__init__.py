"""rotcyl: dynamics of the compressed-air engine with rotating cylinders.

The data flow, module by module::

    parameters  ->  kinematics (closed form)  ->  symbolic (sympy Lagrange)  ->  numeric (cached)
                ->  simulate (solve_ivp)  ->  results (metrics, CSV/JSON)  ->  plotting  ->  report
    mbs (Exudyn, independent of symbolic/numeric)  ->  results
    cli ties them together.
"""

from rotcyl.parameters import ConfigError, EngineConfig, load_config, preset_config

__all__ = ["ConfigError", "EngineConfig", "load_config", "preset_config"]
