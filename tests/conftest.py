import pytest

import camchain.engine


@pytest.fixture(scope="session")
def sc400():
    return camchain.engine.load("sc400")


@pytest.fixture(scope="session")
def tw550():
    return camchain.engine.load("tw550")
