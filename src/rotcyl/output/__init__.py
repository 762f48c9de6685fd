"""Writers and figures: the only package that writes files or imports Matplotlib.

``folder``     output folders that never destroy a user's files (manifest, config.toml)
``mplconfig``  Matplotlib's config folder, made writable before Matplotlib is imported
``plotting``   the figures of a run, and the helpers every figure module shares
``air_figures``      the air drive's figures: p-V, torque against angle, starting torque
``compare_figures``  a comparison's overlay and difference figures
``modes_figures``    the modes study's mode shapes and Campbell diagram
``mechanism``  the mechanism drawn to scale at one angle
``map``, ``map_figures``           the operating map's files and figures
``flywheel``, ``flywheel_figures`` the flywheel study's files and figures
"""
