"""The machinery of the stability report: steps and their workers, the document model, the
settings."""
