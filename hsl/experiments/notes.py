"""Commentary the report prints beside each experiment: how the setting differs from the paper."""

NOTES: dict[str, str] = {}
