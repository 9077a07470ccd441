"""Repairing a failing rule base, with a certificate."""
