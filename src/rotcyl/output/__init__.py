"""What every result shares: output folders, writers, report.html, a run's figures, the
mechanism drawn to scale, animations. Below the result types and the studies, it knows
none of them (a run is read through :class:`~rotcyl.output.sampled.Sampled`).

``folder``           output folders that never destroy a user's files (manifest, config.toml)
``writers``          atomic text, JSON and timeseries.csv writers; the version they carry
``report_html``, ``markdown_html``  the self-contained report.html of every folder
``mplconfig``        Matplotlib's config folder, made writable before Matplotlib is imported
``plotting``         the figures of a run, and the helpers every figures module shares
``air_figures``      a compressed-air run's p-V diagram and torque against angle
``decimate``         a long line reduced to the figure's pixel columns before it is drawn
``mechanism``        the mechanism drawn to scale at one angle
``animation_plan``   what an animation shows, frame by frame (``Animation``)
``animation``, ``animation_files``  the frames drawn; their GIF, MP4 and HTML files
``sampled``          the protocol of a sampled run that the writers and figures read
"""
