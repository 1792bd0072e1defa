"""The commands above the pipeline: learn, check, diff, explain."""
