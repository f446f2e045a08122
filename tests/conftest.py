import numpy as np
import pytest

from hydrofem.report.paper import PAPER_BEAM


@pytest.fixture
def paper_beam():
    return PAPER_BEAM


def assert_printed_digits(value, printed, decimals):
    """``printed`` is ``value`` truncated or rounded to ``decimals`` places (the paper mixes both).

    Accepts printed - half an ulp <= value < printed + one ulp of the last printed digit.
    """
    ulp = 10.0 ** (-decimals)
    assert printed - 0.5 * ulp - 1e-12 <= value < printed + ulp, (value, printed, decimals)


@pytest.fixture
def printed_digits():
    return assert_printed_digits


np.seterr(invalid="raise", over="raise", divide="raise")  # a silent NaN/inf is a bug


@pytest.fixture(autouse=True, scope="session")
def _private_cache_dir(tmp_path_factory):
    """Tests never read or write the user's Gamma-table cache (unless CI points them at one)."""
    import os

    if "HYDROFEM_CACHE_DIR" not in os.environ:
        os.environ["HYDROFEM_CACHE_DIR"] = str(tmp_path_factory.mktemp("hydrofem-cache"))
    yield
