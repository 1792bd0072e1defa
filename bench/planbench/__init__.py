"""The planning check (`make planbench`): see README.md beside this file."""
