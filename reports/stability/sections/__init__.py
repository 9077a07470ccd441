"""The stability report's sections, one module per concern, each reading result objects."""
