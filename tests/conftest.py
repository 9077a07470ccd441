"""The test suite's root: tests mirror the package (``tests/controller/``, ``tests/proofs/``,
``tests/analysis/<subpackage>/``, ``tests/reports/<subpackage>/``); tests of the whole
(the API, the layers, the docstrings, output safety, processes, readers) stay here.

The shared helpers live beside this file and are imported by name from any test:
``fis_text`` (small ``.fis`` systems), ``toml_text`` (configurations and sweep specs),
``fuzzy_reference`` and ``engine_reference`` (independent reference computations),
``region_toys`` (toy systems of the region analysis), ``import_graph``.  pytest puts
this folder on ``sys.path`` because it holds this ``conftest.py``.
"""
