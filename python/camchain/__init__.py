"""camchain: engine valve-train and timing-drive design."""

from camchain._core import __version__ as core_version

__version__ = "0.1.0"
__all__ = ["__version__", "core_version"]
