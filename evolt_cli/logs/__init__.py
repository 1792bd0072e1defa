"""Logged data (SPEC 2): log records, the Lark and fast readers, streaming."""
