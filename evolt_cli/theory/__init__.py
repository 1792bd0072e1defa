"""Theory files (SPEC 7): the model, the Prolog writer and reader, JSON."""
