"""Design studies: many designs of one config (``rotcyl sweep``, ``sensitivity``, ``optimize``).

``space``        the design space: a grid, a sample, a table of designs
``sweep``        ``run_sweep``: the designs run in batches or in a pool; ``sweep_result`` ``Sweep``
``metrics``      the metrics a sweep collects from each run
``journal``      the journal that lets an interrupted sweep resume
``sweep_dask``   the sweep on a Dask cluster
``sensitivity``  Sobol' and Morris indices of one metric
``optimize``     the design that optimises a metric under constraints
``sweep_figures``, ``sensitivity_figures``, ``optimize_figures``  their figures (Matplotlib)
"""
