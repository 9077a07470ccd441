"""The ``fuzzytrack`` command line: ``main.py`` and one thin module per command."""
