"""Typed stub of the Rust extension camchain._core."""

__version__: str
