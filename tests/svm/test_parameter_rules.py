"""Tests for graspds.svm.parameter_rules: the Cherkassky-Ma SVR tube."""

import numpy as np
import pytest

from graspds.errors import ParameterError
from graspds.svm.parameter_rules import cherkassky_ma


def test_cherkassky_ma_by_hand():
    y = np.array([-1.0, 1.0, -1.0, 1.0])  # mean 0, std 1
    C, eps = cherkassky_ma(y, 0.2)
    assert C == pytest.approx(3.0)
    assert eps == pytest.approx(3 * 0.2 * np.sqrt(np.log(4) / 4))
    C, _ = cherkassky_ma(y + 5.0, 0.2)  # the tube bound follows the mean
    assert C == pytest.approx(8.0)
    assert cherkassky_ma(y, 0.0)[1] == 0.0


def test_cherkassky_ma_rejects_bad_input():
    with pytest.raises(ParameterError, match="at least 2"):
        cherkassky_ma([1.0], 0.1)
    with pytest.raises(ParameterError, match="noise_std"):
        cherkassky_ma([1.0, 2.0], -0.1)
