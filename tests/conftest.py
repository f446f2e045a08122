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
    """Tests never read or write the user's Gamma-table cache, nor validation/output, even
    when HYDROFEM_CACHE_DIR or HYDROFEM_VALIDATION_OUT is set: both point into tmp_path."""
    import os

    saved = {k: os.environ.get(k) for k in ("HYDROFEM_CACHE_DIR", "HYDROFEM_VALIDATION_OUT")}
    os.environ["HYDROFEM_CACHE_DIR"] = str(tmp_path_factory.mktemp("hydrofem-cache"))
    os.environ["HYDROFEM_VALIDATION_OUT"] = str(tmp_path_factory.mktemp("validation-output"))
    yield
    for key, value in saved.items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value
