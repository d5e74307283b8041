"""The plant file's sections, one frozen dataclass per TOML table."""
