"""Verification: every target compared with the SymPy model evaluated in high precision."""
