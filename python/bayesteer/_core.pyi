"""Type stubs for the Rust extension module ``bayesteer._core``."""

__all__ = ["__version__"]

__version__: str
