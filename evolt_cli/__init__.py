"""EVOLT: learn what actions mean from logged states (Müller & Thosar's method)."""

__version__ = "0.1.0"
