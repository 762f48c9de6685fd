"""Array types shared by every module (defined once)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

#: A numpy array of float64 values.
FloatArray = NDArray[np.float64]
