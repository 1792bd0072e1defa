import sys
from pathlib import Path

# tests/ holds small shared helpers (golden.py, strategies.py) imported by name.
sys.path.insert(0, str(Path(__file__).resolve().parent))
