"""Type stubs for the Rust extension module ``bayesteer._core``."""

__version__: str
