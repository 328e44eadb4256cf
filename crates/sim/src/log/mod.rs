//! MCAP logs with Foxglove schemas (JSON encoding): datasets and drive logs, and the dataset reader.
