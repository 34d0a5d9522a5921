"""Scenario files: typed, strict YAML schema, built-in scenarios from the paper."""
