//! The project's own TOML track format (documented in tracks/README.md).
