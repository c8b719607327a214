"""CDS.step refuses malformed states before its compiled kernel reads them."""

import numpy as np
import pytest

from graspds.errors import ParameterError


def test_step_refuses_a_state_of_the_wrong_length(cds3d):
    with pytest.raises(ParameterError, match=r"shape \(12,\)"):
        cds3d.step(np.zeros(9), 0.001)
    with pytest.raises(ParameterError, match="shape"):
        cds3d.step(np.zeros((2, 12)), 0.001)
