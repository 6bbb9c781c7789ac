//! FMI adapter (placeholder until the FMU issue lands).
