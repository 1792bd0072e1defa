"""Logged data (docs/logs.md): the records (records), reading files (read), the fast reader (fastlex, fastread), streaming (stream)."""
