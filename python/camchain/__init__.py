"""camchain: engine valve-train and timing-drive design.

>>> import camchain
>>> engine = camchain.load("sc400")
>>> results = camchain.analyse(engine, speeds_rpm=[4000, 6000, 8000])
>>> results[0].summary.rms_Nm, results[0].dataset
"""

from camchain._core import __version__ as core_version
from camchain.config.base import ConfigError
from camchain.engine import Engine, load
from camchain.valvetrain.analysis import analyse_engine as analyse

__version__ = "0.1.0"
__all__ = ["ConfigError", "Engine", "__version__", "analyse", "core_version", "load"]
