"""Parameter identification: fit config keys to measured records, with honest uncertainty.

The study of ``rotcyl identify`` and :func:`rotcyl.identify`, one idea per module::

    records      what each kind of record file holds (coastdown, torque_speed, indicator,
                 timeseries), read in SI through the pv-compare reader
    record_options  a record's [record] table and key=value options and overrides
    units        the units a record may state
    keys         the config keys to fit: checked, with units, bounds and scales
    residuals    the model's prediction of each record
    jacobian     model evaluations, batched or in a process pool; finite differences
    fit          weighted, bounded, scaled least squares; multi-start; noise estimate
    uncertainty  covariance, intervals, correlation, singular values, identifiability
    profile      the profile likelihood of one parameter
    study        identify(): the steps in order
    result       Identification: the frozen result
    files        fit.csv, identified.toml, residuals_<record>.csv, summary.json
    figures      each record's fit, the correlation matrix, the profile
"""

from rotcyl.studies.identify.records import Channel, Record, read_record
from rotcyl.studies.identify.result import Identification
from rotcyl.studies.identify.study import identify

__all__ = ["Channel", "Identification", "Record", "identify", "read_record"]
