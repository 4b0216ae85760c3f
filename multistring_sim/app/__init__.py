"""The application layer: scenario schema, support-input conditioner, monitor, offline orchestration."""
