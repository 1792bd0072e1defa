"""Logged data (SPEC 2): the records (records), reading files (read), the fast reader (fastlex, fastread), streaming (stream)."""
