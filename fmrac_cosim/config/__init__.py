"""Run configurations: typed model, YAML loading and validation."""
